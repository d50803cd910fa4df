"""erythro sweep (docs/sweeps.md) on a local Dask cluster of 2 worker processes on loopback: the
table is complete and equal to a serial run's, a killed worker loses no point and repeats none,
an interrupted and resumed sweep equals an uninterrupted one, a failing point is recorded, and a
bad scene is refused naming its key. The sweep is studies/scenes/sweep_example.toml (12 coarse
tweezers ramps, about a second each)."""
import csv
import glob
import json
import logging
import math
import os
import signal
import subprocess
import sys
import threading
import time

import pathlib

import pytest

from erythro import sweep

# tornado, under distributed 2022.12, on Python 3.11.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")

ROOT = pathlib.Path(__file__).resolve().parents[2]

EXAMPLE = ROOT / "studies" / "scenes" / "sweep_example.toml"
IDS = [f"p{i:03d}" for i in range(12)]
# Columns that say where and how long a point ran, not what it found.
RUN_COLUMNS = {"wall_s", "worker"}


def rows(out):
    with open(os.path.join(out, "results.csv"), newline="") as f:
        table = list(csv.DictReader(f))
    ids = [r["point_id"] for r in table]
    assert len(ids) == len(set(ids)), f"a point is in the table twice: {ids}"
    return {r["point_id"]: r for r in table}


