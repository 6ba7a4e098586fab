#!/usr/bin/python3
"""Plots of a `gilnav bench` folder: per dataset the trajectories over the truth and the errors over time.

  /usr/bin/python3 scripts/plot_bench.py OUT

Reads OUT/bench.json (the merged table) and, per row that succeeded, the files its job wrote:
runs/<dataset>/truth_enu.csv, runs/<dataset>/<mode>/track_enu.csv (ENU about the truth's first point,
decimated to 10 Hz) and runs/<dataset>/<mode>/errors.csv (the per-epoch ENU errors of the scoring,
`gilnav eval --errors-out`). Writes OUT/<dataset>_trajectories.png (EN plane) and OUT/<dataset>_errors.png
(2D and U error over time). Needs Debian's python3-matplotlib (for /usr/bin/python3); exit status 2
when it is missing.
"""
import csv
import json
import os
import sys


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def seconds(r):
    return int(r["week"]) * 604800.0 + float(r["tow"])


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_bench.py OUT (a gilnav bench output folder)")
    out = sys.argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write("plot_bench.py: matplotlib missing: install python3-matplotlib and run with /usr/bin/python3\n")
        sys.exit(2)
    with open(os.path.join(out, "bench.json")) as f:
        table = json.load(f)
    datasets = []
    for r in table["rows"]:
        if r["dataset"] not in datasets:
            datasets.append(r["dataset"])
    written = 0
    for ds in datasets:
        rows = [r for r in table["rows"] if r["dataset"] == ds and r["status"] == "ok"]
        truth_path = os.path.join(out, "runs", ds, "truth_enu.csv")
        if not rows or not os.path.exists(truth_path):
            continue
        truth = read_csv(truth_path)
        t0 = seconds(truth[0])

        fig, ax = plt.subplots(figsize=(8, 7))
        ax.plot([float(r["e"]) for r in truth], [float(r["n"]) for r in truth], "k-", lw=2.5, alpha=0.35, label="truth")
        for r in rows:
            track = read_csv(os.path.join(out, r["run_dir"], "track_enu.csv"))
            ax.plot([float(x["e"]) for x in track], [float(x["n"]) for x in track], "-", lw=1.0, label=r["mode"])
        ax.set_xlabel("East [m]")
        ax.set_ylabel("North [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend()
        ax.set_title("%s: trajectories (ENU about the truth's start)" % ds)
        fig.tight_layout()
        fig.savefig(os.path.join(out, ds + "_trajectories.png"), dpi=110)
        plt.close(fig)

        fig, (a2, au) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        for r in rows:
            err = read_csv(os.path.join(out, r["run_dir"], "errors.csv"))
            t = [(seconds(x) - t0) / 60.0 for x in err]
            a2.plot(t, [float(x["h"]) for x in err], lw=0.8, label="%s (mean %.2f m)" % (r["mode"], r["metrics"]["mean_2d_m"]))
            au.plot(t, [float(x["u"]) for x in err], lw=0.8, label=r["mode"])
        a2.set_ylabel("2D error [m]")
        au.set_ylabel("U error [m]")
        au.set_xlabel("time since the truth's start [min]")
        for a in (a2, au):
            a.grid(True, alpha=0.3)
            a.legend(fontsize=8)
        a2.set_title("%s: errors against the truth" % ds)
        fig.tight_layout()
        fig.savefig(os.path.join(out, ds + "_errors.png"), dpi=110)
        plt.close(fig)
        written += 2
    print("plot_bench.py: %d PNGs in %s" % (written, out))


if __name__ == "__main__":
    main()
