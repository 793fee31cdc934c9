"""Tests of jamshear.engine.io: state / compression / run files, validation, comparison."""

from __future__ import annotations

import os

import h5py
import numpy as np
import pytest

from jamshear.engine import io
from jamshear.engine.params import ContactParams
from jamshear.engine.state import Neighbours, State, box_length_for
from jamshear.errors import JamshearError, SchemaError

N = 6


def make_state(with_neighbours: bool = True, seed: int = 1) -> State:
    rng = np.random.default_rng(seed)
    d = np.array([1.0, 1.0, 1.0, 1 / 1.4, 1 / 1.4, 1 / 1.4])
    L = box_length_for(d, 0.3)
    st = State.from_arrays(
        rng.uniform(0, L, (N, 2)),
        d,
        L,
        velocity=rng.normal(size=(N, 2)),
        angular_velocity=rng.normal(size=N),
        params=ContactParams(mu=0.1, history="coulomb-truncate"),
        strain=0.0125,
    )
    st.time, st.step, st.seed = 12.5, 250, 7
    st.force_prev = rng.normal(size=(N, 2))
    st.torque_prev = rng.normal(size=N)
    st.attrs = {"note": "hello", "count": 3, "ratio": 0.5, "skipped": None}
    if with_neighbours:
        st.neighbours = Neighbours(
            pairs=np.array([[0, 1], [0, 4], [2, 3], [3, 5]], dtype=np.int64),
            image=np.array([[0, 0], [1, 0], [0, -1], [0, 0]], dtype=np.int64),
            tangential_displacement=np.array([0.01, 0.0, -0.02, 0.0]),
            in_contact=np.array([1, 0, 1, 0], dtype=np.uint8),
            displacement=rng.normal(scale=0.01, size=(N, 2)),
            strain_since_build=0.003,
            skin=0.3,
        )
    return st


def assert_states_equal(a: State, b: State) -> None:
    for name in (
        "position",
        "velocity",
        "angular_velocity",
        "diameter",
        "mass",
        "force_prev",
        "torque_prev",
    ):
        x, y = getattr(a, name), getattr(b, name)
        assert y.dtype == np.float64, name
        assert np.array_equal(x, y), name
    for name in ("box_length", "dt", "strain", "time", "step", "seed", "params"):
        assert getattr(a, name) == getattr(b, name), name
    assert type(b.step) is int and type(b.seed) is int
    if a.neighbours is None:
        assert b.neighbours is None
        return
    na, nb = a.neighbours, b.neighbours
    assert nb is not None
    assert nb.pairs.dtype == np.int64 and nb.image.dtype == np.int64
    assert nb.in_contact.dtype == np.uint8
    for name in ("pairs", "image", "tangential_displacement", "in_contact", "displacement"):
        assert np.array_equal(getattr(na, name), getattr(nb, name)), name
    assert na.strain_since_build == nb.strain_since_build and na.skin == nb.skin


# ----------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("with_neighbours", [True, False])
def test_state_round_trip(tmp_path, with_neighbours):
    st = make_state(with_neighbours)
    p = tmp_path / "state.h5"
    io.save_state(p, st, attrs={"config": "n: 6\n"})
    back = io.load_state(p)
    assert_states_equal(st, back)
    assert back.attrs["note"] == "hello" and back.attrs["count"] == 3
    assert back.attrs["ratio"] == 0.5 and "skipped" not in back.attrs
    assert back.attrs["config"] == "n: 6\n"
    assert {"jamshear_version", "git_commit", "created_utc"} <= set(back.attrs)
    assert io.file_kind(p) == "state"
    with h5py.File(p, "r") as f:
        assert f.attrs["schema"] == io.STATE_SCHEMA
        assert isinstance(f.attrs["n"], np.int64) and isinstance(f.attrs["step"], np.int64)
        assert isinstance(f.attrs["box_length"], np.float64)
        assert isinstance(f.attrs["history"], str)
        assert f["contacts/pairs"].dtype == np.int64
        assert ("neighbours" in f) == with_neighbours
        if with_neighbours:
            # only the in-contact entries of the list
            assert f["contacts/pairs"][()].tolist() == [[0, 1], [2, 3]]
            assert f["contacts/tangential_displacement"][()].tolist() == [0.01, -0.02]
            assert f["neighbours/in_contact"].dtype == np.uint8
            assert f["particles/position"].compression is None
    if not with_neighbours:
        pairs, tdisp = back.attrs["_contacts"]
        assert pairs.shape == (0, 2) and tdisp.shape == (0,)