def assert_same_table(a, b, exact=True):
    """Equal tables: every column but the run's (exact), or, for points that were continued
    from a checkpoint after a kill or an interruption (whose Newton path differs), the diameters
    equal within the two runs' own error estimates and the rest exactly."""
    assert list(a) == list(b)
    for pid in a:
        ra, rb = a[pid], b[pid]
        assert list(ra) == list(rb)
        for c in ra:
            if c in RUN_COLUMNS or (not exact and c in ("newton_iterations",
                                                       "lowest_eigenvalue_pN_per_nm")):
                continue
            if not exact and (c.endswith("_um") or c.startswith("mean_rel_err")):
                continue  # below
            assert ra[c] == rb[c], (pid, c, ra[c], rb[c])
        for c in ("axial_um", "transverse_um"):
            e = float(ra[c.replace("_um", "_err_um")]) + float(rb[c.replace("_um", "_err_um")])
            assert abs(float(ra[c]) - float(rb[c])) <= 3 * e + 1e-9, (pid, c, ra[c], rb[c], e)
        if not exact:  # the comparison with the experiment moves with the diameters
            for c in ("mean_rel_err_axial", "mean_rel_err_transverse"):
                assert float(ra[c]) == pytest.approx(float(rb[c]), rel=1e-3)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The sweep run point after point in this process, without Dask: the reference table."""
    out = tmp_path_factory.mktemp("serial")
    summary = sweep.run_sweep(EXAMPLE, out, workers=0, progress=False, plot=False)
    assert summary["complete"] and summary["status"]["ok"] == 12
    return rows(out)


def test_scene_points_are_the_grid_times_the_seeds():
    s = sweep.Sweep(EXAMPLE)
    points = s.points()
    assert [p.id for p in points] == IDS
    assert s.parameter_names() == ["p", "k_bend", "seed"]
    assert [(p.parameters["p"], p.parameters["k_bend"], p.parameters["seed"])
            for p in points[:4]] == [(6.0, 100.0, 1), (6.0, 100.0, 2), (6.0, 200.0, 1),
                                     (6.0, 200.0, 2)]
    assert points[5].settings["p"] == 7.5 and points[5].settings["seed"] == 2
    assert points[5].settings["level"] == 3  # the base settings under every point
    assert s.base_scene == str(ROOT / "studies" / "scenes" / "fig8.toml")
    hashes = [p.hash for p in points]
    assert len(set(hashes)) == 12
    assert hashes == [p.hash for p in sweep.Sweep(EXAMPLE).points()]  # stable across reads


def write_scene(tmp_path, text, name="sweep.toml"):
    path = tmp_path / name
    path.write_text('study = "sweep"\n' + text)
    return path


def test_latin_hypercube_fills_every_stratum_once(tmp_path):
    path = write_scene(tmp_path, '[sweep]\nstudy = "stretch"\n'
                       '[latin_hypercube]\npoints = 8\nseed = 3\nlog = ["p"]\n'
                       '[latin_hypercube.ranges]\np = [5.0, 10.0]\nk_bend = [100.0, 300.0]\n')
    points = sweep.Sweep(path).points()
    assert len(points) == 8
    k = sorted(int((p.parameters["k_bend"] - 100.0) / 200.0 * 8) for p in points)
    lp = sorted(int(math.log(p.parameters["p"] / 5.0) / math.log(2.0) * 8) for p in points)
    assert k == list(range(8)) and lp == list(range(8))  # one point in each eighth, per axis
    again = sweep.Sweep(path).points()
    assert [p.parameters for p in again] == [p.parameters for p in points]  # seeded


def test_population_draws_are_seeded_and_follow_their_distributions(tmp_path):
    path = write_scene(tmp_path, '[sweep]\nstudy = "stretch"\n'
                       '[population]\npoints = 4000\nseed = 7\n[population.distributions]\n'
                       'p = {lognormal = [7.5, 0.2]}\nk_bend = {normal = [200.0, 30.0]}\n'
                       'theta0 = {uniform = [0.5, 1.5]}\n')
    draws = sweep.Sweep(path).draws()
    assert draws == sweep.Sweep(path).draws()
    import numpy as np
    lp = np.log([d["p"] for d in draws])
    k = np.array([d["k_bend"] for d in draws])
    t = np.array([d["theta0"] for d in draws])
    # Sample moments within 4 standard errors of the stated distributions' (n = 4000).
    assert abs(np.median(lp) - math.log(7.5)) < 4 * 1.25 * 0.2 / math.sqrt(4000)
    assert abs(lp.std() - 0.2) < 4 * 0.2 / math.sqrt(2 * 4000)
    assert abs(k.mean() - 200.0) < 4 * 30.0 / math.sqrt(4000)
    assert t.min() >= 0.5 and t.max() <= 1.5 and abs(t.mean() - 1.0) < 4 * 0.289 / math.sqrt(4000)


@pytest.mark.parametrize("text, key", [
    ('[sweep]\nstudy = "bogus"\n', "sweep.study"),
    ('[sweep]\nstudy = "stretch"\nworkrs = 2\n', "sweep.workrs"),
    ('[sweep]\nstudy = "relax"\nseeds = [1]\n', "sweep.seeds"),
    ('[sweep]\nstudy = "stretch"\n[grid]\np = []\n', "grid.p"),
    ('[sweep]\nstudy = "stretch"\n[grid]\np = [1.0]\n[population]\npoints = 2\n', "population"),
    ('[sweep]\nstudy = "stretch"\n[population]\npoints = 2\n[population.distributions]\n'
     'p = {gamma = [1.0, 2.0]}\n', "population.distributions.p"),
    ('[sweep]\nstudy = "stretch"\n[latin_hypercube]\npoints = 2\n[latin_hypercube.ranges]\n'
     'p = [3.0, 1.0]\n', "latin_hypercube.ranges.p"),
    ('[sweep]\nstudy = "stretch"\nscene = "missing.toml"\n', "sweep.scene"),
    ('[sweep]\nstudy = "stretch"\n[settings]\nout = "x"\n', "settings.out"),
    ('[sweep]\nstudy = "stretch"\nseeds = [1]\n[grid]\nseed = [1, 2]\n', "grid.seed"),
    ('[sweep]\nstudy = "stretch"\n[latin_hypercube]\npoints = 2\nlog = ["q"]\n'
     '[latin_hypercube.ranges]\np = [1.0, 3.0]\n', "latin_hypercube.log"),
])
def test_bad_scene_is_refused_naming_file_and_key(tmp_path, text, key):
    path = write_scene(tmp_path, text)
    with pytest.raises(sweep.SceneError) as e:
        sweep.Sweep(path)
    assert str(path) in str(e.value) and f": {key}:" in str(e.value)


def test_bad_scene_exits_2_from_the_program(tmp_path, program):
    if program is None:
        pytest.skip("the erythro program is not built")
    path = write_scene(tmp_path, '[sweep]\nstudy = "stretch"\n[grid]\np = 7.5\n')
    r = subprocess.run([program, "sweep", "--scene", str(path), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.startswith("erythro: error: ") and "grid.p" in r.stderr


def test_two_workers_give_the_serial_table(serial, tmp_path):
    summary = sweep.run_sweep(EXAMPLE, tmp_path, workers=2, progress=False, plot=True)
    assert summary["complete"] and summary["status"]["ok"] == 12 and summary["worker_slots"] == 2
    table = rows(tmp_path)
    assert_same_table(table, serial, exact=True)  # bit for bit: one thread per point
    assert len({r["worker"] for r in table.values()}) == 2  # both workers took points
    assert (tmp_path / "sweep.png").stat().st_size > 10000
    # The physics moves the right way across the grid: a softer network (larger p, lower mu)
    # stretches further at 200 pN, at each k_bend and seed.
    for k_bend in ("100.0", "200.0"):
        for seed in ("1", "2"):
            axial = [float(r["axial_um"]) for r in table.values()
                     if r["k_bend"] == k_bend and r["seed"] == seed]
            assert axial == sorted(axial) and axial[-1] > axial[0] * 1.1


def test_killed_worker_loses_no_point_and_repeats_none(serial, tmp_path):
    from distributed import LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.CRITICAL)
    killed = {}

    def kill_the_first_running_point():  # waits for a state: a point under way, its PID
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            for marker in glob.glob(str(tmp_path / "points" / "*" / "point.json")):
                try:
                    j = json.loads(open(marker).read())
                except (OSError, ValueError):
                    continue
                if j.get("status") == "running" and os.path.exists(
                        os.path.join(os.path.dirname(marker), "tweezers.checkpoint")):
                    os.kill(j["pid"], signal.SIGKILL)  # mid-ramp: a step is in its checkpoint
                    killed.update(j)
                    return
            time.sleep(0.005)

    killer = threading.Thread(target=kill_the_first_running_point)
    killer.start()
    try:
        summary = sweep.run_sweep(EXAMPLE, tmp_path, scheduler=cluster.scheduler_address,
                                  progress=False, plot=False)
    finally:
        killer.join()
        cluster.close()
    assert killed, "no point was seen running"
    table = rows(tmp_path)
    assert list(table) == IDS and summary["status"]["ok"] == 12
    assert table[killed["point_id"]]["worker"] != killed["worker"]  # run again elsewhere
    assert_same_table(table, serial, exact=False)


def sweep_command(out, *extra):
    program = os.environ.get("ERYTHRO_BINARY") or str(ROOT / "build" / "erythro")
    if os.access(program, os.X_OK):
        return [program, "sweep", "--scene", str(EXAMPLE), "--out", str(out), *extra]
    return [sys.executable, "-m", "erythro.sweep", "--scene", str(EXAMPLE), "--out", str(out),
            *extra]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_and_resumed_sweep_equals_an_uninterrupted_one(serial, tmp_path, signum):
    run = subprocess.Popen(sweep_command(tmp_path, "--workers", "2", "--no-plot"),
                           stderr=subprocess.PIPE, text=True)
    results = tmp_path / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.poll() is None:  # waits for 3 finished points
        if results.exists() and len(rows(tmp_path)) >= 3:
            break
        time.sleep(0.01)
    run.send_signal(signum)
    _, err = run.communicate(timeout=120)
    assert run.returncode == 130, err
    assert "--resume continues" in err
    first = rows(tmp_path)
    assert 3 <= len(first) < 12 and all(r["status"] == "ok" for r in first.values())
    summary = json.loads((tmp_path / "sweep.json").read_text())
    assert summary["interrupted"] == signal.Signals(signum).name and not summary["complete"]

    resumed = subprocess.run(sweep_command(tmp_path, "--workers", "2", "--resume", "--no-plot"),
                             capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert f"({len(first)} done before)" in resumed.stderr
    table = rows(tmp_path)
    for pid, row in first.items():
        assert table[pid] == row  # skipped, not rerun: even wall_s and worker are the first run's
    assert_same_table(table, serial, exact=False)


def test_failing_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    path = write_scene(tmp_path, '[sweep]\nstudy = "stretch"\nworkers = 0\n'
                       '[settings]\nlevel = 3\nvertices = 500\nsteps = 1\n'
                       'force_max_pN = 20.0\naccuracy = 1e-3\n[grid]\np = [-1.0, 7.5]\n')
    summary = sweep.run_sweep(path, tmp_path / "out", progress=False)
    table = rows(tmp_path / "out")
    assert table["p000"]["status"] == "failed"
    assert "parameter p = -1 is out of range" in table["p000"]["error"]
    assert table["p001"]["status"] == "ok" and table["p001"]["error"] == ""
    assert float(table["p001"]["axial_um"]) > 7.0
    assert summary["status"]["failed"] == 1 and summary["status"]["ok"] == 1
    assert summary["complete"]
