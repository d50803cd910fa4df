#!/usr/bin/env python3
"""Figures of erythro's studies, drawn from the CSV and JSON files a study wrote.

    python3 scripts/plot.py tweezers DIR   # DIR/tweezers.png (paper Fig. 8), DIR/sections.png
    python3 scripts/plot.py sections DIR   # DIR/sections.png: cross sections (paper Fig. 7)
    python3 scripts/plot.py sensitivities DIR  # DIR/sensitivities.png: d(diameter)/d(parameter)
                                           # against force (stretch --sensitivities)
    python3 scripts/plot.py calibration DIR  # DIR/calibration.png: data, fit, 95% band and the
                                           # held-out prediction (erythro calibrate)
    python3 scripts/plot.py deflation DIR  # DIR/deflation.png (sections), deflation_renders.png,
                                           # deflation_branches.png (Eq. 17 continuation)
    python3 scripts/plot.py network DIR    # DIR/render.png: balls by degree (paper Figs. 2-3),
                                           # DIR/rdf.png if DIR/rdf.csv exists
    python3 scripts/plot.py md DIR         # DIR/md.png: temperature, energy (and diameters)
                                           # against time of a CGMD run
    python3 scripts/plot.py md-check DIR   # DIR/md_check.png: CGMD against Newton
    python3 scripts/plot.py runtime-vs-error DIR  # DIR/runtime_vs_error.png and summary.md
                                           # from DIR/runs.json (bench/runtime_vs_error)
    python3 scripts/plot.py accuracy DIR   # DIR/accuracy.png and accuracy.md from
                                           # DIR/accuracy.json (runtime_vs_error DIR accuracy)
    python3 scripts/plot.py resolution DIR # DIR/resolution.png and resolution.md: the Eq. 17
                                           # thresholds of the deflate runs in DIR/*/ against N

erythro runs this itself at the end of a study (unless --no-plot); it needs only python3 and
matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""
import csv
import json
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rows, key):
    return [float(r[key]) for r in rows]


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, path)  # atomic: a reader never sees half a figure
    plt.close(fig)
    print("figures: wrote " + path, file=sys.stderr)


def tweezers(d):
    """Axial and transverse diameter against force, with the experiment (paper Fig. 8)."""
    rows = read_csv(os.path.join(d, "tweezers.csv"))
    info = {}
    if os.path.exists(os.path.join(d, "tweezers.json")):
        with open(os.path.join(d, "tweezers.json")) as f:
            info = json.load(f)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    F = column(rows, "force_pN")
    ax.plot(F, column(rows, "axial_um"), "-", color="C0", lw=2, label="erythro, axial")
    ax.plot(F, column(rows, "transverse_um"), "-", color="C3", lw=2, label="erythro, transverse")
    exp_path = os.path.join(d, "experiment.csv")
    title = "Optical tweezers stretch"
    if os.path.exists(exp_path):
        e = read_csv(exp_path)
        Fe = column(e, "force_pN")
        name = os.path.basename(info.get("experiment", {}).get("file", "experiment"))
        ax.errorbar(Fe, column(e, "axial_exp_um"), yerr=column(e, "axial_err_um"), fmt="o",
                    color="C0", mfc="white", capsize=3, label="experiment, axial (" + name + ")")
        ax.errorbar(Fe, column(e, "transverse_exp_um"), yerr=column(e, "transverse_err_um"),
                    fmt="s", color="C3", mfc="white", capsize=3, label="experiment, transverse")
        x = info.get("experiment", {})
        if "mean_axial_rel_error" in x:
            title += "  (mean error: axial %.1f%%, transverse %.1f%%)" % (
                100 * x["mean_axial_rel_error"], 100 * x["mean_transverse_rel_error"])
    p = info.get("parameters", {})
    sub = []
    if "vertices" in info:
        sub.append("%d vertices" % info["vertices"])
    if p:
        sub.append("%s bending, k_bend %g kBT, p %.3g nm, %s reference" % (
            p.get("bending"), p.get("k_bend_kBT"), p.get("p_nm"), p.get("reference")))
    ax.set_title(title + ("\n" + ", ".join(sub) if sub else ""), fontsize=9)
    ax.set_xlabel("force (pN)")
    ax.set_ylabel("diameter (µm)")
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    # Upper left: both diameters start at the cell's diameter and part with force, so the region
    # above them at small force is empty (the axial curve rises only at large force).
    ax.legend(fontsize=8, loc="upper left")
    save(fig, os.path.join(d, "tweezers.png"))
    if os.path.exists(os.path.join(d, "sections.csv")):
        sections(d)


def sensitivities(d):
    """d(axial)/d(theta) and d(transverse)/d(theta) against force, per unit of each flag, each
    scaled by the parameter's value (the change for a 100% change of the parameter)."""
    rows = read_csv(os.path.join(d, "sensitivities.csv"))
    names = list(dict.fromkeys(r["parameter"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for i, name in enumerate(names):
        sel = [r for r in rows if r["parameter"] == name and r["d_axial_um"] != "nan"]
        F = column(sel, "force_pN")
        v = column(sel, "value")
        for ax, key in zip(axes, ["d_axial_um", "d_transverse_um"]):
            y = [a * (b if name != "force" else 1) for a, b in zip(column(sel, key), v)]
            ax.plot(F, y, "-o", ms=3, color="C%d" % i,
                    label=name + (" (per pN)" if name == "force" else " x value"))
    for ax, what in zip(axes, ["axial", "transverse"]):
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("force (pN)")
        ax.set_ylabel("d %s / d ln(theta) (µm)" % what)
        ax.set_title("%s diameter: sensitivity by the implicit-function theorem" % what,
                     fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    save(fig, os.path.join(d, "sensitivities.png"))


def calibration(d):
    """The fitted ramp with its 95% band (from the Laplace covariance), the fitted data and the
    held-out data with their error bars."""
    with open(os.path.join(d, "calibration.json")) as f:
        info = json.load(f)
    rows = read_csv(os.path.join(d, "calibration.csv"))
    F = column(rows, "force_pN")
    fig, ax = plt.subplots(figsize=(6.8, 5))
    # Which model diameter the transverse data were fitted with: the width in the image plane
    # or the paper's D_T (older calibration.json files: D_T).
    transverse = {"width": "transverse (width)", "paper": "transverse (D_T)"}[
        info.get("transverse", "paper")]
    for key, color, label in [("axial", "C0", "axial"), ("transverse", "C3", transverse)]:
        y = column(rows, key + "_um")
        s = column(rows, key + "_sd_um")
        ax.plot(F, y, "-", color=color, lw=2, label="fit, " + label)
        ax.fill_between(F, [a - 1.96 * b for a, b in zip(y, s)],
                        [a + 1.96 * b for a, b in zip(y, s)], color=color, alpha=0.2, lw=0)
    sets = [("fit", "o", info.get("experiment", "fitted"))]
    if "heldout" in info:
        sets.append(("heldout", "^", info.get("heldout_file", "held out")))
    for key, marker, name in sets:
        pts = info[key]["comparison"]
        Fe = [p["force_pN"] for p in pts]
        for obs, color in [("axial", "C0"), ("transverse", "C3")]:
            err = [p[obs + "_err_um"] or 0.0 for p in pts]  # null: no bar
            ax.errorbar(Fe, [p[obs + "_exp_um"] for p in pts], yerr=err, fmt=marker,
                        color=color, mfc="white" if key == "fit" else color, capsize=3,
                        alpha=1 if key == "fit" else 0.6,
                        label="%s data, %s (%s)" % (key, obs, os.path.basename(name)))
    pars = ", ".join("%s = %.4g ± %.2g" % (k, v["value"], v["sd"])
                     for k, v in info["parameters"].items())
    fit, held = info["fit"], info.get("heldout")
    title = "Calibration: %s\nfit: axial %.1f%%, transverse %.1f%% mean error" % (
        pars, 100 * fit["mean_rel_err_axial"], 100 * fit["mean_rel_err_transverse"])
    if held:
        title += "; held out within bars: axial %d/%d, transverse %d/%d" % (
            held["within_bars_axial"], held["points_with_bars_axial"],
            held["within_bars_transverse"], held["points_with_bars_transverse"])
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("force (pN)")
    ax.set_ylabel("diameter (µm)")
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    save(fig, os.path.join(d, "calibration.png"))


PLANES = [("xy", "side: x (stretch) and y (disc axis)", "x (µm)", "y (µm)"),
          ("xz", "along the disc axis: x and z", "x (µm)", "z (µm)"),
          ("yz", "across the stretch axis: y and z", "y (µm)", "z (µm)")]


def sections(d):
    """Cross sections through the centre of mass, one row per force, models overlaid."""
    rows = read_csv(os.path.join(d, "sections.csv"))
    by = defaultdict(list)  # (force, plane, model) -> segments
    for r in rows:
        seg = [(float(r["u0_um"]), float(r["v0_um"])), (float(r["u1_um"]), float(r["v1_um"]))]
        by[(float(r["force_pN"]), r["plane"], r["bending"])].append(seg)
    forces = sorted({k[0] for k in by})
    models = sorted({k[2] for k in by})
    styles = {m: ("C%d" % i) for i, m in enumerate(models)}
    fig, axes = plt.subplots(len(forces), 3, figsize=(12, 3.6 * len(forces)), squeeze=False)
    for i, F in enumerate(forces):
        for j, (plane, what, xl, yl) in enumerate(PLANES):
            ax = axes[i][j]
            for m in models:
                segs = by.get((F, plane, m), [])
                if segs:
                    ax.add_collection(LineCollection(segs, colors=styles[m], lw=1.2, label=m))
            ax.autoscale()
            ax.set_aspect("equal")
            ax.set_title("%g pN, %s" % (F, what), fontsize=9)
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.legend(fontsize=8)
    save(fig, os.path.join(d, "sections.png"))


def deflation(d):
    """Side-view cross sections of every end state of the deflation study: one row per case
    (bending constant, in-plane scale), one panel per branch, coloured by shape class."""
    with open(os.path.join(d, "deflation.json")) as f:
        cases = json.load(f)["cases"]
    rows = read_csv(os.path.join(d, "sections.csv"))
    by = defaultdict(list)
    for r in rows:
        seg = [(float(r["u0_um"]), float(r["v0_um"])), (float(r["u1_um"]), float(r["v1_um"]))]
        by[(r["case"], r["branch"])].append(seg)
    cols = max(len(c["branches"]) for c in cases)
    fig, axes = plt.subplots(len(cases), cols, figsize=(3.4 * cols, 2.6 * len(cases)),
                             squeeze=False)
    colors = {"discocyte": "C0", "stomatocyte": "C3", "other": "C7"}
    for i, c in enumerate(cases):
        for j in range(cols):
            ax = axes[i][j]
            if j >= len(c["branches"]):
                ax.axis("off")
                continue
            b = c["branches"][j]
            segs = by.get((c["name"], b["branch"]), [])
            ax.add_collection(LineCollection(segs, colors=colors.get(b["shape"], "k"), lw=1.2))
            ax.autoscale()
            ax.set_aspect("equal")
            stab = ""
            if "stable" in b:
                stab = ", stable" if b["stable"] else ", unstable"
            ground = " (ground)" if b["branch"] == c.get("branch") else ""
            ax.set_title("k_bend %g kBT, in-plane x%g: %s%s\n%s%s, E = %.7g pN nm" % (
                c["k_bend_kBT"], c["inplane_scale"], b["branch"], ground, b["shape"], stab,
                b["energy_pN_nm"]["total"]), fontsize=7)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    fig.suptitle("Volume deflation end states (side view through the shortest principal axis, "
                 "µm): blue discocyte, red stomatocyte, grey other", fontsize=9)
    fig.tight_layout()
    save(fig, os.path.join(d, "deflation.png"))
    renders(d, cases)
    branches(d)


def branches(d):
    """DIR/deflation_branches.png: the Eq. 17 continuation. Top: E_disc - E_cup where both
    branches exist (each branch's energy interpolated linearly in ln k at the other's points),
    with the energy crossing. Bottom: lambda_1 along each branch, with the stability losses and
    the discocyte branch's change of shape."""
    with open(os.path.join(d, "deflation.json")) as f:
        eq17 = json.load(f).get("critical_eq17", {})
    found = eq17.get("branches", {})
    if not found:
        return
    import numpy as np
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    colors = {"discocyte": "C0", "stomatocyte": "C3"}
    pts = {name: sorted(b["points"], key=lambda p: p["k_bend_kBT"]) for name, b in found.items()}
    if len(pts) == 2:
        a, b = pts["discocyte"], pts["stomatocyte"]
        ka, ea = np.array([p["k_bend_kBT"] for p in a]), np.array([p["energy_pN_nm"] for p in a])
        kb, eb = np.array([p["k_bend_kBT"] for p in b]), np.array([p["energy_pN_nm"] for p in b])
        lo, hi = max(ka.min(), kb.min()), min(ka.max(), kb.max())
        k = np.array([x for x in ka if lo <= x <= hi])
        if len(k) and len(kb) >= 2:
            # At the disc branch's points, the cup branch's energy by a cubic spline in ln k
            # (linear interpolation errs by ~50 pN nm between points here, the size of the
            # differences).
            from scipy.interpolate import CubicSpline, interp1d
            cup = (CubicSpline(np.log(kb), eb) if len(kb) >= 4
                   else interp1d(np.log(kb), eb))
            top.plot(k, np.interp(np.log(k), np.log(ka), ea) - cup(np.log(k)), "o-", color="k",
                     ms=3)
            top.axhline(0, color="0.6", lw=0.8)
        else:
            top.text(0.5, 0.5, "the two branches do not coexist at any k_bend",
                     transform=top.transAxes, ha="center", va="center", fontsize=9)
            top.set_yticks([])
    top.set_ylabel("E(disc branch) - E(cup branch)  (pN nm)")
    for name, p in pts.items():
        k = [q["k_bend_kBT"] for q in p]
        lam = [q["lambda1_pN_per_nm"] for q in p]
        err = [q["lambda1_err_pN_per_nm"] for q in p]
        bottom.errorbar(k, lam, yerr=err, fmt="o-", ms=3, color=colors.get(name, "k"),
                        label=f"branch from the {name}")
        shapes = [q["shape"] for q in p]
        cup = [kk for kk, sh in zip(k, shapes) if sh != name]
        if cup:
            bottom.plot(cup, [lam[k.index(kk)] for kk in cup], "s", mfc="none", ms=7,
                        color=colors.get(name, "k"))
    bottom.axhline(0, color="0.6", lw=0.8)
    labels = {"stability_loss": "disc branch loses stability",
              "stomatocyte_stability_loss": "cup branch loses stability",
              "shape_transition": "disc branch becomes a cup", "energy_crossing": "energies cross"}
    for key, color, ls in (("stability_loss", "C0", "--"),
                           ("stomatocyte_stability_loss", "C3", "--"),
                           ("shape_transition", "C0", ":"), ("energy_crossing", "k", ":")):
        t = eq17.get(key, {})
        if t.get("found"):
            for ax in (top, bottom):
                ax.axvline(t["k_bend_kBT"], color=color, ls=ls, lw=1,
                           label=f"{labels[key]}: {t['k_bend_kBT']:.4g} kBT" if ax is bottom
                           else None)
    bottom.set_xscale("log")
    bottom.set_xlabel("k_bend (kBT)")
    bottom.set_ylabel("lowest non-rigid eigenvalue (pN/nm)")
    bottom.legend(fontsize=7)
    top.set_title("Eq. 17 by continuation (open squares: cup-shaped points of a branch)",
                  fontsize=9)
    fig.tight_layout()
    save(fig, os.path.join(d, "deflation_branches.png"))


def read_ply(path):
    """Vertices (n x 3) and triangles (m x 3) of a binary little-endian PLY written by erythro."""
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    nv = nf = 0
    for line in data[:end].decode().splitlines():
        t = line.split()
        if t[:2] == ["element", "vertex"]:
            nv = int(t[2])
        if t[:2] == ["element", "face"]:
            nf = int(t[2])
    x = np.frombuffer(data, dtype="<f8", count=3 * nv, offset=end).reshape(nv, 3)
    faces = np.frombuffer(data, dtype=np.dtype([("n", "u1"), ("v", "<i4", 3)]), count=nf,
                          offset=end + 24 * nv)
    return x, faces["v"]


def renders(d, cases):
    """A shaded 3D render of every end state, viewed from 30 degrees above its mid-plane."""
    import numpy as np
    cols = max(len(c["branches"]) for c in cases)
    fig = plt.figure(figsize=(3.2 * cols, 3.0 * len(cases)))
    colors = {"discocyte": "tab:blue", "stomatocyte": "tab:red", "other": "tab:gray"}
    for i, c in enumerate(cases):
        for j, b in enumerate(c["branches"]):
            path = os.path.join(d, "%s_%s.ply" % (c["name"], b["branch"]))
            if not os.path.exists(path):
                continue
            x, tri = read_ply(path)
            # Principal axes: the shortest one up.
            xc = x - x.mean(axis=0)
            w, v = np.linalg.eigh(xc.T @ xc)
            p = xc @ v[:, [2, 1, 0]] * 1e-3  # longest, middle, shortest (um)
            ax = fig.add_subplot(len(cases), cols, i * cols + j + 1, projection="3d")
            ax.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=tri,
                            color=colors.get(b["shape"], "tab:gray"), linewidth=0,
                            antialiased=False, shade=True)
            r = np.abs(p).max()
            ax.set_xlim(-r, r)
            ax.set_ylim(-r, r)
            ax.set_zlim(-r, r)
            ax.set_box_aspect((1, 1, 1))
            ax.view_init(elev=30, azim=-60)
            ax.set_axis_off()
            ax.set_title("k_bend %g, in-plane x%g\n%s: %s" % (
                c["k_bend_kBT"], c["inplane_scale"], b["branch"], b["shape"]), fontsize=7)
    fig.suptitle("Volume deflation end states (blue discocyte, red stomatocyte, grey other)",
                 fontsize=9)
    save(fig, os.path.join(d, "deflation_renders.png"))


# Paper Fig. 2 caption: "2, cyan; 3, magenta; 4, black; 5, yellow; 6, red; 7, blue; 8, green;
# and 9, white". The paper names no colour for degrees 0, 1 and 10 up: grey here.
DEGREE_COLORS = {2: "#00ffff", 3: "#ff00ff", 4: "#000000", 5: "#ffff00", 6: "#ff0000",
                 7: "#0000ff", 8: "#00c000", 9: "#ffffff"}
OTHER_COLOR = "#8c8c8c"
BACKGROUND = "#56657a"  # a mid slate: black (4) and white (9) balls both stand out on it


def degree_color(d):
    return DEGREE_COLORS.get(d, OTHER_COLOR)


def pct(p):
    return "<0.1%" if 0 < p < 0.05 else "%.1f%%" % p


def neighbour_pairs(x, radius):
    """All ordered pairs (i, j), i != j, of rows of x closer than radius: a grid of cells of
    that size, each point against its own and the 26 neighbouring cells."""
    import itertools
    import numpy as np
    cell = np.floor((x - x.min(axis=0)) / radius).astype(np.int64)
    dims = cell.max(axis=0) + 1

    def key(c):
        return (c[:, 0] * dims[1] + c[:, 1]) * dims[2] + c[:, 2]

    order = np.argsort(key(cell), kind="stable")
    sorted_keys = key(cell)[order]
    n = len(x)
    first_of_pair, second_of_pair = [], []
    for offset in itertools.product((-1, 0, 1), repeat=3):
        c = cell + offset
        inside = np.all((c >= 0) & (c < dims), axis=1)
        k = key(c)
        lo = np.searchsorted(sorted_keys, k, "left")
        count = np.where(inside, np.searchsorted(sorted_keys, k, "right") - lo, 0)
        first = np.cumsum(count) - count  # where each point's run starts in the output
        i = np.repeat(np.arange(n), count)
        j = order[np.arange(count.sum()) + np.repeat(lo - first, count)]
        close = (i != j) & (((x[i] - x[j]) ** 2).sum(axis=1) < radius * radius)
        first_of_pair.append(i[close])
        second_of_pair.append(j[close])
    return np.concatenate(first_of_pair), np.concatenate(second_of_pair)


def spacing_and_normals(x):
    """Median nearest-neighbour distance, and outward unit normals by principal components of
    each point's neighbours within 2 spacings (the direction of least spread), oriented away
    from the centroid (the cell surfaces are star-shaped about it). Points with fewer than 3
    neighbours get the radial direction."""
    import numpy as np
    n = len(x)
    # About 2.5 spacings: the area per point of a sphere of the points' mean square radius.
    radius = 2.5 * np.sqrt(4 * np.pi * np.mean(np.sum(x * x, axis=1)) / n)
    i, j = neighbour_pairs(x, radius)
    d = np.sqrt(((x[i] - x[j]) ** 2).sum(axis=1))
    nearest = np.full(n, np.inf)
    np.minimum.at(nearest, i, d)
    found = np.isfinite(nearest)
    spacing = float(np.median(nearest[found])) if found.any() else radius / 2.5
    near = d < min(2 * spacing, radius)
    i, j = i[near], j[near]
    rel = x[j] - x[i]
    count = np.bincount(i, minlength=n).astype(float)
    safe = np.maximum(count, 1)
    mean = np.stack([np.bincount(i, rel[:, a], n) for a in range(3)], axis=1) / safe[:, None]
    cov = np.empty((n, 3, 3))
    for a in range(3):
        for b in range(a, 3):
            cov[:, a, b] = cov[:, b, a] = (np.bincount(i, rel[:, a] * rel[:, b], n) / safe
                                           - mean[:, a] * mean[:, b])
    _, vectors = np.linalg.eigh(cov)
    normal = vectors[:, :, 0]  # eigenvalues ascending: the least spread
    radial = x / np.maximum(np.linalg.norm(x, axis=1), 1e-300)[:, None]
    normal[count < 3] = radial[count < 3]
    normal *= np.where((normal * radial).sum(axis=1) < 0, -1.0, 1.0)[:, None]
    return spacing, normal


def draw_balls(ax, x, normal, degree, right, up, toward, ball, half):
    """The balls facing the viewer (those just past the rim too, to round the outline) as a
    depth-sorted 2-D scatter, far ones first so that near ones cover them, each with a small
    highlight so that it reads as a ball; the axes span [-half, half] in nm."""
    import numpy as np
    from matplotlib.colors import to_rgba_array
    u, v, depth = x @ right, x @ up, x @ toward
    keep = normal @ toward > -0.1
    order = np.flatnonzero(keep)[np.argsort(depth[keep])]
    n = len(order)
    face = to_rgba_array([degree_color(int(d)) for d in degree[order]])
    # Mild Lambert shading, light from the upper left front, so that the shape (the dimples of
    # a biconcave disc) reads; mild, so that every colour stays recognisable.
    light = toward + 0.6 * up - 0.4 * right
    light = light / np.linalg.norm(light)
    face[:, :3] *= (0.72 + 0.28 * np.clip(normal[order] @ light, 0, 1))[:, None]
    edge = face.copy()
    edge[:, :3] *= 0.45  # a darker rim
    # Marker sizes are in points: the data-to-points scale of these axes.
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.figure.canvas.draw()
    pt_per_nm = ax.get_window_extent().width * 72.0 / ax.figure.dpi / (2 * half)
    diam = ball * pt_per_nm
    # Ball k then its highlight, interleaved, so that a nearer ball covers both.
    pos = np.empty((2 * n, 2))
    pos[0::2, 0], pos[0::2, 1] = u[order], v[order]
    pos[1::2, 0], pos[1::2, 1] = u[order] - 0.18 * ball, v[order] + 0.18 * ball
    sizes = np.empty(2 * n)
    sizes[0::2], sizes[1::2] = diam ** 2, (0.35 * diam) ** 2
    faces = np.empty((2 * n, 4))
    faces[0::2], faces[1::2] = face, (1, 1, 1, 0.55)
    edges = np.empty((2 * n, 4))
    edges[0::2], edges[1::2] = edge, (1, 1, 1, 0)
    widths = np.empty(2 * n)
    widths[0::2], widths[1::2] = max(0.08 * diam, 0.2), 0
    ax.scatter(pos[:, 0], pos[:, 1], s=sizes, c=faces, edgecolors=edges, linewidths=widths,
               marker="o", rasterized=True)
    ax.set_facecolor(BACKGROUND)
    ax.set_xticks([])
    ax.set_yticks([])
    return n


def network(d):
    """Paper-style render of a random network: every junction a ball coloured by its degree
    (Fig. 2 colour code), the visible half seen from +z and from 60 degrees above the equator
    (the biconcave disc's axis is y); and g(r) with R_C if DIR/rdf.csv exists."""
    import numpy as np
    from matplotlib.lines import Line2D
    with open(os.path.join(d, "vertices.csv")) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(os.path.join(d, "vertices.csv"), delimiter=",", skiprows=1, ndmin=2,
                      usecols=[header.index(k) for k in ("x_nm", "y_nm", "z_nm", "degree")])
    x, degree = data[:, :3], data[:, 3].astype(int)
    stats = {}
    if os.path.exists(os.path.join(d, "stats.json")):
        with open(os.path.join(d, "stats.json")) as f:
            stats = json.load(f)
    x = x - x.mean(axis=0)
    ball, normal = spacing_and_normals(x)
    half = 1.02 * np.linalg.norm(x, axis=1).max() + ball  # both views at one scale

    e = np.radians(60)
    views = [("front (from +z)", (1, 0, 0), (0, 1, 0), (0, 0, 1)),
             ("oblique, 60° above the equator (axis y up)", (1, 0, 0),
              (0, np.cos(e), -np.sin(e)), (0, np.sin(e), np.cos(e)))]
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.6), facecolor="white")
    # The layout first: the marker sizes follow from the axes' final size.
    fig.subplots_adjust(left=0.01, right=0.99, top=0.88, bottom=0.1, wspace=0.02)
    for ax, (what, right, up, toward) in zip(axes, views):
        shown = draw_balls(ax, x, normal, degree, np.array(right), np.array(up),
                           np.array(toward), ball, half)
        ax.set_title("%s: %d visible balls" % (what, shown), fontsize=9)

    hist = {int(k): float(v) for k, v in stats.get("degree_histogram", {}).items()}
    if not hist:  # percentages from the vertices themselves
        values, counts = np.unique(degree, return_counts=True)
        hist = {int(k): 100.0 * c / len(degree) for k, c in zip(values, counts)}
    handles = []
    for k in sorted(k for k in hist if k in DEGREE_COLORS and hist[k] > 0):
        handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=DEGREE_COLORS[k],
                              mec="#333333", label="degree %d: %s" % (k, pct(hist[k]))))
    others = sorted(k for k in hist if k not in DEGREE_COLORS and hist[k] > 0)
    if others:
        handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=OTHER_COLOR, mec="#333333",
                              label="grey, degree %s: %s" % (
                                  ", ".join(str(k) for k in others),
                                  pct(sum(hist[k] for k in others)))))
    leg = fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 5),
                     fontsize=9, frameon=True, facecolor=BACKGROUND, edgecolor="none",
                     labelcolor="white", bbox_to_anchor=(0.5, 0.0))
    leg.get_frame().set_alpha(1)

    n = int(stats.get("vertices", len(x)))
    title = "%s: %s vertices" % (stats.get("network", os.path.basename(os.path.normpath(d))),
                                 format(n, ","))
    if "surface" in stats:
        title += " on the %s" % stats["surface"]
    if "r_c_nm" in stats:
        title += ", linked closer than R_C = %g nm" % stats["r_c_nm"]
    fig.suptitle(title + "\nballs coloured by degree (paper Fig. 2 colours), %.0f nm across"
                 % ball, fontsize=10)
    save(fig, os.path.join(d, "render.png"))

    rdf_path = os.path.join(d, "rdf.csv")
    if os.path.exists(rdf_path):
        rows = read_csv(rdf_path)
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot(column(rows, "r_nm"), column(rows, "g"), "-", color="C0", lw=1.5)
        ax.axhline(1, color="k", lw=0.6, alpha=0.5)
        if "r_c_nm" in stats:
            ax.axvline(stats["r_c_nm"], color="C3", lw=1.2,
                       label="R_C = %g nm (links)" % stats["r_c_nm"])
        if "rdf_first_minimum_nm" in stats:
            ax.axvline(stats["rdf_first_minimum_nm"], color="C2", lw=1.2, ls="--",
                       label="first minimum of g: %.1f nm" % stats["rdf_first_minimum_nm"])
        ax.set_xlabel("r (nm, chord distance)")
        ax.set_ylabel("g(r)")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.set_title("Radial distribution function: %s" % stats.get("network", ""), fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        save(fig, os.path.join(d, "rdf.png"))


def md(d):
    """Temperature, energy and (under load) the tweezers diameters against time of a CGMD run,
    with the averaging window shaded and the averages with their errors."""
    rows = read_csv(os.path.join(d, "md.csv"))
    with open(os.path.join(d, "md.json")) as f:
        info = json.load(f)
    loaded = "axial_um" in rows[0]
    t = [v * 1e-3 for v in column(rows, "time_ns")]  # us
    avg = info["averages"]
    t_eq = info["equilibration_steps"] * info["dt_ns"] * 1e-3
    panels = [("temperature_K", "temperature (K)"), ("energy_pN_nm", "energy (pN nm)")]
    if loaded:
        panels += [("axial_um", "axial diameter (um)"), ("transverse_um", "transverse (um)")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.4, 2.0 * len(panels)), sharex=True)
    for ax, (key, label) in zip(axes, panels):
        ax.plot(t, column(rows, key), "-", lw=0.8, color="C0")
        ax.axvspan(t_eq, t[-1], color="0.9", zorder=-1)
        if key in avg:
            a = avg[key]
            ax.axhline(a["mean"], color="C3", lw=1,
                       label="mean %.5g +- %.2g" % (a["mean"], a["error"]))
            ax.legend(loc="best", fontsize=8)
        ax.set_ylabel(label)
    mass_Da = info["mass_pN_ns2_per_nm"] / 1.66053906660e-6
    axes[-1].set_xlabel("time (us, fictitious mass %.0e Da)" % mass_Da)
    settings = info.get("settings", {})
    force = settings.get("tweezers_force_pN", settings.get("force_pN", 0))
    axes[0].set_title("CGMD: %d steps of %.3g ns, F = %g pN" % (info["steps"], info["dt_ns"],
                                                                force))
    save(fig, os.path.join(d, "md.png"))


