"""Sweeps and cell populations on dask.distributed: `erythro sweep` (docs/sweeps.md).

A sweep scene names one study (stretch, deflate, relax or generate), its base settings, and the
points: a grid, a Latin hypercube over ranges, or random draws from distributions (a donor
population), each times a list of network seeds. Every point runs the study in a Dask worker
through this module (in-process, no program start per point), writes its outputs to
DIR/points/<id>/, and adds a row to DIR/results.csv, which is rewritten atomically as points
finish. Without a scheduler address the sweep starts a local cluster of worker processes.

Faults: a worker killed mid-point makes the scheduler run that point again on another worker (a
stretch ramp continues from its checkpoint); a point that fails records its error and the sweep
goes on; SIGINT or SIGTERM stop the sweep with the table complete for the finished points; with
resume, points already in the table (matched by the hash of their resolved settings) are skipped.
"""

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import os
import shutil
import signal
import socket
import sys
import time
import tomllib

#: The studies a sweep can run, and the keyword of their network seed (relax takes a mesh).
SEED_KEYWORDS = {"stretch": "seed", "deflate": "seed", "relax": None, "generate": "start_seed"}
#: Statuses of a finished point: ok (a verified minimum, or the study's own success), and the
#: three ways a point can end without one.
STATUSES = ("ok", "unverified", "not_minimum", "not_converged", "failed")
#: Keywords that name files (relative to the sweep scene; their contents enter the points' hash).
FILE_KEYS = ("experiment", "mesh", "reference_mesh", "link_table")
DESIGNS = ("grid", "latin_hypercube", "population")
DISTRIBUTIONS = ("normal", "lognormal", "uniform")
# Columns every table has, around the point's parameters and the study's headline numbers.
FIRST_COLUMNS = ["point_id"]
LAST_COLUMNS = ["error", "wall_s", "worker", "settings_hash"]


class SceneError(ValueError):
    """A sweep scene that cannot be run; the message names the file and the key."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM reached the sweep (a BaseException: no point records it as a failure)."""


# ---------------------------------------------------------------------------------------------
# The scene


class Point:
    """One point of the design: its id, its parameters, the study's resolved keywords and their
    hash (what --resume matches)."""

    def __init__(self, point_id, parameters, settings, settings_hash):
        self.id = point_id
        self.parameters = parameters
        self.settings = settings
        self.hash = settings_hash