def test_contacts_seed_survive_resave(tmp_path):
    """A state without a list keeps its contacts through load -> save -> load."""
    p1, p2, p3 = tmp_path / "a.h5", tmp_path / "b.h5", tmp_path / "c.h5"
    io.save_state(p1, make_state(True))
    with h5py.File(p1, "r+") as f:
        del f["neighbours"]
    s1 = io.load_state(p1)
    pairs, tdisp = s1.attrs["_contacts"]
    assert pairs.tolist() == [[0, 1], [2, 3]] and tdisp.tolist() == [0.01, -0.02]
    io.save_state(p2, s1)
    s2 = io.load_state(p2)
    assert np.array_equal(s2.attrs["_contacts"][0], pairs)
    io.save_state(p3, s2)
    assert io.compare_files(p2, p3) == []


def test_save_state_into_group_of_existing_file(tmp_path):
    p = tmp_path / "x.h5"
    io.save_state(p, make_state(False, seed=2))
    io.save_state(p, make_state(True, seed=3), group="/final_state")
    assert_states_equal(make_state(True, seed=3), io.load_state(p, group="/final_state"))
    assert_states_equal(make_state(False, seed=2), io.load_state(p))


def test_unstorable_attr_rejected(tmp_path):
    st = make_state()
    st.attrs["bad"] = {"a": 1}
    with pytest.raises(JamshearError, match="bad"):
        io.save_state(tmp_path / "s.h5", st)
    assert list(tmp_path.iterdir()) == []


def test_nan_state_is_not_written(tmp_path):
    st = make_state()
    st.position[2, 1] = np.nan
    with pytest.raises(SchemaError, match="/particles/position"):
        io.save_state(tmp_path / "s.h5", st)
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- broken files


def _break(path, how):
    with h5py.File(path, "r+") as f:
        if how == "mass_shape":
            del f["particles/mass"]
            f["particles/mass"] = np.ones((3, 2))
        elif how == "no_position":
            del f["particles/position"]
        elif how == "schema":
            f.attrs["schema"] = "something.else"
        elif how == "nan_position":
            pos = f["particles/position"][()]
            pos[1, 0] = np.nan
            f["particles/position"][...] = pos
        elif how == "int_mass":
            del f["particles/mass"]
            f["particles/mass"] = np.ones(N, dtype=np.int64)
        elif how == "no_step":
            del f.attrs["step"]
        elif how == "float_step":
            f.attrs["step"] = 2.5
        elif how == "version":
            f.attrs["schema_version"] = np.int64(99)
        elif how == "pair_range":
            f["neighbours/pairs"][0] = [1, 0]
        elif how == "no_skin":
            del f["neighbours"].attrs["skin"]
        elif how == "in_contact_shape":
            del f["neighbours/in_contact"]
            f["neighbours/in_contact"] = np.zeros(3, dtype=np.uint8)


