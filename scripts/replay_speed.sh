#!/usr/bin/env bash
# Speed and memory of `gilnav replay` on simulated drives (issue 9): partly_blocked (seed 1, LiDAR off)
# of 5 and 20 minutes, modes ppp_kinematic, ppp_ins and lc_ins, each run under /usr/bin/time -v (wall,
# user + sys CPU, peak RSS) with the resident set sampled every 0.2 s while it runs. Printed per run:
# the real-time factor (data duration / wall, and data duration / CPU, the steadier figure on a loaded
# machine), the peak RSS, and the RSS at a quarter, half, three quarters and the end of the run; then
# the peak RSS of the 20-minute run against the 5-minute one (a replay must stay flat in memory).
#
# lc_ins takes antenna position fixes. FIXES=ppp (default): the ppp_kinematic trajectory of the same
# dataset, run once more (untimed) with extrinsics.p_b_antenna_m=[0,0,0] so that it stays at the antenna
# (a GNSS-only mode moves its solution to the IMU point by the lever arm, and the IMU point taken as the
# antenna puts lc_ins 1.2 m low). FIXES=truth: 1 Hz fixes made from truth.csv (the IMU point) through the
# manifest's lever arm and attitude, with N(0, FIX_SIGMA_M) noise per axis (seeded).
#
# Usage: scripts/replay_speed.sh [DATASET_DIR ...]
#   no arguments: generate partly_blocked of DURATIONS seconds into $OUT/data (kept for the next call)
#   env: GILNAV=build/bin/gilnav  RUNS=1  OUT=out/replay_speed  DURATIONS="300 1200"  MODES="ppp_kinematic ppp_ins lc_ins"
#        FIXES=ppp|truth  FIX_SIGMA_M=0.1  SET="key=value ..." (extra --set for every timed run)
# Datasets and run outputs stay under $OUT (out/ is not committed); remove it when done.
set -euo pipefail
[ -n "${GILNAV:-}" ] && [ -e "$GILNAV" ] && GILNAV=$(realpath "$GILNAV")  # relative to the caller's directory
args=()
for a in "$@"; do args+=("$(realpath "$a")"); done
cd "$(dirname "$0")/.."

GILNAV=${GILNAV:-build/bin/gilnav}
RUNS=${RUNS:-1}
OUT=${OUT:-out/replay_speed}
DURATIONS=${DURATIONS:-300 1200}
MODES=${MODES:-ppp_kinematic ppp_ins lc_ins}
FIXES=${FIXES:-ppp}
FIX_SIGMA_M=${FIX_SIGMA_M:-0.1}
SET=${SET:-}
PY=/usr/bin/python3
TIME=/usr/bin/time

skip() { echo "replay_speed: skipped: $*"; exit 0; }
[ -x "$GILNAV" ] || skip "gilnav binary $GILNAV not found (build first, or set GILNAV=path/to/gilnav)"
[ -x "$TIME" ] || skip "$TIME (GNU time) not installed (Debian: apt-get install time)"
[ -x "$PY" ] || skip "$PY not found"
case "$FIXES" in ppp|truth) ;; *) echo "replay_speed: FIXES must be ppp or truth" >&2; exit 2 ;; esac

mkdir -p "$OUT/data" "$OUT/runs"
OUT=$(realpath "$OUT")
extra=()
for s in $SET; do extra+=(--set "$s"); done