class Sweep:
    """A sweep scene (docs/sweeps.md), read and checked."""

    def __init__(self, path):
        self.path = os.path.abspath(os.fspath(path))
        try:
            with open(self.path, "rb") as f:
                doc = tomllib.load(f)
        except OSError as e:
            raise SceneError(f"{path}: cannot read the sweep scene: {e.strerror}") from None
        except tomllib.TOMLDecodeError as e:
            raise SceneError(f"{path}: not valid TOML: {e}") from None
        self._doc = doc
        if doc.get("study") != "sweep":
            raise self.error("study", 'a sweep scene has study = "sweep"')
        sweep = self.table("sweep")
        self.study = sweep.get("study")
        if self.study not in SEED_KEYWORDS:
            raise self.error("sweep.study", "must be one of " + ", ".join(SEED_KEYWORDS) +
                             f", not {self.study!r}")
        self.base_scene = self.file(sweep, "sweep.scene")
        self.seeds = sweep.get("seeds")
        if self.seeds is not None:
            if SEED_KEYWORDS[self.study] is None:
                raise self.error("sweep.seeds", f"{self.study} takes no network seed")
            if not (isinstance(self.seeds, list) and self.seeds and
                    all(isinstance(s, int) and s >= 0 for s in self.seeds)):
                raise self.error("sweep.seeds", "must be a list of non-negative integers")
        self.workers = sweep.get("workers")
        if self.workers is not None and not (isinstance(self.workers, int) and self.workers >= 0):
            raise self.error("sweep.workers", "must be an integer >= 0 (0: in this process)")
        self.threads = sweep.get("threads_per_point", 1)
        if not (isinstance(self.threads, int) and self.threads >= 1):
            raise self.error("sweep.threads_per_point", "must be an integer >= 1")
        self.plot = sweep.get("plot", True)
        unknown = set(sweep) - {"study", "scene", "seeds", "workers", "threads_per_point", "plot"}
        if unknown:
            raise self.error("sweep." + sorted(unknown)[0], "unknown key")
        self.settings = dict(self.table("settings"))
        for key in ("out", "resume", "scene", "progress"):
            if key in self.settings:
                raise self.error(f"settings.{key}", "is the sweep's to set, not the scene's")
        for key in FILE_KEYS:
            if isinstance(self.settings.get(key), str):
                self.settings[key] = self.relative(self.settings[key])
        self.design, self.axes = self.read_design()
        unknown = set(doc) - {"study", "sweep", "settings", *DESIGNS}
        if unknown:
            raise self.error(sorted(unknown)[0], "unknown table")

    # Errors name the file and the key, as the program's scene errors do.
    def error(self, key, message):
        return SceneError(f"{self.path}: {key}: {message}")

    def table(self, name):
        t = self._doc.get(name, {})
        if not isinstance(t, dict):
            raise self.error(name, "must be a table")
        return t

    def relative(self, p):
        return p if os.path.isabs(p) else os.path.join(os.path.dirname(self.path), p)

    def file(self, table, key):
        v = table.get(key.split(".")[-1])
        if v is None:
            return None
        if not isinstance(v, str):
            raise self.error(key, "must be a file name")
        p = self.relative(v)
        if not os.path.isfile(p):
            raise self.error(key, f"no such file: {p}")
        return p

    def read_design(self):
        given = [d for d in DESIGNS if d in self._doc]
        if len(given) > 1:
            raise self.error(given[1], f"a sweep has one design; [{given[0]}] is given too")
        if not given:
            return None, {}  # the base settings alone (times the seeds)
        design = given[0]
        t = self.table(design)
        axes = (self.read_grid(t) if design == "grid" else
                self.read_latin_hypercube(t) if design == "latin_hypercube" else
                self.read_population(t))
        seed_key = SEED_KEYWORDS[self.study]
        names = axes.get("ranges", axes.get("distributions", axes))
        if self.seeds is not None and seed_key in names:
            raise self.error(f"{design}.{seed_key}", "the network seed is sweep.seeds here")
        return design, axes

    def read_grid(self, t):
        for k, v in t.items():
            if not (isinstance(v, list) and v):
                raise self.error(f"grid.{k}", "must be a non-empty list of values")
        return dict(t)

    def read_sampled(self, design, t, sub, extra=()):
        """The keys a random design shares: points, seed and the table of its axes."""
        unknown = set(t) - {"points", "seed", sub, *extra}
        if unknown:
            raise self.error(f"{design}.{sorted(unknown)[0]}", "unknown key")
        points, seed = t.get("points"), t.get("seed", 1)
        if not (isinstance(points, int) and points >= 1):
            raise self.error(f"{design}.points", "must be an integer >= 1")
        if not isinstance(seed, int):
            raise self.error(f"{design}.seed", "must be an integer")
        axes = t.get(sub)
        if not isinstance(axes, dict) or not axes:
            raise self.error(f"{design}.{sub}", "must be a table with at least one key")
        return {"points": points, "seed": seed, sub: axes}

    def read_latin_hypercube(self, t):
        d = self.read_sampled("latin_hypercube", t, "ranges", extra=("log",))
        d["log"] = t.get("log", [])
        if not (isinstance(d["log"], list) and set(d["log"]) <= set(d["ranges"])):
            raise self.error("latin_hypercube.log", "must list keys of latin_hypercube.ranges")
        for k, v in d["ranges"].items():
            if not (isinstance(v, list) and len(v) == 2 and all(_number(x) for x in v) and
                    v[0] < v[1]):
                raise self.error(f"latin_hypercube.ranges.{k}", "must be [low, high], low < high")
            if k in d["log"] and v[0] <= 0:
                raise self.error(f"latin_hypercube.ranges.{k}", "a log axis needs low > 0")
        return d

    def read_population(self, t):
        d = self.read_sampled("population", t, "distributions")
        for k, v in d["distributions"].items():
            name = f"population.distributions.{k}"
            if not (isinstance(v, dict) and len(v) == 1 and next(iter(v)) in DISTRIBUTIONS):
                raise self.error(name, "must be one of {normal = [mean, sd]}, {lognormal = "
                                 "[median, sigma of the log]}, {uniform = [low, high]}")
            (kind, args), = v.items()
            if not (isinstance(args, list) and len(args) == 2 and all(_number(x) for x in args)):
                raise self.error(name, f"{kind} takes two numbers")
            if (kind != "uniform" and args[1] < 0) or (kind == "lognormal" and args[0] <= 0):
                raise self.error(name, f"{kind} needs a positive scale")
            if kind == "uniform" and not args[0] < args[1]:
                raise self.error(name, "uniform needs low < high")
        return d

    def parameter_names(self):
        if self.design == "grid":
            names = list(self.axes)
        else:
            names = list(self.axes.get("ranges", self.axes.get("distributions", {})))
        return names + (["seed"] if self.seeds is not None else [])

    def draws(self):
        """The design's parameter sets, in a fixed order (seeded where random)."""
        if self.design is None:
            return [{}]
        if self.design == "grid":
            keys = list(self.axes)
            return [dict(zip(keys, values)) for values in
                    itertools.product(*(self.axes[k] for k in keys))]
        n, seed = self.axes["points"], self.axes["seed"]
        if self.design == "latin_hypercube":
            from scipy.stats import qmc
            ranges, log = self.axes["ranges"], self.axes["log"]
            unit = qmc.LatinHypercube(d=len(ranges), seed=seed).random(n)
            out = []
            for row in unit:
                p = {}
                for u, (k, (lo, hi)) in zip(row, ranges.items()):
                    p[k] = (math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
                            if k in log else lo + u * (hi - lo))
                out.append(p)
            return out
        import numpy as np
        rng = np.random.default_rng(seed)
        columns = {}
        for k, spec in self.axes["distributions"].items():
            (kind, (a, b)), = spec.items()
            if kind == "normal":
                columns[k] = rng.normal(a, b, n)
            elif kind == "lognormal":
                columns[k] = a * np.exp(rng.normal(0.0, b, n))
            else:
                columns[k] = rng.uniform(a, b, n)
        return [{k: float(columns[k][i]) for k in columns} for i in range(n)]

    def points(self):
        """Every point: the design's draws times the seeds, with ids p000, p001, ..."""
        seeds = self.seeds if self.seeds is not None else [None]
        combos = [(d, s) for d in self.draws() for s in seeds]
        width = max(3, len(str(len(combos) - 1)))
        scene_digest = _file_digest(self.base_scene) if self.base_scene else None
        out = []
        for i, (draw, seed) in enumerate(combos):
            parameters = dict(draw)
            if seed is not None:
                parameters["seed"] = seed
            settings = dict(self.settings)
            settings.update(draw)
            if seed is not None:
                settings[SEED_KEYWORDS[self.study]] = seed
            # The files a point reads are part of what it is: a changed mesh or data file
            # makes its points new.
            files = {k: _file_digest(v) for k, v in sorted(settings.items())
                     if k in FILE_KEYS and isinstance(v, str) and os.path.isfile(v)}
            resolved = {"study": self.study, "scene": self.base_scene,
                        "scene_sha256": scene_digest, "settings": settings, "files": files}
            digest = hashlib.sha256(json.dumps(resolved, sort_keys=True).encode()).hexdigest()
            out.append(Point(f"p{i:0{width}d}", parameters, settings, digest[:16]))
        return out


