"""erythro.tweezers_ramp and erythro.deflation on small networks: the studies' numbers behave
as the physics says, scenes are read like the program's, and bad keys are refused."""
import pathlib

import numpy as np
import pytest

import erythro

ROOT = pathlib.Path(__file__).resolve().parents[2]
SMALL = dict(level=3, vertices=500, seed=1)


@pytest.fixture(scope="module")
def ramp():
    return erythro.tweezers_ramp(force_max_pN=100, steps=2, snapshots_pN=[100],
                                 experiment=erythro.MILLS2004, **SMALL)


def test_ramp_stretches_along_the_force(ramp):
    c = ramp["curve"]
    assert list(c["force_pN"]) == [0, 50, 100]
    assert np.all(np.diff(c["axial_um"]) > 0) and np.all(np.diff(c["transverse_um"]) < 0)
    # Every diameter carries its error estimate, within the default accuracy of 1e-4.
    assert np.all(c["axial_err_um"] <= 1e-4 * c["axial_um"])
    assert ramp["converged"] and len(ramp["steps"]) == 3
    assert all(s["minimum"] == "verified" for s in ramp["steps"])
    # A generated network is stress-free where it starts, and coarse-grained to its links.
    assert ramp["parameters"]["reference"] == "per_link" and ramp["coarse_grained"]
    assert ramp["snapshots"][100.0].shape == (500, 3)
    assert ramp["experiment"]["compared_points"] > 0, "Mills 2004 points inside 0-100 pN"


def test_ramp_diameters_are_those_of_its_shapes(ramp):
    start = ramp["start"].vertices
    a, t = erythro.tweezers_diameters(ramp["snapshots"][100.0], start)
    assert a == pytest.approx(ramp["curve"]["axial_um"][-1], rel=1e-12)
    assert t == pytest.approx(ramp["curve"]["transverse_um"][-1], rel=1e-12)


def test_ramp_from_a_scene_with_keyword_overrides(tmp_path):
    r = erythro.tweezers_ramp(scene=ROOT / "studies" / "scenes" / "fig8.toml", force_max_pN=50, steps=1, snapshots_pN=[], k_bend=300, **SMALL)
    assert r["scene"].endswith("fig8.toml")
    assert r["parameters"]["k_bend_kBT"] == 300
    assert list(r["curve"]["force_pN"]) == [0, 50]
    assert "experiment" in r  # the scene's experiment file, relative to the scene


