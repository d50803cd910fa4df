#!/usr/bin/env python3
"""A deflated state from Python (paper Fig. 5): a spherical network deflated at fixed area to
65% of its volume, its end state drawn in a cross section and in 3D.

    PYTHONPATH=build/python /usr/bin/python3 examples/deflation_state.py [--level 4
        --vertices 1800] [--k-bend 69] [--out out/py_deflation]

The default network (level 4, 1,800 vertices) runs in about 30 s on 2 cores; the paper's
study uses level 5 (7,168 vertices, a few minutes) or 6 (studies/scenes/fig5.toml). Writes OUT/deflation_state.png.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import erythro  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", type=int, default=4, help="icosahedron level [4]")
    ap.add_argument("--vertices", type=int, default=1800, help="vertices kept [1800]")
    ap.add_argument("--k-bend", type=float, default=69, help="bending constant (kBT) [69]")
    ap.add_argument("--out", default="out/py_deflation", help="output directory")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    d = erythro.deflation(level=args.level, vertices=args.vertices, k_bend_kBT=[args.k_bend],
                          inplane_scaled_k_bend_kBT=[], stability=False, progress=True)
    (case,) = d["cases"]
    # The ground state: the branch the study reports for the case.
    branch = next(b for b in case["branches"] if b["branch"] == case.get("branch"))
    x = branch["vertices"] - branch["vertices"].mean(axis=0)
    # The disc's axis: the shortest principal axis of the vertices.
    _, _, axes = np.linalg.svd(x, full_matrices=False)
    u, n = axes[0], axes[2]
    tri = d["triangles"]

    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    # The cross section through the axis: vertices near the plane spanned by u and n.
    w = np.cross(n, u)
    near = np.abs(x @ w) < 0.03 * np.ptp(x @ u)
    ax.plot(x[near] @ u / 1000, x[near] @ n / 1000, ".", ms=3)
    ax.set_aspect("equal")
    ax.set_xlabel("um")
    ax.set_ylabel("um")
    ax.set_title("%s, k_bend %g kBT: reduced volume %.3f" % (
        case["shape"], case["k_bend_kBT"], case["reduced_volume"]), fontsize=9)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    p = x @ np.stack([u, w, n], axis=1) / 1000
    ax3.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=tri, color="C3", lw=0.1,
                     edgecolor="k", alpha=0.9)
    ax3.set_box_aspect(np.ptp(p, axis=0))
    ax3.set_title("%d vertices" % d["vertices"], fontsize=9)
    path = os.path.join(args.out, "deflation_state.png")
    fig.savefig(path, dpi=150, bbox_inches="tight")
    print("wrote %s: %s, energy %.6g pN nm" % (path, case["shape"], case["energy_pN_nm"]["total"]))


if __name__ == "__main__":
    main()