def _number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _file_digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


# ---------------------------------------------------------------------------------------------
# One point, in a worker


def run_point(task):
    """Runs one point's study in this process and returns its table row (a dict). Errors of the
    study are the row's; an interruption or a dying process is not (the scheduler reruns it)."""
    _set_threads(task["threads"])
    import erythro
    directory = task["dir"]
    marker = os.path.join(directory, "point.json")
    old = _read_json(marker)
    # The point's folder is continued (a stretch ramp from its checkpoint) when this sweep ran
    # the point before on a worker that died, or with --resume when the settings are the same;
    # otherwise it is another run's: start clean.
    same = old is not None and old.get("settings_hash") == task["hash"]
    if os.path.isdir(directory) and not (same and (task["continue"] or
                                                   old.get("run") == task["run"])):
        shutil.rmtree(directory)
    os.makedirs(directory, exist_ok=True)
    worker = _worker_name()
    _write_json(marker, {"point_id": task["id"], "settings_hash": task["hash"],
                         "run": task["run"], "status": "running", "pid": os.getpid(),
                         "worker": worker, "settings": task["settings"]})
    start = time.monotonic()
    try:
        status, headline, error = STUDY_RUNNERS[task["study"]](erythro, task, directory)
    except erythro.Error as e:  # bad settings, an unreadable file, a network out of range
        status, headline, error = "failed", {}, str(e)
    except (ValueError, TypeError, OSError, RuntimeError) as e:  # e.g. an unknown keyword
        status, headline, error = "failed", {}, f"{type(e).__name__}: {e}"
    row = {"point_id": task["id"], **task["parameters"], "status": status, **headline,
           "error": error, "wall_s": round(time.monotonic() - start, 3), "worker": worker,
           "settings_hash": task["hash"]}
    _write_json(marker, {**row, "run": task["run"], "pid": os.getpid(),
                         "settings": task["settings"]})
    return row