def md_check(d):
    """CGMD time averages at 300 K against the quasi-static Newton diameters."""
    with open(os.path.join(d, "md_check.json")) as f:
        info = json.load(f)
    pts = info["forces"]
    F = [p["force_pN"] for p in pts]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for key, color, name in (("axial_um", "C0", "axial"), ("transverse_um", "C3", "transverse")):
        ax.plot(F, [p["newton"][key] for p in pts], "-", color=color, lw=1.5,
                label="Newton, %s" % name)
        ax.errorbar(F, [p["md"][key]["mean"] for p in pts],
                    yerr=[2 * p["md"][key]["error"] for p in pts], fmt="o", color=color,
                    ms=5, capsize=3, label="CGMD 300 K, %s (2 s.e.)" % name)
    ax.set_xlabel("total force F (pN)")
    ax.set_ylabel("diameter (um)")
    ax.set_title("CGMD against quasi-static Newton, %d vertices" % info["vertices"])
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, os.path.join(d, "md_check.png"))


RVE_REFERENCE = "L6/newton/1e-08/4"
RVE_FORCES = (50.0, 100.0, 150.0, 200.0)


def rve_errors(run, ref, forces=RVE_FORCES):
    """Largest relative errors over the forces of RVE_FORCES that the run has: diameters (axial,
    transverse, both) and the energy change E(F) - E(0), against the reference run."""
    def at(r, F):
        for p in r["points"]:
            if abs(p["force_pN"] - F) < 1e-9:
                return p
        return None

    ea = et = ee = 0.0
    e0, r0 = at(run, 0.0)["energy_pN_nm"]["total"], at(ref, 0.0)["energy_pN_nm"]["total"]
    compared = 0
    for F in forces:
        p, q = at(run, F), at(ref, F)
        if p is None:
            continue  # a ramp of 1 or 2 load steps has only 200 pN, or 100 and 200 pN
        compared += 1
        ea = max(ea, abs(p["axial_um"] / q["axial_um"] - 1))
        et = max(et, abs(p["transverse_um"] / q["transverse_um"] - 1))
        dq = q["energy_pN_nm"]["total"] - r0
        ee = max(ee, abs((p["energy_pN_nm"]["total"] - e0) / dq - 1))
    if compared == 0:
        return None
    return ea, et, max(ea, et), ee


