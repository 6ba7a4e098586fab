#!/usr/bin/env bash
# Speed of the whole ESBC PPP-kinematic G+E replay (2020-06-25, 2880 epochs, 33 MB RINEX): gilnav replay
# against RTKLIB rnx2rtkp (shipped rtklib_ppp.conf) on the same machine, 3 runs each under
# /usr/bin/time -v (wall time, user time, maximum resident set size).
#
#   gilnav, same inputs  : the uncompressed RINEX / SP3 / CLK copies rnx2rtkp reads
#   gilnav, shipped      : config/esbc_ppp_kinematic.yaml as is (CRINEX + gzip observations, gzip products)
#   RTKLIB               : rnx2rtkp -k rtklib_ppp.conf on the uncompressed copies (forward filter, whole file)
# Each run is also scored by `gilnav eval` (00:30-23:45) to show the runs are comparable.
#
# Usage: scripts/esbc_speed.sh            (GILNAV=build/bin/gilnav by default; RUNS=3)
set -euo pipefail
[ -n "${GILNAV:-}" ] && [ -e "$GILNAV" ] && GILNAV=$(realpath "$GILNAV")  # relative to the caller's directory
cd "$(dirname "$0")/.."

GILNAV=${GILNAV:-build/bin/gilnav}
RUNS=${RUNS:-3}
PY=/usr/bin/python3
TIME=/usr/bin/time
ESBC=../shared/data/esbc-2020-177
CONFIG=config/esbc_ppp_kinematic.yaml
TRUTH=3582104.7655,532590.1789,5232755.1393
OBS=ESBC00DNK_R_20201770000_01D_30S_MO.rnx
NAV=ESBC00DNK_R_20201770000_01D_MN.rnx
SP3A=GRG0MGXFIN_20201760000_01D_15M_ORB.SP3
SP3B=GRG0MGXFIN_20201770000_01D_15M_ORB.SP3
CLK=GRG0MGXFIN_20201770000_01D_30S_CLK.CLK

skip() { echo "esbc_speed: skipped: $*"; exit 0; }
[ -d "$ESBC" ] || skip "$ESBC not found (clone with ../shared beside the repository)"
for f in obs/$OBS.gz obs/ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz nav/$NAV.gz products/$SP3A.gz products/$SP3B.gz \
         products/$CLK.gz products/igs20_pasa_scoa_gps.atx products/ngs_abs.pcv products/P1C12011.DCB rtklib/rtklib_ppp.conf; do
  [ -f "$ESBC/$f" ] || skip "$ESBC/$f missing"
done
command -v rnx2rtkp >/dev/null || skip "rnx2rtkp (RTKLIB) not installed (Debian: apt-get install rtklib)"
[ -x "$TIME" ] || skip "$TIME (GNU time) not installed (Debian: apt-get install time)"
[ -x "$GILNAV" ] || skip "gilnav binary $GILNAV not found (build first, or set GILNAV=path/to/gilnav)"
[ -x "$PY" ] || skip "$PY not found"

