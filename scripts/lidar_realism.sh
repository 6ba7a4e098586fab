#!/usr/bin/env bash
# LiDAR realism of the simulated scenarios (issue 10) against the real UrbanNav TST HDL-32E scan
# (../shared/data/urbannav-tst-2021-05-17/lidar/urbannav_hdl32e_single_scan_2.pcd): for each scenario and
# seed, `gilnav lidarstats` simulates scans in memory (nothing is written to disk; DURATION s, one scan
# every EVERY s from EVERY s on) with the scenario's own LiDAR model (hk_canyon: HDL-32E, like the real
# scan; the others VLP-16), and the same C++ code (include/gilnav/sim/lidar_realism.hpp) computes on
# every scan and on the real one:
#   ground share: the densest 0.3 m height band of the points within 15 m horizontally, over all points;
#   range p50 / p90 [m] of all points; points per scan.
# Per scenario x seed the means over the sampled scans (ground share min-max beside), then hk_canyon's
# mean over the seeds beside the real scan, with the ratio.
#
# Usage (from anywhere; runs in the repository root):
#   scripts/lidar_realism.sh                       # GILNAV=build/bin/gilnav, seeds 1-5, 60 s, every 6 s
#   SEEDS="1 2 3" DURATION=30 scripts/lidar_realism.sh
#   scripts/lidar_realism.sh --set scene.street_life=false    # extra arguments go to every lidarstats run
# Environment: GILNAV, SEEDS, DURATION (s, default 60), EVERY (s, default 6), SCENARIOS (default
#   "partly_blocked difficult hk_canyon tunnel"), DATA (default ../shared/data/urbannav-tst-2021-05-17),
#   OUT (JSON of every run, default out/lidar_realism).
set -euo pipefail
[ -n "${GILNAV:-}" ] && [ -e "$GILNAV" ] && GILNAV=$(realpath "$GILNAV")
[ -n "${OUT:-}" ] && OUT=$(realpath -m "$OUT")
[ -n "${DATA:-}" ] && [ -e "$DATA" ] && DATA=$(realpath "$DATA")
cd "$(dirname "$0")/.."

GILNAV=${GILNAV:-build/bin/gilnav}
SEEDS=${SEEDS:-1 2 3 4 5}
DURATION=${DURATION:-60}
EVERY=${EVERY:-6}
SCENARIOS=${SCENARIOS:-partly_blocked difficult hk_canyon tunnel}
DATA=${DATA:-../shared/data/urbannav-tst-2021-05-17}
OUT=${OUT:-out/lidar_realism}
REAL=$DATA/lidar/urbannav_hdl32e_single_scan_2.pcd
PY=$(command -v python3 || true)
[ -x "$GILNAV" ] || { echo "lidar_realism: $GILNAV not found (build first, or set GILNAV=...)" >&2; exit 1; }
[ -n "$PY" ] || { echo "lidar_realism: python3 is needed for the table" >&2; exit 1; }
mkdir -p "$OUT"
rm -f "$OUT"/*.json

if [ -f "$REAL" ]; then
  "$GILNAV" lidarstats --pcd "$REAL" --json > "$OUT/real.json"
else
  echo "lidar_realism: real scan skipped: $REAL not found (../shared/data beside the repository)"
fi
for sc in $SCENARIOS; do
  for seed in $SEEDS; do
    "$GILNAV" lidarstats --scenario "$sc" --seed "$seed" --set scenario.duration_s="$DURATION" \
      --from-s "$EVERY" --every-s "$EVERY" "$@" --json > "$OUT/${sc}_seed$seed.json"
  done
done

"$PY" - "$OUT" "$SCENARIOS" "$SEEDS" "$DURATION" "$EVERY" <<'EOF'
import json, os, sys
out, scenarios, seeds, duration, every = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4], sys.argv[5]
def load(name):
    p = os.path.join(out, name)
    return json.load(open(p)) if os.path.exists(p) else None
print("LiDAR realism: ground = densest 0.3 m height band within 15 m (share of all points); means over the"
      " scans sampled every %s s of %s s" % (every, duration))
print("%-15s %5s %-8s %6s %10s %13s %8s %8s %11s" % ("scenario", "seed", "model", "scans", "points", "ground %",
                                                  "(min-max)", "p50 [m]", "p90 [m]"))
means = {}
for sc in scenarios:
    rows = []
    for seed in seeds:
        j = load("%s_seed%s.json" % (sc, seed))
        if j is None:
            continue
        model = j["source"].split()[-1]
        rows.append(j)
        print("%-15s %5s %-8s %6d %10.0f %13.1f %8s %8.1f %11.1f" % (
            sc, seed, model, j["scans"], j["points_mean"], 100 * j["ground_share_mean"],
            "%.0f-%.0f" % (100 * j["ground_share_min"], 100 * j["ground_share_max"]), j["range_p50_mean_m"],
            j["range_p90_mean_m"]))
    if rows:
        n = len(rows)
        means[sc] = {k: sum(r[k] for r in rows) / n for k in ("points_mean", "ground_share_mean", "range_p50_mean_m", "range_p90_mean_m")}
        m = means[sc]
        print("%-15s %5s %-8s %6s %10.0f %13.1f %8s %8.1f %11.1f" % (sc, "mean", "", "", m["points_mean"],
              100 * m["ground_share_mean"], "", m["range_p50_mean_m"], m["range_p90_mean_m"]))
real = load("real.json")
if real is not None and "hk_canyon" in means:
    m = means["hk_canyon"]
    print()
    print("hk_canyon (HDL-32E, mean of seeds %s) vs the real UrbanNav TST HDL-32E scan" % " ".join(seeds))
    print("%-22s %10s %10s %8s" % ("figure", "real", "simulated", "ratio"))
    for label, k_real, k_sim, scale in (("points per scan", "points_mean", "points_mean", 1),
                                        ("ground share [%]", "ground_share_mean", "ground_share_mean", 100),
                                        ("range p50 [m]", "range_p50_mean_m", "range_p50_mean_m", 1),
                                        ("range p90 [m]", "range_p90_mean_m", "range_p90_mean_m", 1)):
        r, s = real[k_real] * scale, m[k_sim] * scale
        print("%-22s %10.1f %10.1f %8.2f" % (label, r, s, s / r if r else float("nan")))
EOF