def fit_exponent(points):
    """Least-squares slope of log y against log x."""
    import math
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def runtime_vs_error(d):
    with open(os.path.join(d, "runs.json")) as f:
        runs = json.load(f)
    ref = next((r for r in runs if r["key"] == RVE_REFERENCE), None)
    if ref is None:
        print("plot.py: %s/runs.json has no reference run %s" % (d, RVE_REFERENCE),
              file=sys.stderr)
        sys.exit(1)
    rows = []
    for r in runs:
        if r["key"] == RVE_REFERENCE:
            continue
        e = rve_errors(r, ref)
        h = rve_errors(r, ref, (150.0, 200.0))
        if e is not None:
            rows.append(dict(r, err_axial=e[0], err_transverse=e[1], err=e[2], err_energy=e[3],
                             err_high=h[2] if h else float("nan")))
    rows.sort(key=lambda r: r["wall_s"])

    def pareto(key):
        front, best = [], float("inf")
        for r in rows:
            if r["converged"] and r[key] < best:
                best = r[key]
                front.append(r)
        return front

    front, front_high = pareto("err"), pareto("err_high")
    front_keys = {r["key"] for r in front}

    def label(r):
        return "%s %s %g pN, %d steps" % (r["network"], r["solver"], r["residual_pN"], r["steps"])

    order = {"newton": 0, "lbfgs": 1, "fire": 2, "cgmd": 3}
    lines = ["| network | vertices | solver | residual pN | load steps | wall s | evaluations "
             "| axial err | transverse err | energy err | err 150-200 pN | converged | Pareto |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (order.get(r["solver"], 9), r["vertices"],
                                         -r["residual_pN"], r["steps"])):
        lines.append("| %s | %d | %s | %g | %d | %.2f | %d | %.2e | %.2e | %.2e | %.2e | %s | %s |"
                     % (r["network"], r["vertices"], r["solver"], r["residual_pN"], r["steps"],
                        r["wall_s"], r["evaluations"], r["err_axial"], r["err_transverse"],
                        r["err_energy"], r["err_high"], "yes" if r["converged"] else "no",
                        "**yes**" if r["key"] in front_keys else ""))
    # A run's error against the reference mixes the network's discretization error with the
    # solver's; the two can cancel by luck. The bound that does not rely on luck: the network's
    # floor (its tightest Newton run against the reference) plus the run's distance from that
    # tightest run.
    own = {}
    for r in runs:
        if r["solver"] == "newton" and r["steps"] == 4:
            if r["network"] not in own or r["residual_pN"] < own[r["network"]]["residual_pN"]:
                own[r["network"]] = r
    for r in rows:
        o = own.get(r["network"])
        floor_e = rve_errors(o, ref) if o is not None and o["key"] != RVE_REFERENCE else None
        se = rve_errors(r, o) if o is not None and o["key"] != r["key"] else (0, 0, 0, 0)
        fe = floor_e[2] if floor_e else 0.0
        r["err_bound"] = fe + (se[2] if se else float("nan"))
    lines += ["", "Discretization floor of each network (its tightest Newton run against the "
              "reference, largest relative diameter error at 50-200 pN):", ""]
    for n, o in sorted(own.items(), key=lambda kv: kv[1]["vertices"]):
        e = rve_errors(o, ref) if o["key"] != RVE_REFERENCE else (0, 0, 0, 0)
        lines.append("- %s (%d vertices, Newton %g pN): axial %.2e, transverse %.2e" % (
            n, o["vertices"], o["residual_pN"], e[0], e[1]))
    lines += ["", "Cheapest run whose bound (network floor + distance from the network's "
              "tightest run, 50-200 pN) is within each accuracy:", ""]
    for target in (1e-2, 1e-3, 1e-4):
        pick = next((r for r in rows if r["converged"] and r["err_bound"] <= target), None)
        lines.append("- %g%%: %s" % (100 * target, "none measured" if pick is None else
                                     "%s (%.2f s, bound %.2e, error %.2e)" % (
                                         label(pick), pick["wall_s"], pick["err_bound"],
                                         pick["err"])))
    for name, fr, key in (("at 50-200 pN", front, "err"), ("at 150-200 pN", front_high,
                                                             "err_high")):
        lines += ["", "Cheapest configuration on the Pareto front for each accuracy (largest "
                  "relative diameter error %s):" % name, ""]
        for target in (1e-2, 1e-3, 1e-4):
            pick = next((r for r in fr if r[key] <= target), None)
            lines.append("- %g%%: %s" % (100 * target, "none measured" if pick is None else
                                         "%s (%.2f s, error %.2e)" % (label(pick), pick["wall_s"],
                                                                      pick[key])))
    lines += ["", "Cost against network size N, wall s ~ N^a, levels L3-L6 at one tolerance:", ""]
    for solver in ("newton", "lbfgs", "fire", "cgmd"):
        for tol in (1e-3, 1e-2, 1e-1):
            pts = [(r["vertices"], r["wall_s"]) for r in rows
                   if r["solver"] == solver and r["residual_pN"] == tol and r["steps"] == 4
                   and r["network"].startswith("L") and r["converged"]]
            if len(pts) >= 2:
                lines.append("- %s at %g pN: a = %.2f (%s)" % (
                    solver, tol, fit_exponent(pts),
                    ", ".join("%d: %.2f s" % p for p in sorted(pts))))
                break
    disc = sorted((r["vertices"], r["err"]) for r in rows if r["solver"] == "newton"
                  and r["residual_pN"] == 1e-8 and r["network"].startswith("L"))
    if len(disc) >= 2:
        lines += ["", "Discretization error of the converged curve against N (Newton, 1e-8 pN): "
                  "error ~ N^%.2f (%s)" % (fit_exponent(disc), ", ".join(
                      "%d: %.2e" % p for p in disc))]
    text = "\n".join(lines) + "\n"
    tmp = os.path.join(d, "summary.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(d, "summary.md"))
    print(text)

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), sharey=True)
    colors = {"newton": "C0", "lbfgs": "C1", "fire": "C2", "cgmd": "C3"}
    markers = {"L3": "v", "L4": "s", "L5": "D", "L6": "o", "paper": "*"}
    floor = 1e-7  # errors below it (solver runs on the reference network) are drawn at it
    for ax, fr, key, name in ((axes[0], front, "err", "50-200 pN"),
                              (axes[1], front_high, "err_high", "150-200 pN")):
        for r in rows:
            if r[key] != r[key]:  # NaN: the run has no load step at these forces
                continue
            c = colors.get(r["solver"], "k")
            ax.loglog(r["wall_s"], max(r[key], floor), markers.get(r["network"], "x"), color=c,
                      ms=7 if r["converged"] else 5, mfc=c if r["converged"] else "none",
                      alpha=0.85)
        ax.loglog([r["wall_s"] for r in fr], [max(r[key], floor) for r in fr], "k-", lw=1,
                  alpha=0.6, label="Pareto front")
        for s_, c in colors.items():
            ax.plot([], [], "o", color=c, label=s_)
        for n, m in markers.items():
            ax.plot([], [], m, color="gray", label=n)
        for t in (1e-2, 1e-3, 1e-4):
            ax.axhline(t, color="gray", lw=0.5, ls=":")
        ax.set_xlabel("wall time of the ramp 0-200 pN (s, one thread)")
        ax.set_title("largest relative diameter error at %s" % name)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("relative error against L6 Newton 1e-8 pN")
    axes[0].legend(loc="lower left", fontsize=7, ncol=2)
    fig.suptitle("Tweezers ramp: run time against error (open: not converged)")
    save(fig, os.path.join(d, "runtime_vs_error.png"))


