"""erythro.calibrate on data the model itself made (as tests/studies/test_calibration.cpp): the
tweezers ramp of a small cell at known parameters, written as an experiment, is fitted from a
scene with keyword overrides and must be recovered; bad keys are refused before any ramp."""
import csv
import json

import numpy as np
import pytest

import erythro

CELL = dict(level=3, vertices=642, seed=1, shape="biconcave")
BAR_UM = 0.05
# Tight: this cell stretched to 30 pN has two minima 0.012 um apart in the transverse diameter,
# and a ramp at the default accuracy can end on either.
ACCURACY = 1e-8


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    """The model's curve at p = 10 nm, Lmax/L0 = 2.8 (0 to 30 pN in 3 steps) as tweezers data,
    the transverse diameter as the microscope sees it (the width, calibrate's default)."""
    r = erythro.tweezers_ramp(force_max_pN=30, steps=3, snapshots_pN=[], accuracy=ACCURACY,
                              p=10.0, lmax_ratio=2.8, **CELL)
    assert r["converged"]
    path = tmp_path_factory.mktemp("calibrate") / "truth.csv"
    c = r["curve"]
    rows = "".join(f"{F:.17g},{a:.17g},{BAR_UM},{t:.17g},{BAR_UM}\n"
                   for F, a, t in zip(c["force_pN"], c["axial_um"],
                                      [step["width_um"] for step in r["steps"]]))
    path.write_text("force_pN,axial_um,axial_err_um,transverse_um,transverse_err_um\n" + rows)
    return path


def scene_next_to(data, text):
    scene = data.parent / "calibrate.toml"
    scene.write_text('study = "calibrate"\n' + text)
    return scene


def test_calibrate_recovers_the_parameters_of_its_own_curve(truth, tmp_path):
    # Started 10% off (from the preset the fit follows another branch of equilibria); the
    # scene's p is overridden by the keyword, its experiment is relative to the scene.
    scene = scene_next_to(truth, f"""
[network]
level = 3
vertices = 642
[parameters]
p = 5.0
lmax_ratio = 2.95
[calibrate]
parameters = ["p", "lmax_ratio"]
lower = [1.0, 1.5]
upper = [50.0, 10.0]
experiment = "{truth.name}"
steps = 3
tolerance = 1e-6
chi2_tolerance = 0
accuracy = {ACCURACY}
""")
    r = erythro.calibrate(scene=scene, p=9.0, heldout=truth, out=tmp_path)
    assert r["converged"], r["message"]
    p, lmax = r["parameters"]["p"], r["parameters"]["lmax_ratio"]
    assert p["start"] == 9.0 and lmax["start"] == 2.95 and p["upper"] == 50.0
    # To the equilibria's accuracy, as the C++ test.
    assert p["value"] == pytest.approx(10.0, abs=0.01)
    assert lmax["value"] == pytest.approx(2.8, abs=2e-3)
    assert r["chi2"] < 1e-4 and p["sd"] > 0 and r["ramps"] <= 15
    assert r["fit"]["mean_rel_err_axial"] < 1e-5
    assert r["heldout"]["within_bars_axial"] == r["heldout"]["within_bars_transverse"] == 4
    assert r["correlation"][0][0] == pytest.approx(1.0, abs=1e-12)
    assert r["experiment"] == str(truth) and r["scene"] == str(scene)
    c = r["curve"]
    assert list(c["force_pN"]) == [0, 10, 20, 30]
    data = erythro.read_experiment(truth)
    assert c["axial_um"] == pytest.approx([d["axial_um"] for d in data], abs=1e-4)
    assert np.all(c["transverse_sd_um"][1:] > 0)
    # `out` holds what the program writes: the returned dict is calibration.json and its
    # curve calibration.csv (10 and 6 digits).
    saved = json.loads((tmp_path / "calibration.json").read_text())
    assert saved == {k: v for k, v in r.items() if k != "curve"}
    with open(tmp_path / "calibration.csv") as f:
        rows = list(csv.DictReader(f))
    for key in c:
        assert [float(row[key]) for row in rows] == pytest.approx(list(c[key]), rel=1e-5)


def test_calibrate_refuses_bad_keys_before_any_ramp(truth):
    small = dict(experiment=truth, **CELL)
    with pytest.raises(erythro.Error, match="unknown parameter 'tolerence'"):
        erythro.calibrate(tolerence=1e-3, **small)
    with pytest.raises(erythro.Error, match="tolerance must be positive, not 0"):
        erythro.calibrate(tolerance=0, **small)
    with pytest.raises(erythro.Error, match="parameters: unknown value 'persistence'"):
        erythro.calibrate(fit=["p", "persistence"], **small)
    with pytest.raises(erythro.Error, match="parameters: expected a list of names, got p"):
        erythro.calibrate(fit="p", **small)
    with pytest.raises(erythro.Error, match="calibrate.lower: 1 values for 2 parameters"):
        erythro.calibrate(lower=[1.0], **small)
    with pytest.raises(erythro.Error, match="fit="):
        erythro.calibrate(parameters=["p"], **small)
    with pytest.raises(erythro.Error, match=r"presolve_levels: 3 is not a whole level .*\(3\)"):
        erythro.calibrate(presolve_levels=[3], **small)
    with pytest.raises(erythro.Error, match="transverse: unknown value 'D_T'"):
        erythro.calibrate(transverse="D_T", **small)
    with pytest.raises(erythro.Error, match="calibrate.experiment: no data to fit"):
        erythro.calibrate(**CELL)
    scene = scene_next_to(truth, "[calibrate]\nmax_iteration = 3\n")
    with pytest.raises(erythro.Error, match=r"calibrate.toml:3.*calibrate.max_iteration"):
        erythro.calibrate(scene=scene, **small)


def test_calibrate_takes_a_mesh_and_returns_a_fit_that_did_not_converge(truth):
    """A Mesh in memory is the start (as for tweezers_ramp); a fit stopped by max_iterations is
    returned, not raised (the program's exit code 4)."""
    net = erythro.make_network(**CELL)
    r = erythro.calibrate(net, fit=["p"], experiment=truth, steps=1, max_iterations=1,
                          coarse_grain=True, reference="per_link")
    assert r["network"] == "mesh" and r["parameters"]["p"]["start"] == 7.5  # the preset's
    assert not r["converged"] and "Maximum number of iterations" in r["message"]
    assert r["iterations"] == 1 and r["ramps"] >= 2 and len(r["curve"]["force_pN"]) == 2