def test_scene_errors_name_file_and_key(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('study = "stretch"\n[stretch]\nforce_max = 100\n')
    with pytest.raises(erythro.Error, match=r"bad.toml:3.*force_max"):
        erythro.tweezers_ramp(scene=str(scene), **SMALL)
    scene.write_text('study = "deflate"\n')
    with pytest.raises(erythro.Error, match="deflate"):
        erythro.tweezers_ramp(scene=str(scene), **SMALL)
    with pytest.raises(erythro.Error, match="force_max_pN"):
        erythro.tweezers_ramp(force_max_pN=-1, **SMALL)
    with pytest.raises(erythro.Error, match="hardening_beta"):
        erythro.tweezers_ramp(hardening_beta=-1, **SMALL)


def test_ramp_writes_its_outputs_when_asked(tmp_path):
    erythro.tweezers_ramp(force_max_pN=50, steps=1, out=tmp_path, **SMALL)
    assert (tmp_path / "tweezers.csv").exists() and (tmp_path / "tweezers.checkpoint").exists()


def test_deflation_keeps_area_and_reaches_its_volume():
    d = erythro.deflation(k_bend_kBT=[200], inplane_scaled_k_bend_kBT=[], steps=4,
                          stability=False, final_volume_fraction=0.8, **SMALL)
    (case,) = d["cases"]
    assert case["k_bend_kBT"] == 200 and case["shape"] in ("discocyte", "stomatocyte", "other")
    sphere = d["sphere"]
    assert sphere.area_nm2 == pytest.approx(134.1e6, rel=1e-12)
    assert {b["branch"] for b in case["branches"]} >= {"deflation", "biconcave_start"}
    for b in case["branches"]:
        m = sphere.with_vertices(b["vertices"])
        assert m.volume_nm3 == pytest.approx(0.8 * sphere.volume_nm3, rel=0.01)
        assert m.area_nm2 == pytest.approx(sphere.area_nm2, rel=0.01)
    assert d["parameters"]["k_bend_kBT"] > 0 and d["coarse_grained"]


def test_ctrl_c_stops_a_ramp_and_its_checkpoint_resumes(tmp_path):
    import os
    import signal
    import threading
    import time

    # The signal once a step is in the checkpoint (a fixed delay raced a loaded machine).
    def interrupt_after_the_first_step():
        while not list(tmp_path.glob("**/tweezers.checkpoint")):
            time.sleep(0.02)
        os.kill(os.getpid(), signal.SIGINT)

    watcher = threading.Thread(target=interrupt_after_the_first_step, daemon=True)
    watcher.start()
    with pytest.raises(KeyboardInterrupt, match="tweezers_ramp: interrupted"):
        erythro.tweezers_ramp(force_max_pN=200, steps=40, out=tmp_path, **SMALL)
    watcher.join()
    # The steps done are in the checkpoint; resuming finishes the same ramp.
    r = erythro.tweezers_ramp(force_max_pN=200, steps=40, out=tmp_path, resume=True, **SMALL)
    assert r["resumed_steps"] > 0 and len(r["curve"]["force_pN"]) == 41


def test_ctrl_c_stops_a_deflation():
    import os
    import signal
    import threading

    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="deflation: interrupted"):
        erythro.deflation(level=4, vertices=1800, k_bend_kBT=[69], inplane_scaled_k_bend_kBT=[],
                          stability=False)
    timer.join()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_ramp_of_the_program_resumes_in_python(program, tmp_path):
    """One call path: the program and the module run studies::run_stretch, so a ramp the
    program checkpointed is the same ramp to Python (same fingerprint), taken from the
    checkpoint step for step, and its numbers are the program's."""
    import csv
    import subprocess

    if program is None:
        pytest.skip("the erythro program is not built")
    subprocess.run([program, "stretch", "--level", "3", "--vertices", "500", "--seed", "1",
                    "--force-max", "100", "--steps", "2", "--out", str(tmp_path), "--no-plot",
                    "--quiet"], check=True)
    r = erythro.tweezers_ramp(force_max_pN=100, steps=2, out=tmp_path, resume=True, **SMALL)
    assert r["resumed_steps"] == 3
    with open(tmp_path / "tweezers.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(row["axial_um"]) for row in rows] == pytest.approx(
        list(r["curve"]["axial_um"]), rel=1e-9)  # the CSV has 10 digits


def test_md_samples_a_thermostatted_run():
    r = erythro.md(steps=300, tweezers_force_pN=20, relax="loaded", sample_every=50, **SMALL)
    s = r["samples"]
    assert list(s["step"]) == [0, 50, 100, 150, 200, 250, 300]
    assert s["temperature_K"][0] == pytest.approx(300)  # the start velocities at T0
    assert r["settings"]["initial_temperature_K"] == 300  # unset: T0
    # From the minimum, half the kinetic energy goes into the potential at once (equipartition);
    # the thermostat (tau = 300 steps) then brings T back towards T0.
    assert 100 < r["averages"]["temperature_K"]["mean"] < 400
    assert r["completed"] and not r["failure"] and r["relaxation"]["iterations"] >= 0
    assert r["final"].shape == (500, 3) and r["mean"].shape == (500, 3)
    assert np.all(np.isfinite(s["axial_um"])) and r["start"].vertices.shape == (500, 3)


def test_md_settings_are_checked_by_key():
    with pytest.raises(erythro.Error, match=r"omega_dt must be in \(0, 0.3\], not 0.5"):
        erythro.md(omega_dt=0.5, **SMALL)
    with pytest.raises(erythro.Error, match="relax: unknown value 'hot'"):
        erythro.md(relax="hot", **SMALL)