datasets=()
if [ ${#args[@]} -gt 0 ]; then
  datasets=("${args[@]}")
else
  for d in $DURATIONS; do
    dir="$OUT/data/partly_blocked_${d}s"
    if [ ! -f "$dir/manifest.yaml" ]; then
      echo "== generating $dir"
      "$GILNAV" sim --scenario partly_blocked --seed 1 --set lidar.enabled=false --set scenario.duration_s="$d" --out "$dir" \
        > "$OUT/data/partly_blocked_${d}s.log" 2>&1 || { echo "gilnav sim failed:"; tail -5 "$OUT/data/partly_blocked_${d}s.log"; exit 1; }
    fi
    datasets+=("$dir")
  done
fi

# Antenna fixes from truth.csv (IMU point + attitude) through the manifest's lever arm.
truth_fixes() {  # dataset_dir out_csv
  "$PY" - "$1" "$2" "$FIX_SIGMA_M" <<'EOF'
import csv, math, re, sys
import numpy as np
d, out, sigma = sys.argv[1], sys.argv[2], float(sys.argv[3])
m = re.search(r"^\s*p_b_antenna_m:\s*\[([^\]]*)\]", open(d + "/manifest.yaml").read(), re.M)
lever = np.array([float(x) for x in m.group(1).split(",")])
rng = np.random.default_rng(1)
def R_e_n(lat, lon):  # NED -> ECEF
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-sl * co, -so, -cl * co], [-sl * so, co, -cl * so], [cl, 0.0, -sl]])
def R_n_b(r, p, y):  # heading-pitch-roll (z, y, x), as gilnav's R_n_b_from_euler
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx
rows = csv.DictReader(open(d + "/truth.csv"))
n = 0
with open(out, "w") as f:
    f.write("week,tow,x_ecef,y_ecef,z_ecef,sd_e,sd_n,sd_u,status,num_sats\n")
    for r in rows:
        tow = float(r["tow"])
        if abs(tow - round(tow)) > 1e-6:  # 1 Hz, on the whole seconds
            continue
        rad = math.radians
        R = R_e_n(rad(float(r["lat_deg"])), rad(float(r["lon_deg"]))) @ R_n_b(rad(float(r["roll_deg"])), rad(float(r["pitch_deg"])), rad(float(r["heading_deg"])))
        p = np.array([float(r["x_ecef"]), float(r["y_ecef"]), float(r["z_ecef"])]) + R @ lever + rng.normal(0.0, sigma, 3)
        f.write("%s,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,6,15\n" % (r["week"], tow, p[0], p[1], p[2], sigma, sigma, sigma))
        n += 1
print("  %d fixes from %s/truth.csv (lever %s m, sigma %.3f m)" % (n, d, lever.tolist(), sigma))
EOF
}

# One timed run: /usr/bin/time -v, the RSS of the gilnav process sampled every 0.2 s.
timed_run() {  # tag dataset mode [replay args...]
  local tag=$1 ds=$2 mode=$3
  shift 3
  local dir="$OUT/runs/$tag"
  rm -rf "$dir"
  mkdir -p "$dir"
  $TIME -v -o "$dir/time.txt" "$GILNAV" replay --dataset "$ds" --mode "$mode" --out "$dir/out" "$@" ${extra[@]+"${extra[@]}"} \
    > "$dir/log.txt" 2>&1 &
  local tpid=$! child="" t0
  t0=$(date +%s.%N)
  : > "$dir/rss.txt"
  while kill -0 "$tpid" 2>/dev/null; do
    [ -z "$child" ] && child=$(awk '{print $1}' "/proc/$tpid/task/$tpid/children" 2>/dev/null || true)
    if [ -n "$child" ]; then
      rss=$(awk '/^VmRSS/{print $2}' "/proc/$child/status" 2>/dev/null || true)
      [ -n "$rss" ] && echo "$(date +%s.%N) $rss" >> "$dir/rss.txt"
    fi
    sleep 0.2
  done
  if ! wait "$tpid"; then
    echo "gilnav replay ($mode on $ds) failed:"
    tail -5 "$dir/log.txt"
    exit 1
  fi
  echo "$t0" > "$dir/start.txt"
  echo "$ds" > "$dir/dataset.txt"
  echo "$mode" > "$dir/mode.txt"
}

echo "== gilnav replay speed: modes $MODES, $RUNS run(s) each"
echo "   machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
tags=()
for ds in "${datasets[@]}"; do
  [ -f "$ds/manifest.yaml" ] || { echo "replay_speed: $ds is not a gilnav sim dataset (no manifest.yaml)" >&2; exit 2; }
  name=$(basename "$ds")
  fixes=""
  if [[ " $MODES " == *" lc_ins "* ]]; then
    fixes="$OUT/runs/${name}_fixes_$FIXES.csv"
    if [ "$FIXES" = truth ]; then
      truth_fixes "$ds" "$fixes"
    else
      "$GILNAV" replay --dataset "$ds" --mode ppp_kinematic --set 'extrinsics.p_b_antenna_m=[0,0,0]' --out "$OUT/runs/${name}_fixes_ppp" \
        > "$OUT/runs/${name}_fixes_ppp.log" 2>&1 || { echo "ppp_kinematic for the fixes failed"; tail -5 "$OUT/runs/${name}_fixes_ppp.log"; exit 1; }
      cp "$OUT/runs/${name}_fixes_ppp/trajectory.csv" "$fixes"
      echo "  fixes: the antenna ppp_kinematic trajectory of $name ($(($(wc -l < "$fixes") - 1)) epochs)"
    fi
  fi
  for mode in $MODES; do
    for r in $(seq 1 "$RUNS"); do
      tag="${name}_${mode}_$r"
      if [ "$mode" = lc_ins ]; then timed_run "$tag" "$ds" "$mode" --set "input.position_fixes=$fixes"
      else timed_run "$tag" "$ds" "$mode"; fi
      tags+=("$tag")
      echo "   $tag done"
    done
  done