@pytest.mark.parametrize(
    "how, pattern",
    [
        ("mass_shape", r"field /particles/mass: expected shape \(N,\)=\(6,\), got \(3, 2\)"),
        ("no_position", r"field /particles/position: missing"),
        (
            "schema",
            r"attribute schema: expected one of jamshear.state.*, got 'something.else'",
        ),
        ("nan_position", r"field /particles/position: contains NaN"),
        ("int_mass", r"field /particles/mass: expected dtype float"),
        ("no_step", r"attribute step: missing"),
        ("float_step", r"attribute step: expected an integer"),
        ("version", r"attribute schema_version: 99 is not supported"),
        ("pair_range", r"field /neighbours/pairs: entry 0 = \(1, 0\)"),
        ("no_skin", r"attribute skin of /neighbours: missing"),
        ("in_contact_shape", r"field /neighbours/in_contact: expected shape \(K,\)=\(4,\)"),
    ],
)
def test_broken_state_file(tmp_path, how, pattern):
    p = tmp_path / "s.h5"
    io.save_state(p, make_state())
    _break(p, how)
    with pytest.raises(SchemaError, match=pattern) as e:
        io.load_state(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}: ") and "\n" not in msg


def test_truncated_file(tmp_path):
    p = tmp_path / "s.h5"
    io.save_state(p, make_state())
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(SchemaError, match="not a readable HDF5 file") as e:
        io.load_state(p)
    assert str(e.value).startswith(f"{p}: ")


def test_garbage_file(tmp_path):
    p = tmp_path / "g.h5"
    p.write_bytes(b"this is not hdf5 at all\n" * 50)
    with pytest.raises(SchemaError, match=rf"^{p}: not a readable HDF5 file \("):
        io.load_state(p)
    with pytest.raises(SchemaError, match="not a readable HDF5 file"):
        io.file_kind(p)


def test_missing_file(tmp_path):
    p = tmp_path / "nope.h5"
    with pytest.raises(JamshearError, match=rf"^{p}: no such file$"):
        io.load_state(p)


def test_file_kind_unknown(tmp_path):
    p = tmp_path / "x.h5"
    with h5py.File(p, "w") as f:
        f.attrs["schema"] = "other"
    with pytest.raises(SchemaError, match="attribute schema: expected one of"):
        io.file_kind(p)


# ----------------------------------------------------------------------------- compression

COMP_ATTRS = {
    "k_n": 1.0,
    "k_t": 1.0,
    "eta_n": 1.0,
    "eta_t": 1.0,
    "mu": 0.1,
    "history": "coulomb-truncate",
    "seed": 7,
    "n": N,
    "dphi": 1e-3,
    "T_th": 1e-8,
    "phi_init": 0.3,
}


def _log(k: int) -> dict[str, np.ndarray]:
    return {
        "phi": np.linspace(0.3, 0.31, k),
        "pressure": np.zeros(k),
        "Z": np.full(k, np.nan),
        "Z_raw": np.zeros(k),
        "relax_steps": np.arange(k),
        "T_final": np.full(k, 1e-9),
        "n_contacts": np.zeros(k, dtype=np.int64),
    }


def _state_at(phi: float, seed: int = 1) -> State:
    st = make_state(seed=seed)
    st.box_length = box_length_for(st.diameter, phi)
    return st


def test_compression_round_trip(tmp_path):
    p = tmp_path / "c.h5"
    with io.CompressionWriter(p, COMP_ATTRS) as w:
        for phi in (0.3, 0.305, 0.31):
            w.add_state(phi, _state_at(phi))
        w.set_log(_log(4))
    assert io.file_kind(p) == "compression"
    assert io.list_states(p) == [0.3, 0.305, 0.31]
    st = io.load_state(p, phi=0.305)
    assert st.phi == pytest.approx(0.305)
    assert_states_equal(_state_at(0.305), st)
    log = io.read_compression_log(p)
    assert set(log) == set(io.COMPRESSION_LOG_COLUMNS)
    assert log["relax_steps"].dtype == np.int64 and len(log["phi"]) == 4
    assert np.isnan(log["Z"]).all()
    assert [f.name for f in tmp_path.iterdir()] == ["c.h5"]


