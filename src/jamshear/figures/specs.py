"""The curve figures as data: one :class:`FigureSpec` per figure, drawn by :mod:`.render`.

A curve figure plots the seed-mean of one data variable (``y``) against one coordinate
(``x``), one curve per value of ``group``, with the other parameters ``fixed`` to one
value each. Every value comes from the figure's config block where given, else from the
paper's parameter set (:data:`jamshear.paper.FIGURE_PARAMETERS`) if the data hold it,
else from what the data hold (see :func:`jamshear.figures.select.pick_scalar`).
"""

from __future__ import annotations

from dataclasses import dataclass

from jamshear.paper import FIGURE_PARAMETERS

from .captions import CAPTIONS, TITLES
from .plot import G_LABEL


@dataclass(frozen=True)
class FigureSpec:
    """How to draw one curve figure (see the module docstring)."""

    #: the figure's number (1..17: the paper's; 18: beyond it)
    num: int
    #: the coordinate on the x axis; runs sharing it are averaged over seeds
    x: str
    #: one curve per value of this coordinate ("phi_offset": phi - phi_c, matched with
    #: :func:`jamshear.analysis.offsets.offset_match`)
    group: str
    #: coordinates fixed to one value each, picked in this order (each pick sees only the
    #: runs at the values already picked)
    fixed: tuple[str, ...]
    #: the data variable on the y axis and its noise estimate (the open-symbol rule)
    y: str = "G_storage"
    noise: str | None = "G_storage_noise"
    #: config keys that narrow the runs after the fixed picks ("seed": the figure's seeds)
    filters: tuple[str, ...] = ("seed",)
    #: config keys that narrow each curve (not the choice of the groups)
    group_filters: tuple[str, ...] = ()
    #: a config ``phi_offset`` list keeps only the runs at those phi - phi_c
    offset_filter: bool = False
    xscale: str = "log"
    yscale: str = "linear"
    xlabel: str = ""
    ylabel: str = G_LABEL
    #: legend label of a curve; ``{v}`` is the group value in TeX form
    group_label: str = ""
    #: plain-text name of a curve for "no data for ..." notes; ``{v}``: the group value
    group_text: str = ""
    #: the "no data for ..." text when no curve has data; fields: the fixed coordinates
    #: (formatted), ``groups`` (the values as given), ``groups_fmt`` (formatted)
    no_data: str = ""
    #: "Q": draw Q = d^2 ln y / d(ln x)^2 (Eq. B1) of each curve instead of y
    transform: str | None = None
    #: a curve with fewer points than this is reported missing
    min_points: int = 1
    #: a horizontal line at y = 0 (drawn under the curves)
    zero_line: bool = False
    #: a dotted vertical line at phi_c(mu) of the fixed mu (phi_c.csv)
    phi_c_line: bool = False
    #: a guide line C x^slope through all points, its legend label and number of points
    guide_slope: float | None = None
    guide_label: str = ""
    guide_points: int = 50
    #: the figure whose paper parameters (:data:`jamshear.paper.FIGURE_PARAMETERS`) a
    #: silent config falls back on; None: ``num`` (a figure beyond the paper: the one it
    #: draws the runs of)
    paper_num: int | None = None

    @property
    def paper_parameters(self) -> dict:
        """The paper's parameter set the figure falls back on (see :attr:`paper_num`)."""
        return FIGURE_PARAMETERS[self.paper_num or self.num]

    @property
    def caption(self) -> str:
        """The figure's base caption (:data:`jamshear.figures.captions.CAPTIONS`)."""
        return CAPTIONS[self.num]

    @property
    def title(self) -> str:
        """The figure's short title."""
        return TITLES[self.num]


def _g_vs_gamma0(num: int) -> FigureSpec:
    return FigureSpec(
        num=num,
        x="gamma0",
        group="mu",
        fixed=("phi", "omega"),
        group_filters=("gamma0",),
        yscale="log",
        xlabel=r"$\gamma_0$",
        group_label=r"$\mu$ = {v}",
        group_text="mu = {v}",
        no_data="phi = {phi}, omega = {omega}, mu = {groups_fmt}",
    )


def _g_vs_phi(num: int, yscale: str) -> FigureSpec:
    return FigureSpec(
        num=num,
        x="phi",
        group="gamma0",
        fixed=("mu", "omega"),
        filters=("seed", "phi"),
        offset_filter=True,
        xscale="linear",
        yscale=yscale,
        xlabel=r"$\phi$",
        group_label=r"$\gamma_0$ = {v}",
        group_text="gamma0 = {v}",
        no_data="mu = {mu}, omega = {omega}",
        phi_c_line=True,
    )


def _vs_omega(num: int, loss: bool) -> FigureSpec:
    return FigureSpec(
        num=num,
        x="omega",
        group="phi_offset",
        fixed=("mu", "gamma0"),
        y="G_loss" if loss else "G_storage",
        noise="G_loss_noise" if loss else "G_storage_noise",
        filters=("seed", "omega"),
        yscale="log" if loss else "linear",
        xlabel=r"$\omega\ [\tau^{-1}]$",
        ylabel=r"$G''\ [k_n]$" if loss else G_LABEL,
        group_label=r"$\phi-\phi_c$ = {v}",
        group_text="phi - phi_c = {v}",
        no_data="mu = {mu}, gamma0 = {gamma0}, phi - phi_c = {groups}",
        guide_slope=1.0 if loss else None,
        guide_label=r"$G''\propto\omega$",
        guide_points=20,
    )


#: the curve figures by number
SPECS: dict[int, FigureSpec] = {
    1: _g_vs_gamma0(1),
    3: _g_vs_phi(3, "linear"),
    4: _g_vs_phi(4, "log"),
    10: _vs_omega(10, loss=False),
    11: _vs_omega(11, loss=True),
    12: _g_vs_gamma0(12),
    13: FigureSpec(
        num=13,
        x="gamma0",
        group="mu",
        fixed=("phi", "omega"),
        group_filters=("gamma0",),
        xlabel=r"$\gamma_0$",
        ylabel=r"$Q = d^2\ln(G/k_n)/d(\ln\gamma_0)^2$",
        group_label=r"$\mu$ = {v}",
        group_text="mu = {v}",
        no_data="phi = {phi}, mu = {groups_fmt}",
        transform="Q",
        min_points=3,
        zero_line=True,
    ),
}