def accuracy(d):
    """The certified ending's error estimates against the true errors (bench/runtime_vs_error,
    group accuracy): estimate against truth per diameter and step, and the accuracy asked
    against the accuracy achieved."""
    with open(os.path.join(d, "accuracy.json")) as f:
        runs = json.load(f)
    pts = []  # (run, force, name, relative true error, relative estimate)
    for r in runs:
        for p in r["points"]:
            for q in ("axial", "transverse"):
                est = p[q + "_err_um"]
                true = p[q + "_true_um"]
                if est is None:
                    continue
                pts.append((r, p["force_pN"], q, (true - p[q + "_um"]) / true, est / true))
    floor = 1e-11  # the reference's own rounding (Newton to 1e-9 pN)
    cmp = [x for x in pts if abs(x[3]) > floor]
    ratios = [x[4] / x[3] for x in cmp]
    inside = sum(0.3 <= r <= 3 for r in ratios)
    colors = {"newton": "C0", "lbfgs": "C1", "fire": "C2"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    ax = axes[0]
    for (r, F, q, t, e) in cmp:
        ax.loglog(abs(t), abs(e), "o" if r["rule"] == "accuracy" else "s", ms=3.5,
                  color=colors.get(r["solver"], "k"), mfc="none" if e * t < 0 else None,
                  alpha=0.8)
    lo = min(abs(x[3]) for x in cmp) / 2
    hi = max(abs(x[3]) for x in cmp) * 2
    ax.plot([lo, hi], [lo, hi], "k-", lw=1)
    ax.plot([lo, hi], [0.3 * lo, 0.3 * hi], "k:", lw=0.8)
    ax.plot([lo, hi], [3 * lo, 3 * hi], "k:", lw=0.8, label="0.3 to 3 times")
    for s_, c in colors.items():
        ax.plot([], [], "o", color=c, label=s_)
    ax.plot([], [], "o", color="gray", label="stopped on --accuracy")
    ax.plot([], [], "s", color="gray", label="stopped on --residual")
    ax.set_xlabel("true relative error of a diameter (against its minimum)")
    ax.set_ylabel("estimated relative error")
    ax.set_title("%d of %d estimates within 0.3-3 of the truth" % (inside, len(ratios)))
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3, which="both")
    ax = axes[1]
    rows = []
    for r in runs:
        if r["rule"] != "accuracy":
            continue
        worst = max(abs((p[q + "_true_um"] - p[q + "_um"]) / p[q + "_true_um"])
                    for p in r["points"] for q in ("axial", "transverse"))
        rows.append((r, worst))
        ax.loglog(r["value"], max(worst, floor), "o", color=colors.get(r["solver"], "k"),
                  ms=5, alpha=0.8)
    ax.plot([1e-7, 2e-2], [1e-7, 2e-2], "k-", lw=1, label="achieved = asked")
    ax.axhline(floor, color="gray", lw=0.5, ls=":")
    ax.set_xlabel("accuracy asked (--accuracy)")
    ax.set_ylabel("largest true relative error of the diameters over the ramp")
    ax.set_title("requested against achieved accuracy")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.suptitle("Error estimates of the certified ending, tweezers ramps 0-200 pN")
    save(fig, os.path.join(d, "accuracy.png"))
    lines = ["| network | solver | rule | value | steps | largest true rel. error | ratios "
             "estimate/true (min-max) | wall s |", "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        rs = [x[4] / x[3] for x in cmp if x[0] is r]
        worst = max(abs((p[q + "_true_um"] - p[q + "_um"]) / p[q + "_true_um"])
                    for p in r["points"] for q in ("axial", "transverse"))
        lines.append("| %s | %s | %s | %g | %d | %.2e | %s | %.1f |" % (
            r["network"], r["solver"], r["rule"], r["value"], len(r["points"]), worst,
            "%.3f-%.3f" % (min(rs), max(rs)) if rs else "-", r["wall_s"]))
    lines.append("")
    lines.append("%d of %d estimates within 0.3-3 of the true error (true error above %g); "
                 "ratios from %.3f to %.3f, median %.3f." % (
                     inside, len(ratios), floor, min(ratios), max(ratios),
                     sorted(ratios)[len(ratios) // 2]))
    met = sum(w <= r["value"] for r, w in rows)
    lines.append("%d of %d accuracy-rule runs achieved the accuracy asked." % (met, len(rows)))
    tmp = os.path.join(d, "accuracy.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(d, "accuracy.md"))
    print("\n".join(lines[-2:]))


# The Eq. 17 thresholds of deflation.json's critical_eq17, with their labels in the figure.
THRESHOLDS = [("shape_transition", "disc branch: change to a cup", "o", "C0"),
              ("stability_loss", "disc branch: stability loss", "v", "C2"),
              ("stomatocyte_stability_loss", "cup branch: stability loss", "s", "C3"),
              ("energy_crossing", "energy crossing", "D", "k")]


def resolution_levels(d):
    """The runs under DIR (one deflation.json per subdirectory) grouped by vertex count: for
    each level, the networks and each threshold's k_bend (kBT) where it was found."""
    levels = defaultdict(lambda: {"runs": [], **{k: [] for k, *_ in THRESHOLDS}})
    for name in sorted(os.listdir(d)):
        path = os.path.join(d, name, "deflation.json")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            j = json.load(f)
        c = j.get("critical_eq17", {})
        if "branches" not in c:
            continue
        lv = levels[j["vertices"]]
        lv["runs"].append(name)
        found = {k: c[k] for k, *_ in THRESHOLDS if c.get(k, {}).get("found")}
        for k, t in found.items():
            lv[k].append(t["k_bend_kBT"])
        if found:  # kappa and lambda are proportional to k_bend, lambda through the network's mu
            t = next(iter(found.values()))
            lv.setdefault("kappa_per_kBT", []).append(t["kappa_J"] / t["k_bend_kBT"])
            lv.setdefault("lambda_per_kBT", []).append(t["lambda"] / t["k_bend_kBT"])
    if not levels:
        raise SystemExit("plot.py resolution: no %s/*/deflation.json with an Eq. 17 "
                         "continuation (erythro deflate with continuation_points > 1)" % d)
    return dict(sorted(levels.items()))


def mean_sd(v):
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return m, sd


def resolution_step(a, b):
    """The step between two levels' means (b - a), pooled t and its 95% interval."""
    ma, sa = mean_sd(a)
    mb, sb = mean_sd(b)
    dof = len(a) + len(b) - 2
    sp = math.sqrt(((len(a) - 1) * sa ** 2 + (len(b) - 1) * sb ** 2) / dof)
    se = sp * math.sqrt(1 / len(a) + 1 / len(b))
    from scipy.stats import t as student_t
    q = student_t.ppf(0.975, dof)
    return {"step_kBT": mb - ma, "relative": (mb - ma) / ma, "t": (mb - ma) / se, "dof": dof,
            "ci95_kBT": [mb - ma - q * se, mb - ma + q * se]}


def resolution_limit(ns, values):
    """Weighted least squares of the level means against the link length, h ~ N^(-1/2)
    (weights 1/se^2): the intercept is the N -> infinity limit, with its standard error."""
    h = [n ** -0.5 for n in ns]
    m = [mean_sd(v)[0] for v in values]
    w = [len(v) / mean_sd(v)[1] ** 2 for v in values]
    sw = sum(w)
    hx = sum(wi * x for wi, x in zip(w, h)) / sw
    my = sum(wi * y for wi, y in zip(w, m)) / sw
    sxx = sum(wi * (x - hx) ** 2 for wi, x in zip(w, h))
    slope = sum(wi * (x - hx) * (y - my) for wi, x, y in zip(w, h, m)) / sxx
    limit = my - slope * hx
    chi2 = sum(wi * (y - limit - slope * x) ** 2 for wi, x, y in zip(w, h, m))
    return {"limit_kBT": limit, "error_kBT": math.sqrt(1 / sw + hx ** 2 / sxx),
            "slope_kBT": slope, "chi2": chi2, "dof": len(ns) - 2}


def resolution(d):
    """DIR/resolution.png and resolution.md: the Eq. 17 thresholds (docs/studies.md,
    "Stability by continuation") of every deflate run in DIR/*/, against the network's size.
    The change to a cup, where every network has one, gets the step between the two largest
    sizes (pooled t, 95% interval) and its limit linear in the link length."""
    levels = resolution_levels(d)
    ns = list(levels)
    lines = ["| vertices | networks | " + " | ".join(label for _, label, *_ in THRESHOLDS) + " |",
             "|---|---|" + "---|" * len(THRESHOLDS)]
    for n, lv in levels.items():
        cells = []
        for k, *_ in THRESHOLDS:
            v = lv[k]
            if not v:
                cells.append("none")
            elif len(v) == 1:
                cells.append("%.1f (1)" % v[0])
            else:
                m, sd = mean_sd(v)
                cells.append("%.1f ± %.1f (%d: %s)" % (m, sd, len(v),
                                                       ", ".join("%.1f" % x for x in v)))
        lines.append("| %d | %d | %s |" % (n, len(lv["runs"]), " | ".join(cells)))
    lines.append("")
    lines.append("k_bend in kBT: mean ± sd over the networks that have the threshold (how many: "
                 "their values).")
    key = "shape_transition"
    # Levels with a spread to weigh them by (two networks or more, not all equal).
    full = [n for n in ns if len(levels[n][key]) >= 2 and mean_sd(levels[n][key])[1] > 0]
    summary = {"levels": {str(n): levels[n] for n in ns}}
    if len(full) >= 2:
        a, b = levels[full[-2]][key], levels[full[-1]][key]
        st = resolution_step(a, b)
        summary["step"] = st
        lines.append("Change to a cup, %d to %d vertices: %+.1f kBT (%+.1f%%), t = %.2f (%d dof), "
                     "95%% interval %+.1f to %+.1f kBT (%+.1f%% to %+.1f%%)." % (
                         full[-2], full[-1], st["step_kBT"], 100 * st["relative"], st["t"],
                         st["dof"], *st["ci95_kBT"],
                         *(100 * x / mean_sd(a)[0] for x in st["ci95_kBT"])))
    if len(full) >= 3:
        lim = resolution_limit(full, [levels[n][key] for n in full])
        top = levels[full[-1]]
        kappa = sum(top["kappa_per_kBT"]) / len(top["kappa_per_kBT"])
        lam = sum(top["lambda_per_kBT"]) / len(top["lambda_per_kBT"])
        lim.update(kappa_J=kappa * lim["limit_kBT"], lambda_=lam * lim["limit_kBT"])
        summary["limit"] = lim
        lines.append("Change to a cup, linear in the link length h ~ N^(-1/2) (levels %s): limit "
                     "%.0f ± %.0f kBT (κ = %.3g J, λ = %.3g with the largest networks' μ), "
                     "χ² %.2f with %d dof." % (", ".join(map(str, full)), lim["limit_kBT"],
                                               lim["error_kBT"], lim["kappa_J"], lim["lambda_"],
                                               lim["chi2"], lim["dof"]))
    tmp = os.path.join(d, "resolution.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(d, "resolution.md"))
    print("\n".join(lines))

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, keys in zip(axes, (THRESHOLDS[:1], THRESHOLDS[1:])):
        for k, label, marker, colour in keys:
            pts = [(n ** -0.5, v) for n in ns for v in levels[n][k]]
            if pts:
                ax.plot(*zip(*pts), marker, color=colour, mfc="none", label="%s (%d of %d "
                        "networks)" % (label, len(pts), sum(len(lv["runs"]) for lv in
                                                            levels.values())))
            if k == key:
                ms = [(n ** -0.5, *mean_sd(levels[n][k])) for n in ns if levels[n][k]]
                ax.errorbar([m[0] for m in ms], [m[1] for m in ms],
                            yerr=[0 if math.isnan(m[2]) else m[2] for m in ms], fmt="-",
                            color=colour, capsize=3, label="mean ± sd over networks")
        if "limit" in summary and keys[0][0] == key:
            lim = summary["limit"]
            hs = [0, max(n ** -0.5 for n in ns)]
            ax.plot(hs, [lim["limit_kBT"] + lim["slope_kBT"] * h for h in hs], ":", color="C0",
                    label="linear in h: %.0f ± %.0f kBT at N → ∞" % (lim["limit_kBT"],
                                                                    lim["error_kBT"]))
            ax.errorbar([0], [lim["limit_kBT"]], yerr=[lim["error_kBT"]], fmt="*", color="C0",
                        ms=10, capsize=3)
        ax.set_xlim(-0.03 * ns[0] ** -0.5, 1.05 * ns[0] ** -0.5)
        # Linear in N^(-1/2), the link length's scale, so that first-order convergence is a line.
        ax.set_xticks([0] + [n ** -0.5 for n in ns])
        ax.set_xticklabels(["∞"] + ["{:,}".format(n) for n in ns])
        ax.set_xlabel("vertices N (the axis is linear in N^(-1/2), the link length)")
        ax.set_ylabel("k_bend (kBT)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[1].set_yscale("log")
    axes[0].set_title("the disc branch's change to a cup", fontsize=9)
    axes[1].set_title("stability losses and energy crossings (network by network)", fontsize=9)
    fig.suptitle("Eq. 17 thresholds against the network's size (%s)" % os.path.basename(
        os.path.abspath(d)))
    save(fig, os.path.join(d, "resolution.png"))
    with open(os.path.join(d, "resolution.json.tmp"), "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(os.path.join(d, "resolution.json.tmp"), os.path.join(d, "resolution.json"))


def main(argv):
    kinds = {"tweezers": tweezers, "sections": sections, "deflation": deflation,
             "sensitivities": sensitivities, "calibration": calibration,
             "network": network, "md": md, "md-check": md_check,
             "runtime-vs-error": runtime_vs_error, "accuracy": accuracy,
             "resolution": resolution}
    if len(argv) != 3 or argv[1] not in kinds:
        print(__doc__, file=sys.stderr)
        return 2
    if not os.path.isdir(argv[2]):
        print("plot.py: %s: no such directory" % argv[2], file=sys.stderr)
        return 2
    kinds[argv[1]](argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