def _set_threads(n):
    """The solver's OpenMP threads for this process's points. A local cluster's workers start
    with OMP_NUM_THREADS set; in the driver's own process (workers = 0) and on a cluster's
    workers, erythro (and with it OpenMP) may be loaded already, so the count is set through
    OpenMP itself."""
    os.environ["OMP_NUM_THREADS"] = str(n)
    try:
        import ctypes
        ctypes.CDLL("libgomp.so.1").omp_set_num_threads(ctypes.c_int(n))
    except (OSError, AttributeError):
        pass  # no GNU OpenMP here: the environment variable is all there is


def _worker_name():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def _minimum_status(converged, minima, message):
    """A point's status from its solves: not converged, a saddle among them, unverified, ok."""
    if not converged:
        return "not_converged", message
    if "saddle" in minima:
        return "not_minimum", "a solve ended at a saddle, not a minimum"
    if "unverified" in minima:
        return "unverified", ""
    return "ok", ""


def _stretch(erythro, task, directory):
    r = erythro.tweezers_ramp(scene=task["scene"], out=directory, resume=True, **task["settings"])
    steps = r["steps"]
    last = steps[-1] if steps else {}
    minima = [s.get("minimum") for s in steps]
    headline = {
        "force_max_pN": last.get("force_pN"),
        "axial_um": last.get("axial_um"), "axial_err_um": _abs(last.get("axial_um_err")),
        "transverse_um": last.get("transverse_um"),
        "transverse_err_um": _abs(last.get("transverse_um_err")),
        "lowest_eigenvalue_pN_per_nm": min((s["lowest_eigenvalue_pN_per_nm"] for s in steps
                                            if s.get("lowest_eigenvalue_pN_per_nm") is not None),
                                           default=None),
        "newton_iterations": sum(s.get("iterations", 0) for s in steps),
    }
    x = r.get("experiment")
    if x is not None:
        headline.update({"mean_rel_err_axial": x["mean_axial_rel_error"],
                         "mean_rel_err_transverse": x["mean_transverse_rel_error"],
                         "within_bars_axial": x["axial_within_error_bars"],
                         "within_bars_transverse": x["transverse_within_error_bars"],
                         "compared_points": x["compared_points"], "experiment": x["file"]})
    bad = next((s for s in steps if not s.get("converged")), None)
    message = (f"step at {bad['force_pN']} pN: {bad.get('message', '')}" if bad is not None
               else "the ramp did not finish")
    status, error = _minimum_status(r["converged"] and r.get("completed", True), minima, message)
    return status, headline, error


