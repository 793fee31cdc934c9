"""The analysis settings have one home: ANALYSIS_DEFAULTS, which the schema must repeat.

The config schema fills its ``default`` values into every loaded config, and
``analysis_settings`` fills ANALYSIS_DEFAULTS into whatever block it gets (a config
loaded without the schema, a test's dict); if the two lists drifted apart the same
config would be analysed with two different rules depending on how it was read.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from jamshear.analysis import (
    ANALYSIS_DEFAULTS,
    analysis_settings,
    phi_c_table,
    phi_c_table_from_settings,
)
from jamshear.errors import JamshearError

SCHEMA = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"


def _schema() -> dict:
    return yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))


def test_schema_defaults_equal_analysis_defaults():
    props = _schema()["properties"]["analysis"]["properties"]
    # the same keys: a key the analysis reads must be allowed by the schema, and the
    # schema must not allow a key the analysis ignores
    assert set(props) == set(ANALYSIS_DEFAULTS)
    # gamma0_phi_c has no default of its own in the schema: load_config fills it from
    # phi_c.gamma0 (the scan amplitude), whose default must then be the analysis default
    phi_c_gamma0 = _schema()["properties"]["phi_c"]["properties"]["gamma0"]["default"]
    schema_defaults = {k: v.get("default") for k, v in props.items() if k != "gamma0_phi_c"}
    schema_defaults["gamma0_phi_c"] = phi_c_gamma0
    for key, value in ANALYSIS_DEFAULTS.items():
        # YAML may give an int where the Python default is a float (1 vs 1.0): compare
        # values and, for numbers, that both are numbers of the same kind (bool aside)
        assert schema_defaults[key] == value, (key, schema_defaults[key], value)
        assert type(schema_defaults[key]) is type(value) or (
            isinstance(value, float) and isinstance(schema_defaults[key], (int, float))
        ), key
    assert "gamma0_phi_c" not in {k for k, v in props.items() if "default" in v}


def test_loaded_config_analysis_block_is_the_defaults():
    # the smallest valid config: after load_config (schema defaults filled), the
    # analysis block holds exactly ANALYSIS_DEFAULTS, so analysis_settings adds nothing
    from jamshear.pipeline.config import load_config

    cfg = load_config(Path(__file__).resolve().parents[2] / "config" / "smoke.yaml")
    block = {k: v for k, v in cfg["analysis"].items() if k not in ("G_th", "Q_phis")}
    for k, v in block.items():
        assert v == ANALYSIS_DEFAULTS[k] or k == "gamma0_phi_c", k
    st = analysis_settings(cfg)
    assert st["Q_phis"] == [0.85, 0.87]  # smoke.yaml's own value wins
    assert st["ignored_keys"] == []


def test_analysis_settings_merge():
    st = analysis_settings({"analysis": {"G_th": 2e-3, "scaling_mu": None, "typo_key": 1}})
    assert st["G_th"] == 2e-3
    assert st["scaling_mu"] is None  # an explicit null is kept (means "all mu")
    assert st["noise_factor"] == ANALYSIS_DEFAULTS["noise_factor"]
    assert st["ignored_keys"] == ["typo_key"]
    assert set(st) == set(ANALYSIS_DEFAULTS) | {"ignored_keys"}
    for empty in (None, {}, {"analysis": None}):
        st = analysis_settings(empty)
        assert {k: st[k] for k in ANALYSIS_DEFAULTS} == ANALYSIS_DEFAULTS
    # the result holds copies: changing it must not change the defaults
    st["Q_phis"].append(0.9)
    assert ANALYSIS_DEFAULTS["Q_phis"] == [0.845, 0.87]
    with pytest.raises(JamshearError, match="'analysis' must be a mapping"):
        analysis_settings({"analysis": [1, 2]})


def test_phi_c_table_from_settings_uses_the_criterion():
    from analysis_synthetic import make_dataset

    ds, _ = make_dataset()
    st = analysis_settings({"analysis": {"persist": 0, "noise_factor": 0.0}})
    got = phi_c_table_from_settings(ds, st)
    want = phi_c_table(ds, gamma0=1e-7, G_th=1e-3, noise_factor=0.0, persist=0)
    assert got.equals(want) and got["phi_c"].notna().any()
    # G_th above every G of the scan: no scan jams, so a mapping that dropped G_th fails
    st = analysis_settings({"analysis": {"G_th": 1e3}})
    assert phi_c_table_from_settings(ds, st)["phi_c"].isna().all()
    # an amplitude with no runs: no rows, so a mapping that dropped gamma0_phi_c fails
    st = analysis_settings({"analysis": {"gamma0_phi_c": 3e-3}})
    assert phi_c_table_from_settings(ds, st).empty