def test_compression_missing_phi_lists_nearest(tmp_path):
    p = tmp_path / "c.h5"
    with io.CompressionWriter(p, COMP_ATTRS) as w:
        for phi in (0.3, 0.305, 0.31):
            w.add_state(phi, _state_at(phi))
        w.set_log(_log(0))
    with pytest.raises(JamshearError, match=r"phi=0\.306 is not saved.*0\.3, 0\.305, 0\.31"):
        io.load_state(p, phi=0.306)
    with pytest.raises(JamshearError, match="choose a state with phi="):
        io.load_state(p)
    with h5py.File(p, "r+") as f:
        f["states/0.31/particles/position"][0, 0] = np.inf
    with pytest.raises(SchemaError, match=r"field /states/0\.31/particles/position: contains NaN"):
        io.load_state(p, phi=0.31)


def test_state_file_phi_must_match(tmp_path):
    p = tmp_path / "s.h5"
    io.save_state(p, _state_at(0.3))
    assert io.load_state(p, phi=0.3).phi == pytest.approx(0.3)
    with pytest.raises(
        JamshearError, match=r"holds a state at phi=0\.3, not the requested phi=0\.5"
    ):
        io.load_state(p, phi=0.5)


def test_compression_writer_exception_leaves_nothing(tmp_path):
    p = tmp_path / "c.h5"
    with pytest.raises(RuntimeError, match="boom"):
        with io.CompressionWriter(p, COMP_ATTRS) as w:
            w.add_state(0.3, _state_at(0.3))
            w.set_log(_log(1))
            raise RuntimeError("boom")
    assert os.listdir(tmp_path) == []


def test_compression_writer_requires_log_and_attrs(tmp_path):
    p = tmp_path / "c.h5"
    with pytest.raises(JamshearError, match="set_log"):
        with io.CompressionWriter(p, COMP_ATTRS) as w:
            w.add_state(0.3, _state_at(0.3))
    assert os.listdir(tmp_path) == []
    bad = dict(COMP_ATTRS)
    del bad["dphi"]
    with pytest.raises(SchemaError, match="attribute dphi: missing"):
        io.CompressionWriter(p, bad)
    with pytest.raises(JamshearError, match="packing fraction"):
        with io.CompressionWriter(p, COMP_ATTRS) as w:
            w.add_state(0.35, _state_at(0.3))
    assert os.listdir(tmp_path) == []


# ----------------------------------------------------------------------------- run files


def _run_attrs() -> dict:
    return {
        "phi": 0.3,
        "mu": 0.1,
        "gamma0": 1e-3,
        "omega": 1e-3,
        "seed": 7,
        "n": N,
        "periods": 2,
        "measure_period": 2,
        "samples_per_period": 5,
        "dt": 0.05,
        "T_start": float("nan"),
        "T_at_start": float("nan"),
        "relax_steps_before_shear": 0,
        "k_n": 1.0,
        "k_t": 1.0,
        "eta_n": 1.0,
        "eta_t": 1.0,
        "history": "paper",
        "G_storage": 0.1,
        "G_loss": 0.01,
        "G_storage_noise": 1e-4,
        "G_loss_noise": 1e-5,
        "pressure": 0.02,
        "Z": 3.5,
        "n_slide_gain": 0,
        "source": "c.h5",
        "config": "x: 1\n",
    }


def _run_tables(s: int = 10) -> tuple[dict, dict]:
    rng = np.random.default_rng(3)
    ts = {c: rng.normal(size=s) for c in io.RUN_TIMESERIES_COLUMNS}
    mod = {
        "period": np.array([1, 2]),
        "G_storage": np.array([0.1, 0.11]),
        "G_loss": np.array([0.01, 0.011]),
        "G_storage_noise": np.array([np.nan, 1e-4]),
        "G_loss_noise": np.array([np.nan, 1e-5]),
    }
    return ts, mod