def _deflate(erythro, task, directory):
    r = erythro.deflation(scene=task["scene"], out=directory, **task["settings"])
    headline, minima, converged, bad = {}, [], True, ""
    for case in r["cases"]:
        name = case["name"]
        headline[f"{name}_shape"] = case.get("shape")
        headline[f"{name}_reduced_volume"] = case.get("reduced_volume")
        headline[f"{name}_energy_pN_nm"] = case.get("energy_pN_nm", {}).get("total")
        for b in case.get("branches", []):
            solver = b.get("solver", {})
            minima.append(solver.get("minimum"))
            if not b.get("converged", False) and b["branch"] == case.get("branch"):
                converged, bad = False, f"{name}: {solver.get('message', 'not converged')}"
    eq17 = r.get("critical_eq17", {})
    for key in ("stability_loss", "shape_transition", "stomatocyte_stability_loss",
                "energy_crossing"):
        t = eq17.get(key, {})
        if t.get("found"):
            headline[f"{key}_k_bend_kBT"] = t["k_bend_kBT"]
            headline[f"{key}_err_kBT"] = t["error_kBT"]
    # Branches that are not the ground state may end anywhere: only the ground states count.
    ground = [b.get("solver", {}).get("minimum") for c in r["cases"] for b in c.get("branches", [])
              if b["branch"] == c.get("branch")]
    status, error = _minimum_status(converged, ground, bad)
    return status, headline, error


def _relax(erythro, task, directory):
    settings = dict(task["settings"])
    mesh = settings.pop("mesh", None)
    if mesh is None:
        raise ValueError("relax needs settings.mesh (the network file)")
    r = erythro.relax(mesh, **settings)
    relaxed = r.pop("relaxed")
    for key in ("vertices", "triangles"):
        r.pop(key, None)
    erythro.write_mesh(os.path.join(directory, "relaxed.ply"), relaxed)
    _write_json(os.path.join(directory, "summary.json"), r)
    headline = {"energy_pN_nm": r["energy_pN_nm"]["total"],
                "energy_err_pN_nm": _abs(r.get("energy_pN_nm_err"))}
    for key in ("diameter_um", "thickness_um", "center_thickness_um"):
        if _number(r.get(key)):
            headline[key] = r[key]
            headline[key.replace("_um", "_err_um")] = _abs(r.get(key + "_err"))
    for key in ("lowest_eigenvalue_pN_per_nm", "residual_rms_pN", "iterations"):
        headline[key] = r.get(key)
    status, error = _minimum_status(r["converged"], [r.get("minimum")], r.get("message", ""))
    return status, headline, error


def _generate(erythro, task, directory):
    r = erythro.generate(task["scene"], out=directory, **task["settings"])
    headline = {k: v for k, v in r.items() if _number(v)}
    return "ok", headline, ""


STUDY_RUNNERS = {"stretch": _stretch, "deflate": _deflate, "relax": _relax,
                 "generate": _generate}


def _abs(v):
    return None if v is None else abs(v)


# ---------------------------------------------------------------------------------------------
# The table and the files


