"""The contact law in the pipeline (issue 19): ``system.normal`` / ``system.tangential``.

The paper's law (the default) leaves every path and the prepare command as they were;
another law is part of every path (no file is shared between laws), is passed to
``jamshear prepare``, and is recorded in the dataset. Bad names are one config error line.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import xarray as xr
from test_dataset import write_fake_run  # tests/pipeline (pytest puts it on the path)

from jamshear.errors import JamshearError
from jamshear.pipeline import dataset
from jamshear.pipeline.config import load_config
from jamshear.pipeline.paths import law_options, law_tag, paths, system_tag

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def smoke() -> dict:
    return load_config(REPO / "config" / "smoke.yaml")


def with_law(cfg: dict, **law: str) -> dict:
    raw = copy.deepcopy(cfg)
    raw["system"].update(law)
    return load_config(raw)


def test_default_law_leaves_paths_and_prepare_as_before(smoke: dict) -> None:
    assert (smoke["system"]["normal"], smoke["system"]["tangential"]) == ("hooke", "constant")
    s = smoke["system"]
    assert system_tag(smoke) == f"N{s['N']}_Tth1e-08_{s['history']}"  # the old tag
    assert law_tag(smoke) == "" and law_options(smoke) == ""


@pytest.mark.parametrize(
    ("law", "tag", "opts"),
    [
        ({"normal": "hertz"}, "_hertz", " --normal hertz"),
        ({"tangential": "mindlin"}, "_mindlin", " --tangential mindlin"),
        (
            {"normal": "hertz", "tangential": "mindlin"},
            "_hertz_mindlin",
            " --normal hertz --tangential mindlin",
        ),
    ],
)
def test_another_law_has_its_own_paths(smoke: dict, law: dict, tag: str, opts: str) -> None:
    cfg = with_law(smoke, **law)
    assert system_tag(cfg) == system_tag(smoke) + tag
    assert law_options(cfg) == opts
    mine, base = paths(cfg), paths(smoke)
    for key in ("initial", "compress", "run", "moduli", "bisect"):
        assert mine[key] != base[key] and tag in mine[key], key


@pytest.mark.parametrize("key", ["normal", "tangential"])
def test_unknown_law_is_one_config_error(smoke: dict, key: str) -> None:
    with pytest.raises(JamshearError) as e:
        with_law(smoke, **{key: "harmonic"})
    msg = str(e.value)
    assert msg.startswith(f"config error: system.{key}") and "\n" not in msg


def test_dataset_records_the_law(tmp_path: Path) -> None:
    hertz = [
        write_fake_run(tmp_path / f"h{k}.h5", seed=k, normal="hertz", tangential="mindlin")
        for k in (1, 2)
    ]
    out = dataset.aggregate(hertz, tmp_path / "ds.nc")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert (ds.attrs["normal"], ds.attrs["tangential"]) == ("hertz", "mindlin")
    plain = write_fake_run(tmp_path / "p.h5", seed=3)
    out = dataset.aggregate([plain], tmp_path / "ds_plain.nc")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert "normal" not in ds.attrs and "tangential" not in ds.attrs  # as before
    with pytest.raises(JamshearError, match="different contact laws"):
        dataset.aggregate([*hertz, plain], tmp_path / "mixed.nc")
    assert not (tmp_path / "mixed.nc").exists()


def test_every_table_of_the_laws_is_the_registrys() -> None:
    """The schema's enums and defaults, the command line's choices, the kernel codes and
    the predicted exponents all come from jamshear.engine.laws (one home)."""
    import yaml

    from jamshear.cli.parser import build_parser
    from jamshear.engine import contact, laws
    from jamshear.report.beyond import ALPHA, BETA

    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    system = schema["properties"]["system"]["properties"]
    for field in laws.FIELDS:
        assert tuple(system[field]["enum"]) == laws.names(field), field
        assert system[field]["default"] == laws.default(field), field
    sub = next(a for a in build_parser()._actions if a.dest == "cmd").choices
    for cmd in ("prepare", "compress", "shear", "bench"):
        opts = {a.dest: a for a in sub[cmd]._actions}
        for field in laws.FIELDS:
            assert tuple(opts[field].choices) == laws.names(field), (cmd, field)
    assert (contact.NORMAL_HOOKE, contact.NORMAL_HERTZ) == (0, 1)  # the cached kernels' codes
    assert (contact.TANGENTIAL_CONSTANT, contact.TANGENTIAL_MINDLIN) == (0, 1)
    assert ALPHA == {"hooke": 1.0, "hertz": 1.5} and BETA == {"constant": 0.0, "mindlin": 0.5}