W=$(mktemp -d "${TMPDIR:-/tmp}/esbc_speed.XXXXXX")
trap 'rm -rf "$W"' EXIT
mkdir -p "$W"/{obs,nav,products,rtklib,out,time}
zcat "$ESBC/obs/$OBS.gz" > "$W/obs/$OBS"
zcat "$ESBC/nav/$NAV.gz" > "$W/nav/$NAV"
for f in "$ESBC"/products/*.gz; do zcat "$f" > "$W/products/$(basename "$f" .gz)"; done
cp "$ESBC"/products/*.atx "$ESBC"/products/*.pcv "$ESBC"/products/*.DCB "$W/products/"
cp "$ESBC/rtklib/rtklib_ppp.conf" "$W/rtklib/"
P="$W/products"
same_inputs=(--set "input.obs=$W/obs/$OBS" --set "input.nav=[$W/nav/$NAV]" --set "input.sp3=[$P/$SP3A, $P/$SP3B]"
             --set "input.clk=[$P/$CLK]" --set "input.satellite_antex=$P/igs20_pasa_scoa_gps.atx"
             --set "input.receiver_antenna=$P/ngs_abs.pcv" --set "input.code_biases=[$P/P1C12011.DCB]")

echo "== ESBC 2020-06-25 PPP-kinematic G+E, whole day ($(stat -c %s "$W/obs/$OBS") bytes of RINEX), $RUNS runs each"
echo "   machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$RUNS"); do
  $TIME -v -o "$W/time/gilnav_same_$r.txt" "$GILNAV" replay --config "$CONFIG" --out "$W/out/gilnav_same" "${same_inputs[@]}" \
    > "$W/out/gilnav_same.log" 2>&1 || { echo "gilnav replay failed:"; tail -5 "$W/out/gilnav_same.log"; exit 1; }
  $TIME -v -o "$W/time/gilnav_shipped_$r.txt" "$GILNAV" replay --config "$CONFIG" --out "$W/out/gilnav_shipped" \
    > "$W/out/gilnav_shipped.log" 2>&1 || { echo "gilnav replay failed:"; tail -5 "$W/out/gilnav_shipped.log"; exit 1; }
  (cd "$W/rtklib" && $TIME -v -o "../time/rtklib_$r.txt" rnx2rtkp -k rtklib_ppp.conf -o ../out/rtklib.pos ../obs/$OBS ../nav/$NAV \
    ../products/$SP3A ../products/$SP3B ../products/$CLK > /dev/null 2>&1) || { echo "rnx2rtkp failed"; exit 1; }
  echo "   run $r done"
done
for who in gilnav_same gilnav_shipped; do
  "$GILNAV" eval --truth-xyz $TRUTH --est "$W/out/$who/trajectory.csv" --to 431100 --skip 1800 --json > "$W/out/$who.json"
done
"$GILNAV" eval --truth-xyz $TRUTH --est "$W/out/rtklib.pos" --to 431100 --skip 1800 --json > "$W/out/rtklib.json"

"$PY" - "$W" "$RUNS" <<'EOF'
import json, os, statistics, sys

w, runs = sys.argv[1], int(sys.argv[2])

def parse_time(path):
    wall = user = sysc = rss = None
    for line in open(path):
        line = line.strip()
        if line.startswith("Elapsed (wall clock) time"):
            v = line.rsplit(": ", 1)[1].split(":")  # h:mm:ss or m:ss(.ss)
            wall = sum(float(x) * 60 ** i for i, x in enumerate(reversed(v)))
        elif line.startswith("User time (seconds)"):
            user = float(line.rsplit(": ", 1)[1])
        elif line.startswith("System time (seconds)"):
            sysc = float(line.rsplit(": ", 1)[1])
        elif line.startswith("Maximum resident set size (kbytes)"):
            rss = int(line.rsplit(": ", 1)[1])
    return wall, user, sysc, rss

rows = [("gilnav_same", "gilnav replay, same plain inputs as RTKLIB"),
        ("gilnav_shipped", "gilnav replay, shipped config (CRINEX+gzip)"),
        ("rtklib", "RTKLIB rnx2rtkp 2.4.3 b34")]
print()
print("%-45s %-22s %8s %8s %8s %9s" % ("", "wall per run [s]", "median", "user", "sys", "max RSS"))
med = {}
for key, name in rows:
    t = [parse_time(os.path.join(w, "time", "%s_%d.txt" % (key, r))) for r in range(1, runs + 1)]
    walls = [x[0] for x in t]
    med[key] = statistics.median(walls)
    print("%-45s %-22s %7.2fs %7.2fs %7.2fs %6.1f MB" % (
        name, " ".join("%.2f" % x for x in walls), med[key], statistics.median(x[1] for x in t),
        statistics.median(x[2] for x in t), max(x[3] for x in t) / 1024.0))
print()
print("wall-time ratio RTKLIB / gilnav (median): same inputs %.2fx, shipped config %.2fx" % (
    med["rtklib"] / med["gilnav_same"], med["rtklib"] / med["gilnav_shipped"]))
load = float(open("/proc/loadavg").read().split()[0])
if load > os.cpu_count():
    print("note: load average %.1f on %d cores: other processes share the CPUs, wall times are inflated;" % (load, os.cpu_count()))
    print("      user + sys (CPU time of the process) is the steadier comparison then")
print()
print("accuracy of the same runs (00:30-23:45 GPST):  RMS E/N/U [m]   to H<0.2   to H<0.1")
for key, name in rows:
    j = json.load(open(os.path.join(w, "out", key + ".json")))
    c = lambda k: "never" if j.get(k) is None else "%.1f min" % (j[k] / 60.0)
    e = j["rmse_enu"]
    print("  %-44s %.3f / %.3f / %.3f  %9s  %9s" % (name, e[0], e[1], e[2], c("conv_h_0p2_s"), c("conv_h_0p1_s")))
EOF