def test_run_round_trip(tmp_path):
    p = tmp_path / "run.h5"
    ts, mod = _run_tables()
    st = make_state()
    io.write_run(p, attrs=_run_attrs(), timeseries=ts, moduli=mod, final_state=st)
    assert io.file_kind(p) == "run"
    r = io.read_run(p)
    assert set(r) == {"attrs", "timeseries", "moduli"}
    for k, v in _run_attrs().items():
        if isinstance(v, float) and np.isnan(v):
            assert np.isnan(r["attrs"][k])
        else:
            assert r["attrs"][k] == v and type(r["attrs"][k]) is type(v), k
    for c in ts:
        assert np.array_equal(r["timeseries"][c], ts[c])
    for c in mod:
        assert np.array_equal(r["moduli"][c], mod[c], equal_nan=True)
    assert r["moduli"]["period"].dtype == np.int64
    assert_states_equal(st, io.load_state(p, group="/final_state"))
    assert_states_equal(st, io.load_state(p))  # run files default to /final_state


def test_run_validation(tmp_path):
    p = tmp_path / "run.h5"
    ts, mod = _run_tables()
    bad_ts = dict(ts, sigma=np.zeros(9))
    with pytest.raises(SchemaError, match=r"field /timeseries/sigma: expected shape \(S,\)"):
        io.write_run(p, attrs=_run_attrs(), timeseries=bad_ts, moduli=mod, final_state=None)
    attrs = _run_attrs()
    del attrs["omega"]
    with pytest.raises(SchemaError, match="attribute omega: missing"):
        io.write_run(p, attrs=attrs, timeseries=ts, moduli=mod, final_state=None)
    assert os.listdir(tmp_path) == []
    io.write_run(p, attrs=_run_attrs(), timeseries=ts, moduli=mod, final_state=None)
    with h5py.File(p, "r+") as f:
        del f["moduli/G_loss"]
    with pytest.raises(SchemaError, match=rf"^{p}: field /moduli/G_loss: missing$"):
        io.read_run(p)


# ----------------------------------------------------------------------------- compare


def test_compare_files(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    st = make_state()
    io.save_state(a, st)
    io.save_state(b, st)
    with h5py.File(b, "r+") as f:
        f.attrs["created_utc"] = "1999-01-01T00:00:00Z"
    assert io.compare_files(a, b) == []
    st2 = st.copy()
    st2.position[3, 1] = np.nextafter(st2.position[3, 1], np.inf)
    io.save_state(b, st2)
    diffs = io.compare_files(a, b)
    assert len(diffs) == 1
    assert diffs[0].startswith("/particles/position: values differ at 1 of 12 elements")
    assert "(3, 1)" in diffs[0]
    with h5py.File(b, "r+") as f:
        f.attrs["created_utc"] = "1999-01-01T00:00:00Z"
    assert len(io.compare_files(a, b)) == 1
    diffs = io.compare_files(a, b, ignore_attrs=set())
    assert any(d.startswith("/: attribute created_utc: ") for d in diffs) and len(diffs) == 2


def test_compare_files_attrs_and_structure(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    io.save_state(a, make_state(True))
    st = make_state(False)
    st.time = 13.0
    io.save_state(b, st)
    diffs = io.compare_files(a, b)
    assert any(d.startswith("/neighbours: only in") for d in diffs)
    assert any(d.startswith("/: attribute time: 12.5 != 13.0") for d in diffs)
    assert any(d.startswith("/contacts/pairs: dtype/shape") for d in diffs)
    # NaN in the same place compares equal, bits elsewhere differ
    with h5py.File(a, "r+") as fa, h5py.File(b, "r+") as fb:
        fa["x"] = np.array([np.nan, 0.0])
        fb["x"] = np.array([np.nan, -0.0])
    diffs = io.compare_files(a, b)
    assert any(
        d.startswith("/x: values differ at 1 of 2 elements (first at index (1,)") for d in diffs
    )
