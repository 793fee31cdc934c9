"""Figure number -> drawing function: the curve figures through the renderer, the rest special.

Every entry takes ``(ds, loops, analysis, cfg)`` (dataset, loops file, :class:`AnalysisData`,
the figure's config block from :func:`jamshear.figures.inputs.figure_config`) and returns a
:class:`matplotlib.figure.Figure`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .collapse import fig05, fig09
from .gstar import fig18
from .inputs import AnalysisData
from .loops import fig02, fig15
from .render import render
from .samples import fig16
from .specs import SPECS, FigureSpec
from .tables import fig06, fig07, fig08, fig14, fig17


def _drawn_by_spec(spec: FigureSpec) -> Callable:
    def draw(ds: Any, loops: Any, analysis: AnalysisData, cfg: dict):
        return render(spec, ds, analysis, cfg)

    draw.__name__ = f"fig{spec.num:02d}"
    draw.__doc__ = f"Fig. {spec.num}: {spec.title} (curve figure, :data:`SPECS`[{spec.num}])."
    return draw


#: the figures that keep their own function (not a curve of seed means against x)
SPECIAL: dict[int, Callable] = {
    2: fig02,
    5: fig05,
    6: fig06,
    7: fig07,
    8: fig08,
    9: fig09,
    14: fig14,
    15: fig15,
    16: fig16,
    17: fig17,
    18: fig18,
}

#: every figure: the paper's 1..17 and 18 (beyond it: App. A's open question)
FIGURES: dict[int, Callable] = dict(
    sorted({**{n: _drawn_by_spec(s) for n, s in SPECS.items()}, **SPECIAL}.items())
)

#: the figures that read the loops file
LOOP_FIGURES = (2, 15)
