#!/usr/bin/env bash
# The real-time loop at several speed-ups on one dataset: per run the latency p50/p99/max per sensor,
# deadline misses, dropped and late measurements, and the largest speed-up with nothing dropped or late.
#   scripts/rt_speed_sweep.sh DATASET MODE "1 2 5 10" [OUT] [-- extra gilnav rt options]
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 DATASET MODE \"X1 X2 ...\" [OUT] [-- gilnav rt options]" >&2
  exit 2
fi
ds=$1 mode=$2 speeds=$3
out=${4:-out/rt_sweep}
shift $(( $# >= 4 ? 4 : 3 ))
[ "${1:-}" = "--" ] && shift
here=$(cd "$(dirname "$0")/.." && pwd)
bin="$here/build/bin/gilnav"
mkdir -p "$out"
for x in $speeds; do
  "$bin" rt --dataset "$ds" --mode "$mode" --speed "$x" --out "$out/${mode}_x$x" "$@" > "$out/${mode}_x$x.log" 2>&1 || {
    echo "rt at ${x}x failed: see $out/${mode}_x$x.log" >&2
    exit 1
  }
done
python3 - "$out" "$mode" $speeds <<'PY'
import json, sys
out, mode, speeds = sys.argv[1], sys.argv[2], sys.argv[3:]
best = None
print(f"| speed | sensor | fed | dropped | late | deadline misses (deadline ms) | latency p50 / p99 / max ms |")
print("|---|---|---|---|---|---|---|")
for x in speeds:
    s = json.load(open(f"{out}/{mode}_x{x}/summary.json"))
    clean = True
    for name, q in sorted(s["realtime"]["sensors"].items()):
        l = q["latency_ms"]
        print(f"| {x} | {name} | {q['fed']} | {q['dropped']} | {q['late']} | {q['deadline_misses']} ({q['deadline_ms']:g}) | "
              f"{l['p50']:.2f} / {l['p99']:.2f} / {l['max']:.2f} |")
        clean = clean and q["dropped"] == 0 and q["late"] == 0
    if clean and (best is None or float(x) > best):
        best = float(x)
print(f"\nlargest speed-up with nothing dropped or late: {best if best is not None else 'none'} (mode {mode})")
PY
