#!/usr/bin/env python3
"""Figures of erythro's studies, drawn from the CSV and JSON files a study wrote.

    python3 scripts/plot.py tweezers DIR   # DIR/tweezers.png (paper Fig. 8), DIR/sections.png
    python3 scripts/plot.py sections DIR   # DIR/sections.png: cross sections (paper Fig. 7)
    python3 scripts/plot.py deflation DIR  # DIR/deflation.png (sections), deflation_renders.png

erythro runs this itself at the end of a study (unless --no-plot); it needs only python3 and
matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""
import csv
import json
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
    ax.legend(fontsize=8, loc="center right")
    save(fig, os.path.join(d, "tweezers.png"))
    if os.path.exists(os.path.join(d, "sections.csv")):
        sections(d)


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


def main(argv):
    kinds = {"tweezers": tweezers, "sections": sections, "deflation": deflation}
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
