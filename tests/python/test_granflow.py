"""The Python module against the CLI's conventions and a committed report (pytest)."""
import json
import os
import re

import numpy as np
import pytest

import granflow

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
QUICK = os.path.join(ROOT, "reports", "quick")


def test_load_study_numbers_match_the_fit_document():
    study = granflow.load_study(QUICK)
    sp = study.state_points
    assert len(sp) == 6 and set(sp["cell"]) == {"H1"}
    assert sp["tau2"].notna().sum() >= 2  # the comparison below is not of NaNs alone
    for col in ["P_e", "phi_G", "phi_G_sem", "tau2", "tau2_sem", "N", "H"]:
        assert np.issubdtype(sp[col].dtype, np.number), col
    with open(os.path.join(QUICK, "data", "fits_H1.json"), encoding="utf-8") as f:
        fits = json.load(f)
    for row, ref in zip(sp.itertuples(), fits["state_points"]):
        assert row.label == ref["label"]
        assert row.phi_G == ref["phi_G"]["value"]
        # A tau the fit did not accept is null in the document and NaN in the frame.
        for got, want in [(row.tau2, ref["tau2"]["tau"]["value"]),
                          (row.tau2_sem, ref["tau2"]["tau"]["error"])]:
            assert (want is None and np.isnan(got)) or got == want
    m = study.fits.query("parameter == 'm'").iloc[0]
    assert m["value"] == fits["steady"]["phi_of_I"]["m"]["value"] and m["status"] == "ok"
    # one series row per reversal state point and sample time (80 log-spaced times in
    # quick.json); the two steady-only points have no series
    assert study.series.groupby("label").size().tolist() == [80] * 4


def test_the_session_of_docs_python_md_runs():
    with open(os.path.join(ROOT, "docs", "python.md"), encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    assert blocks
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(blocks[0], "docs/python.md", "exec"), {})
    finally:
        os.chdir(cwd)


def test_prepare_shear_reversals_save_load(tmp_path):
    state = granflow.prepare(n=60, length=10, pressure=50, stiffness_number=1e4, strain=15, seed=2)
    assert state.summary["cell"]["N"] == 60 and state.cell["N"] == 60
    a = state.arrays()
    assert a["x"].shape == a["body"].shape and (a["body"] == 0).sum() == 60
    result = granflow.shear(state, strain=3, discard=1)
    assert isinstance(result["profiles"]["phi"]["mean"], np.ndarray)
    assert result["walls"]["P"]["mean"] > 0
    rev = granflow.reversals(state, half_period=1.0, cycles=1, times=[0.1, 0.5, 1.0], bins=4)
    assert rev["time"].shape == (6,) and rev["phi"].shape == (6, 4)
    assert set(rev["direction"]) == {-1.0, 1.0}
    path = str(tmp_path / "s.gfc")
    state.save(path)
    back = granflow.load(path)
    for k, v in state.arrays().items():
        np.testing.assert_array_equal(v, back.arrays()[k])
    # The same run twice gives the same numbers (deterministic, like the CLI).
    again = granflow.prepare(n=60, length=10, pressure=50, stiffness_number=1e4, strain=15, seed=2)
    np.testing.assert_array_equal(again.arrays()["x"], granflow.prepare(
        n=60, length=10, pressure=50, stiffness_number=1e4, strain=15, seed=2).arrays()["x"])


def test_options_change_what_they_claim():
    # Deposited walls: 5 strain is too short for the default walls' bulk packing.
    base = dict(n=60, length=10, pressure=50, stiffness_number=1e4, strain=5, seed=2,
                walls="deposit")
    ref = granflow.prepare(**base).arrays()["x"]
    for key, value in [("seed", 3), ("friction", 0.1), ("restitution", 0.9), ("walls", "bulk"),
                       ("damping", "lammps"), ("tangential_damping", 0.5)]:
        opts = dict(base, **{key: value})
        if key == "walls":
            opts["strain"] = 20
        got = granflow.prepare(**opts).arrays()["x"]
        assert got.shape != ref.shape or not np.array_equal(got, ref), key
    # The default walls are the bulk-cut ones.
    default = dict(base, strain=20)
    del default["walls"]
    assert "bulk_walls" in granflow.prepare(**default).summary
    assert "bulk_walls" not in granflow.prepare(**dict(default, walls="deposit")).summary


def test_bad_options_name_the_key():
    with pytest.raises(ValueError, match="unknown option 'presure'"):
        granflow.prepare(n=60, presure=50, stiffness_number=1e4)
    with pytest.raises(ValueError, match="restitution"):
        granflow.prepare(n=60, length=10, pressure=50, stiffness_number=1e4, restitution=1.5)
    with pytest.raises(ValueError, match="walls: unknown wall model 'rough'"):
        granflow.prepare(n=60, length=10, pressure=50, stiffness_number=1e4, walls="rough")
    with pytest.raises(ValueError, match="no data/state_points.csv"):
        granflow.load_study(ROOT)