def _read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _write_atomically(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _write_json(path, obj):
    _write_atomically(path, json.dumps(obj, indent=2, default=_json_default) + "\n")


def _json_default(o):
    if hasattr(o, "tolist"):
        return o.tolist()
    return str(o)


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


class Table:
    """DIR/results.csv: one row per finished point, sorted by point id, rewritten atomically."""

    def __init__(self, path, parameter_names):
        self.path = path
        self.parameter_names = parameter_names
        self.rows = {}

    def add(self, row):
        self.rows[row["point_id"]] = {k: _cell(v) for k, v in row.items()}

    def columns(self):
        fixed = FIRST_COLUMNS + self.parameter_names + ["status"]
        headline = []
        for pid in sorted(self.rows):
            for k in self.rows[pid]:
                if k not in fixed and k not in LAST_COLUMNS and k not in headline:
                    headline.append(k)
        return fixed + headline + LAST_COLUMNS

    def write(self):
        text = io.StringIO()
        w = csv.DictWriter(text, fieldnames=self.columns(), lineterminator="\n")
        w.writeheader()
        for pid in sorted(self.rows):
            w.writerow(self.rows[pid])
        _write_atomically(self.path, text.getvalue())

    def read(self):
        """The rows of an earlier run (for --resume): {point_id: row}."""
        try:
            with open(self.path, newline="") as f:
                return {r["point_id"]: r for r in csv.DictReader(f)}
        except OSError:
            return {}


# ---------------------------------------------------------------------------------------------
# The sweep


def _default_workers():
    return max(1, len(os.sched_getaffinity(0)))


def _duration(s):
    s = max(0, int(round(s)))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else (
        f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s")


class Progress:
    """One line per finished point on stderr: done, failed, running, waiting, time left."""

    def __init__(self, total, skipped, slots, enabled):
        self.total, self.done, self.failed = total, skipped, 0
        self.fresh = 0
        self.slots, self.enabled = slots, enabled
        self.start = time.monotonic()

    def point(self, row):
        self.done += 1
        self.fresh += 1
        if row["status"] != "ok":
            self.failed += 1
        if not self.enabled:
            return
        left = self.total - self.done
        elapsed = time.monotonic() - self.start
        running = min(self.slots, left)
        eta = elapsed / self.fresh * left
        note = f" {row['point_id']} {row['status']}"
        if row["status"] != "ok" and row.get("error"):
            note += f": {row['error']}"
        print(f"sweep: {self.done}/{self.total} done ({self.failed} not ok), {running} running, "
              f"{left - running} waiting; {_duration(elapsed)} elapsed, ~{_duration(eta)} left;"
              f"{note}", file=sys.stderr, flush=True)


def _tasks(sweep, points, out, keep):
    run = f"{socket.gethostname()}:{os.getpid()}:{time.time():.6f}"  # this sweep's runs
    return [{"run": run, "id": p.id, "study": sweep.study, "scene": sweep.base_scene,
             "settings": p.settings, "parameters": p.parameters, "hash": p.hash,
             "dir": os.path.join(out, "points", p.id), "threads": sweep.threads,
             "continue": keep} for p in points]


def _on_signal(signum, frame):
    # A second signal ends the program at once (as `erythro stretch` and `md`).
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    raise Interrupted(signal.Signals(signum).name)


def _run_serial(tasks, table, progress):
    for task in tasks:
        row = run_point(task)
        table.add(row)
        table.write()
        progress.point(row)


def _start_cluster(workers, threads, scheduler):
    import logging

    import dask
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler, timeout="30s"), None
    env = {"OMP_NUM_THREADS": str(threads), "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    # The workers ignore SIGINT (a Ctrl-C reaches the whole process group): the driver stops
    # them.
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        # glibc's default trimming in the workers: Dask's MALLOC_TRIM_THRESHOLD_ = 64 kB hands
        # the solver's large buffers back to the kernel after every use, which made each point
        # ~25% slower here (docs/performance.md).
        dask.config.set({"distributed.nanny.pre-spawn-environ": env,
                         "distributed.worker.profile.enabled": False})
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, handler)
    return Client(cluster), cluster


def _failed(task, error):
    return {"point_id": task["id"], **task["parameters"], "status": "failed", "error": error,
            "settings_hash": task["hash"]}


def _run_dask(tasks, table, progress, client):
    from distributed import as_completed
    from distributed.scheduler import KilledWorker
    by_key = {}
    for task in tasks:
        f = client.submit(run_point, task, key=f"erythro-point-{task['id']}-{task['hash']}",
                          pure=False)
        by_key[f.key] = (f, task)
    pending = as_completed([f for f, _ in by_key.values()])
    try:
        for f in pending:
            task = by_key[f.key][1]
            try:
                row = f.result()
            except KilledWorker:
                row = _failed(task, "the worker process died each time it ran this point "
                                    "(killed, or out of memory)")
            except Exception as e:  # noqa: BLE001  e.g. a cluster's worker without erythro
                row = _failed(task, f"{type(e).__name__}: {e}")
            table.add(row)
            table.write()
            progress.point(row)
    finally:
        for f, _ in by_key.values():
            if not f.done():
                f.cancel()


def run_sweep(scene, out, workers=None, scheduler=None, resume=False, progress=True,
              plot=None):
    """Runs the sweep of `scene` into the directory `out` and returns its summary (sweep.json)
    as a dict. workers: local worker processes [the scene's sweep.workers, else the machine's
    cores; 0: every point in this process, no Dask]; scheduler: the address of a running Dask
    scheduler instead (tcp://host:8786). Raises SceneError for a bad scene and Interrupted
    (after writing the table) on SIGINT or SIGTERM when run from the main thread."""
    sweep = Sweep(scene)
    out = os.path.abspath(os.fspath(out))
    os.makedirs(os.path.join(out, "points"), exist_ok=True)
    points = sweep.points()
    table = Table(os.path.join(out, "results.csv"), sweep.parameter_names())
    done = _keep_done(table, points) if resume else set()
    table.write()
    todo = [p for p in points if p.id not in done]
    if workers is None:
        workers = sweep.workers if sweep.workers is not None else _default_workers()
    local = workers == 0 and not scheduler
    client = cluster = None
    summary = {"scene": sweep.path, "study": sweep.study, "design": sweep.design,
               "points": len(points), "skipped_done": len(done), "workers": workers,
               "scheduler": scheduler, "threads_per_point": sweep.threads}
    where = (f"scheduler {scheduler}" if scheduler else
             "this process" if local else f"a local cluster of {workers} worker processes")
    if progress:
        print(f"sweep: {sweep.study}, {len(points)} points ({len(done)} done before) on {where}",
              file=sys.stderr, flush=True)
    handlers = None
    if _main_thread():
        handlers = (signal.signal(signal.SIGINT, _on_signal),
                    signal.signal(signal.SIGTERM, _on_signal))
    start = time.monotonic()
    interrupted = None
    try:
        tasks = _tasks(sweep, todo, out, keep=resume)
        if local:
            _run_serial(tasks, table, Progress(len(points), len(done), 1, progress))
        elif tasks:
            client, cluster = _start_cluster(workers, sweep.threads, scheduler)
            info = client.scheduler_info()["workers"].values()
            summary["worker_slots"] = sum(w.get("nthreads", 1) for w in info)
            slots = max(1, summary["worker_slots"])
            _run_dask(tasks, table, Progress(len(points), len(done), slots, progress), client)
    except (Interrupted, KeyboardInterrupt) as e:
        interrupted = str(e) or "SIGINT"
    finally:
        table.write()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        if handlers is not None:
            signal.signal(signal.SIGINT, handlers[0])
            signal.signal(signal.SIGTERM, handlers[1])
    summary.update(_summarize(table, points, time.monotonic() - start, interrupted))
    _write_json(os.path.join(out, "sweep.json"), summary)
    if (sweep.plot if plot is None else plot) and interrupted is None:
        draw(out, sweep.study)
    if interrupted is not None:
        raise Interrupted(interrupted)
    return summary


def _keep_done(table, points):
    """--resume: the earlier table's rows of the points whose settings hash is the same, kept
    as they were; returns their ids."""
    earlier = table.read()
    done = {p.id for p in points if p.id in earlier and
            earlier[p.id].get("settings_hash") == p.hash and
            earlier[p.id].get("status") in STATUSES}
    for pid in sorted(done):
        table.rows[pid] = earlier[pid]
    return done


def plan(scene):
    """What `erythro sweep --dry-run` prints: the sweep and every point, nothing run."""
    sweep = Sweep(scene)
    return {"study": "sweep", "scene": sweep.path, "sweep": {
        "study": sweep.study, "scene": sweep.base_scene, "design": sweep.design,
        "seeds": sweep.seeds, "workers": sweep.workers, "threads_per_point": sweep.threads,
        "settings": sweep.settings},
        "points": [{"point_id": p.id, "parameters": p.parameters, "settings_hash": p.hash}
                   for p in sweep.points()]}


def _main_thread():
    import threading
    return threading.current_thread() is threading.main_thread()


def _summarize(table, points, wall_s, interrupted):
    counts = {s: 0 for s in STATUSES}
    walls = []
    for row in table.rows.values():
        counts[row.get("status", "failed")] = counts.get(row.get("status", "failed"), 0) + 1
        try:
            walls.append(float(row.get("wall_s", "")))
        except ValueError:
            pass
    return {"finished": len(table.rows), "status": counts,
            "complete": len(table.rows) == len(points),
            "interrupted": interrupted, "wall_s": round(wall_s, 3),
            "point_wall_s": ({"sum": round(sum(walls), 3),
                              "mean": round(sum(walls) / len(walls), 3),
                              "min": min(walls), "max": max(walls)} if walls else None)}


# ---------------------------------------------------------------------------------------------
# The figure


def draw(out, study):
    """DIR/sweep.png: for a stretch sweep, every point's tweezers curve, their median and the
    5-95% band over the points, with the experiment it was compared with (Fig. 8 over a
    population). Other studies: no figure."""
    if study != "stretch":
        return None
    import numpy as np
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    rows = Table(os.path.join(out, "results.csv"), []).read()
    curves, experiment = [], None
    for pid, row in sorted(rows.items()):
        if row.get("status") not in ("ok", "unverified"):
            continue
        path = os.path.join(out, "points", pid, "tweezers.csv")
        try:
            data = np.genfromtxt(path, delimiter=",", names=True, dtype=float)
        except OSError:
            continue
        curves.append(data)
        experiment = experiment or row.get("experiment") or None
    if not curves:
        return None
    forces = curves[0]["force_pN"]
    same = [c for c in curves if len(c) == len(forces) and np.allclose(c["force_pN"], forces)]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for name, color, label in (("axial_um", "C0", "axial $D_A$"),
                               ("transverse_um", "C1", "transverse $D_T$")):
        for c in curves:
            ax.plot(c["force_pN"], c[name], color=color, lw=0.5, alpha=0.35)
        if len(same) >= 3:
            stack = np.array([c[name] for c in same])
            lo, mid, hi = np.percentile(stack, [5, 50, 95], axis=0)
            ax.fill_between(forces, lo, hi, color=color, alpha=0.25,
                            label=f"{label}: 5-95% of {len(same)} points")
            ax.plot(forces, mid, color=color, lw=2, label=f"{label}: median")
        else:
            ax.plot([], [], color=color, label=label)
    if experiment:
        import erythro
        pts = erythro.read_experiment(experiment)
        f = [p["force_pN"] for p in pts]
        ax.errorbar(f, [p["axial_um"] for p in pts], yerr=[p["axial_err_um"] for p in pts],
                    fmt="s", color="k", ms=4, capsize=2,
                    label=f"experiment ({os.path.basename(experiment)})")
        ax.errorbar(f, [p["transverse_um"] for p in pts],
                    yerr=[p["transverse_err_um"] for p in pts], fmt="o", color="k", ms=4,
                    capsize=2, mfc="white")
    ax.set_xlabel("force (pN)")
    ax.set_ylabel("diameter (um)")
    ax.set_title(f"erythro sweep: {len(curves)} tweezers ramps")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path = os.path.join(out, "sweep.png")
    tmp = os.path.join(out, f".sweep.{os.getpid()}.png")
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)
    return path