done

"$PY" - "$OUT/runs" "${tags[@]}" <<'EOF'
import json, os, statistics, sys
from collections import defaultdict

base, tags = sys.argv[1], sys.argv[2:]

def parse_time(path):
    v = {}
    for line in open(path):
        line = line.strip()
        if ": " not in line:
            continue
        k, x = line.rsplit(": ", 1)
        if k.startswith("Elapsed (wall clock) time"):
            v["wall"] = sum(float(p) * 60 ** i for i, p in enumerate(reversed(x.split(":"))))
        elif k == "User time (seconds)":
            v["user"] = float(x)
        elif k == "System time (seconds)":
            v["sys"] = float(x)
        elif k == "Maximum resident set size (kbytes)":
            v["rss_kb"] = int(x)
    return v

runs = []
for t in tags:
    d = os.path.join(base, t)
    tv = parse_time(os.path.join(d, "time.txt"))
    s = json.load(open(os.path.join(d, "out", "summary.json")))
    samples = [tuple(map(float, l.split())) for l in open(os.path.join(d, "rss.txt")) if l.strip()]
    t0 = float(open(os.path.join(d, "start.txt")).read())
    def rss_at(frac):  # MB at that share of the run's wall time (the last sample before it)
        if not samples:
            return float("nan")
        lim = t0 + frac * tv["wall"]
        before = [r for (ts, r) in samples if ts <= lim]
        return (before[-1] if before else samples[0][1]) / 1024.0
    runs.append(dict(ds=os.path.basename(open(os.path.join(d, "dataset.txt")).read().strip()),
                     mode=open(os.path.join(d, "mode.txt")).read().strip(), data=s["data_duration_s"],
                     wall=tv["wall"], cpu=tv["user"] + tv["sys"], rss=tv["rss_kb"] / 1024.0,
                     trace=[rss_at(f) for f in (0.25, 0.5, 0.75, 1.0)], solutions=s["solutions"],
                     solved=s["epochs_solved"], read=s["read_time_s"]))

groups = defaultdict(list)
for r in runs:
    groups[(r["ds"], r["mode"])].append(r)
print()
print("%-22s %-14s %7s %8s %8s %9s %9s %9s   %-27s %s" % ("dataset", "mode", "data", "wall", "CPU", "RTF wall", "RTF CPU",
      "peak RSS", "RSS at 25/50/75/100 % [MB]", "solutions"))
med = {}
for (ds, mode), rs in groups.items():
    wall = statistics.median(r["wall"] for r in rs)
    cpu = statistics.median(r["cpu"] for r in rs)
    rss = max(r["rss"] for r in rs)
    data = rs[0]["data"]
    med[(ds, mode)] = dict(rss=rss, data=data)
    tr = rs[-1]["trace"]
    print("%-22s %-14s %6.0fs %7.2fs %7.2fs %9.0f %9.0f %6.1f MB   %-27s %d" % (ds, mode, data, wall, cpu, data / wall, data / cpu, rss,
          " / ".join("%.1f" % x for x in tr), rs[-1]["solutions"]))
print()
durs = sorted({(k[0], v["data"]) for k, v in med.items()}, key=lambda x: x[1])
if len(durs) >= 2:
    short, long_ = durs[0][0], durs[-1][0]
    print("memory, %s against %s (peak RSS):" % (long_, short))
    for mode in sorted({k[1] for k in med}):
        a, b = med.get((short, mode)), med.get((long_, mode))
        if a and b:
            print("  %-14s %6.1f MB -> %6.1f MB (%+.1f MB for %.0f s more data)" % (mode, a["rss"], b["rss"], b["rss"] - a["rss"],
                  b["data"] - a["data"]))
load = float(open("/proc/loadavg").read().split()[0])
if load > os.cpu_count():
    print("note: load average %.1f on %d cores: other processes share the CPUs and the wall times are inflated;" % (load, os.cpu_count()))
    print("      the CPU real-time factor (data / (user + sys)) is the steadier figure")
EOF
