#!/usr/bin/env python3
"""Paper Fig. 8 from Python: the optical-tweezers ramp, axial and transverse diameters against
force, plotted against Mills et al. (2004).

    PYTHONPATH=build/python /usr/bin/python3 examples/fig8.py [--level 4 --vertices 1800]
        [--out out/py_fig8]

The default network (level 4, 1,800 vertices, coarse-grained to its link length) runs in
about 10 s on 2 cores; --level 6 --vertices 28673 is the paper's network (about 3 minutes). Writes OUT/fig8.png and OUT/fig8.csv.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import erythro  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", type=int, default=4, help="icosahedron level [4]")
    ap.add_argument("--vertices", type=int, default=1800, help="vertices kept [1800]")
    ap.add_argument("--steps", type=int, default=10, help="load steps to 200 pN [10]")
    ap.add_argument("--out", default="out/py_fig8", help="output directory [out/py_fig8]")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    # The paper's tweezers set (Fig. 6) on the biconcave start, stress-free there.
    r = erythro.tweezers_ramp(level=args.level, vertices=args.vertices, force_max_pN=200,
                              steps=args.steps, experiment=erythro.MILLS2004, progress=True,
                              preset="tweezers", bending="eq4")
    c = r["curve"]
    with open(os.path.join(args.out, "fig8.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(c.keys())
        w.writerows(zip(*c.values()))

    exp = erythro.read_experiment(erythro.MILLS2004)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.errorbar(c["force_pN"], c["axial_um"], yerr=c["axial_err_um"], color="C0", lw=2,
                label="erythro, axial")
    ax.errorbar(c["force_pN"], c["transverse_um"], yerr=c["transverse_err_um"], color="C3",
                lw=2, label="erythro, transverse")
    F = [e["force_pN"] for e in exp]
    ax.errorbar(F, [e["axial_um"] for e in exp], yerr=[e["axial_err_um"] for e in exp], fmt="o",
                color="C0", mfc="white", capsize=3, label="Mills et al. 2004, axial")
    ax.errorbar(F, [e["transverse_um"] for e in exp], yerr=[e["transverse_err_um"] for e in exp],
                fmt="s", color="C3", mfc="white", capsize=3, label="Mills et al. 2004, transverse")
    x = r["experiment"]
    ax.set_title("Optical tweezers stretch, %d vertices (mean error: axial %.1f%%, "
                 "transverse %.1f%%)" % (r["vertices"], 100 * x["mean_axial_rel_error"],
                                         100 * x["mean_transverse_rel_error"]), fontsize=9)
    ax.set_xlabel("force (pN)")
    ax.set_ylabel("diameter (um)")
    ax.legend(fontsize=8)
    path = os.path.join(args.out, "fig8.png")
    fig.savefig(path, dpi=150, bbox_inches="tight")
    print("wrote " + path + (" (every step a verified minimum)" if r["converged"] else
                             " (some steps did not converge: see r['steps'])"))


if __name__ == "__main__":
    main()