# ---------------------------------------------------------------------------------------------
# The command line (`erythro sweep` hands over to this)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="erythro sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", required=True, help="the sweep scene (TOML)")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--workers", type=int, default=None,
                    help="local worker processes [sweep.workers, else the cores; 0: no Dask]")
    ap.add_argument("--scheduler", default=None,
                    help="address of a running Dask scheduler (tcp://host:8786) instead")
    ap.add_argument("--resume", action="store_true", help="skip the points already done")
    ap.add_argument("--no-plot", action="store_true", help="no sweep.png")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    ap.add_argument("--dry-run", action="store_true",
                    help="check the scene, print its points as JSON, run nothing")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 0:
        ap.error("--workers must be >= 0")
    if a.dry_run:
        try:
            print(json.dumps(plan(a.scene), indent=2))
        except SceneError as e:
            print(f"erythro: error: {e}", file=sys.stderr)
            return 2
        return 0
    try:
        s = run_sweep(a.scene, a.out, workers=a.workers, scheduler=a.scheduler, resume=a.resume,
                      progress=not a.quiet, plot=False if a.no_plot else None)
    except SceneError as e:
        print(f"erythro: error: {e}", file=sys.stderr)
        return 2
    except Interrupted as e:
        print(f"sweep: interrupted ({e}); {a.out}/results.csv has the finished points; "
              "--resume continues", file=sys.stderr)
        return 130
    except OSError as e:
        print(f"erythro: error: {e}", file=sys.stderr)
        return 2
    ok = s["status"]["ok"]
    if not a.quiet:
        print(f"sweep: {s['finished']} points in {_duration(s['wall_s'])}: {ok} ok, "
              f"{s['finished'] - ok} not; {a.out}/results.csv", file=sys.stderr)
    return 0 if ok == s["finished"] else 4


if __name__ == "__main__":
    sys.exit(main())
