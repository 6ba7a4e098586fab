#!/usr/bin/python3
"""ENU error and horizontal-error plots of one or more estimates against a truth, as PNG.

The association and the ENU errors come from `gilnav eval --errors-out` (one implementation of the
scoring), so the plot shows exactly what the table measured.

  /usr/bin/python3 scripts/plot_errors.py --truth truth.csv --est a.csv --est b.pos --out errors.png
  /usr/bin/python3 scripts/plot_errors.py --truth-xyz X,Y,Z --est out.pos --out esbc.png -- --to 431100

Arguments after `--` are passed to `gilnav eval` unchanged (--from, --to, --skip, --tolerance, ...).
Needs Debian's python3-matplotlib (for /usr/bin/python3).
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--truth", help="truth trajectory file")
    g.add_argument("--truth-xyz", help="static truth X,Y,Z (ECEF, m)")
    ap.add_argument("--est", action="append", required=True, help="estimate file (repeatable)")
    ap.add_argument("--label", action="append", help="legend label per --est")
    ap.add_argument("--out", required=True, help="output PNG")
    ap.add_argument("--gilnav", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "gilnav"))
    a = ap.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("plot_errors.py: matplotlib missing: install python3-matplotlib and run with /usr/bin/python3")

    labels = a.label or [os.path.basename(e) for e in a.est]
    if len(labels) != len(a.est):
        sys.exit("plot_errors.py: give one --label per --est")
    series = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, est in enumerate(a.est):
            err = os.path.join(tmp, "e%d.csv" % i)
            cmd = [a.gilnav, "eval", "--est", est, "--errors-out", err, "--json"] + extra
            cmd += ["--truth", a.truth] if a.truth else ["--truth-xyz", a.truth_xyz]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit("plot_errors.py: gilnav eval failed for %s:\n%s" % (est, r.stderr.strip()))
            with open(err) as f:
                rows = list(csv.DictReader(f))
            if not rows:
                sys.exit("plot_errors.py: no associated epochs for %s" % est)
            t0 = float(rows[0]["tow"]) + 604800.0 * int(rows[0]["week"])
            t = [(float(r["tow"]) + 604800.0 * int(r["week"]) - t0) / 60.0 for r in rows]
            vals = [[float(r[k]) for r in rows] for k in ("e", "n", "u", "h")]
            # Break the lines across gaps (an outage is not drawn as a straight segment).
            steps = sorted(b - a for a, b in zip(t, t[1:])) or [1.0]
            gap = 1.5 * steps[len(steps) // 2]
            tt, vv = [], [[] for _ in vals]
            for j, tj in enumerate(t):
                if j and tj - t[j - 1] > gap:
                    tt.append(float("nan"))
                    for v in vv:
                        v.append(float("nan"))
                tt.append(tj)
                for v, src in zip(vv, vals):
                    v.append(src[j])
            series.append((labels[i], tt, vv))

    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for name, t, (e, n, u, h) in series:
        for ax, v in zip(axes, (e, n, u, h)):
            ax.plot(t, v, lw=0.8, label=name)
    for ax, name in zip(axes, ("East [m]", "North [m]", "Up [m]", "Horizontal [m]")):
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[3].set_yscale("log")
    axes[3].set_xlabel("minutes since the first epoch")
    axes[0].legend(loc="upper right")
    axes[0].set_title("errors relative to " + (a.truth or ("point " + a.truth_xyz)))
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("plot_errors.py: wrote", a.out)


if __name__ == "__main__":
    main()