def test_md_check_compares_the_runs_with_newton():
    r = erythro.md_check(forces_pN=[5], thermal_steps=200, damped_max_steps=200,
                         damped_residual_pN=1e-3, **SMALL)
    f = r["forces"][0]
    assert f["force_pN"] == 5 and f["newton"]["converged"]
    assert r["settings"]["equilibration_steps"] == 50  # unset: a quarter of thermal_steps
    assert f["md"]["steps"] == 200 and f["damped"]["steps"] <= 200


# A liquefied network at test size (449 particles, as tests/studies/test_cli.cpp's): the
# settings as keywords named by their scene table (start_delete is [start] delete).
SMALL_LIQUID = dict(start_icosahedron_level=3, start_delete=193, surface_radius_start_nm=492.4,
                    surface_radius_end_nm=404.6, schedule_transform_steps=1000,
                    schedule_kT_start=0.8, schedule_kT_step=0.4, schedule_stage_steps=500,
                    schedule_equilibrate_steps=1000)


def test_generate_makes_a_network_and_its_statistics(tmp_path, monkeypatch):
    monkeypatch.setenv("ERYTHRO_CACHE_DIR", str(tmp_path / "cache"))
    g = erythro.generate(out=tmp_path / "g", **SMALL_LIQUID)
    assert g["vertices"] == 449 and g["mesh"].num_vertices == 449
    assert g["settings"]["start"]["delete"] == 193
    assert g["triangulation_degree_histogram"]["6"] > 50  # a Lennard-Jones inherent structure
    assert sum(g["degree_histogram"].values()) == pytest.approx(100)
    assert g["area_um2"] == pytest.approx(g["mesh"].area_nm2 * 1e-6, rel=1e-12)
    assert (tmp_path / "g" / "stats.json").exists()
    assert list((tmp_path / "cache" / "networks").glob("network-*.ply"))


def test_generate_reads_scenes_and_refuses_bad_keywords(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('study = "generate"\n[schedule]\ndt_tau = 0.5\n')
    with pytest.raises(erythro.Error, match=r"bad.toml:3: schedule.dt_tau must be in \(0, 0.1\)"):
        erythro.generate(scene=scene)
    with pytest.raises(erythro.Error, match="unknown keyword 'kT_start'.*schedule_kT_start"):
        erythro.generate(kT_start=1)
    with pytest.raises(erythro.Error, match="start.from: unknown value 'disk'"):
        erythro.generate(start_from="disk")
    with pytest.raises(erythro.Error, match="mesh files"):
        erythro.generate(mesh_units="um")


def test_fig4_relaxes_both_bending_models_from_the_surface():
    f = erythro.fig4(level=3, vertices=500, seed=1)
    assert f["start"]["distance_max_nm"] < 1e-6  # mapped onto Eq. 14
    assert f["network"]["vertices"] == 500
    for model in ("eq4", "eq15"):
        assert f[model]["minimum"] == "verified"
        assert f[model]["relaxed"].num_vertices == 500
        assert f[model]["diameter_um"] == pytest.approx(f["analytic"]["diameter_um"], rel=0.1)
        assert f[model]["distance_max_nm"] > 0  # relaxed off the surface (a coarse network)


def test_ctrl_c_stops_the_generator_between_stages(tmp_path, monkeypatch):
    import os
    import signal
    import threading
    import time

    monkeypatch.setenv("ERYTHRO_CACHE_DIR", str(tmp_path / "cache"))
    long_hold = dict(SMALL_LIQUID, schedule_equilibrate_steps=10_000_000)  # hours, uninterrupted
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt, match="erythro.generate: interrupted"):
        erythro.generate(out=tmp_path / "g", **long_hold)
    timer.join()
    assert time.monotonic() - t0 < 60
    assert not (tmp_path / "g" / "stats.json").exists()  # nothing half-written
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
