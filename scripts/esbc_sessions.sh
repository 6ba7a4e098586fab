#!/usr/bin/env bash
# Sessions benchmark on the ESBC station day (2020-06-25, GPS week 2111): PPP-kinematic G+E restarted
# every 2 h (12 sessions starting 00 02 ... 22 h GPST, the last one ending at 23:45 where the SP3 ends),
# gilnav against RTKLIB (rnx2rtkp with the shipped rtklib_ppp.conf), both scored by `gilnav eval`.
#
# Per session: time to H < 0.2 m and H < 0.1 m (first epoch after which the horizontal error stays below
# the threshold until the session end, counted from the session start) and the RMS E/N/U over the last
# 30 min; then medians, maxima and the last-30-min RMS over all sessions (pooled; also the plain mean of
# the per-session RMS), i.e. the figures of
# ../shared/data/esbc-2020-177/rtklib/sessions_summary.txt. Session span: [start, start + 2 h - 30 s]
# (the next session owns its first epoch), the last one [22:00, 23:45].
#
# Usage (from anywhere; runs in the repository root):
#   scripts/esbc_sessions.sh                 # GILNAV=build/bin/gilnav by default
#   GILNAV=build-sess/bin/gilnav scripts/esbc_sessions.sh
#   KEEP=1 scripts/esbc_sessions.sh          # keep the work directory (trajectories, .pos, eval JSON)
# Extra `gilnav replay --set` overrides for every gilnav session: GILNAV_SETS="ppp.code_sigma_m=0.5 ..."
set -euo pipefail
[ -n "${GILNAV:-}" ] && [ -e "$GILNAV" ] && GILNAV=$(realpath "$GILNAV")  # relative to the caller's directory
cd "$(dirname "$0")/.."

GILNAV=${GILNAV:-build/bin/gilnav}
PY=/usr/bin/python3
ESBC=../shared/data/esbc-2020-177
CONFIG=config/esbc_ppp_kinematic.yaml
TRUTH=3582104.7655,532590.1789,5232755.1393
WEEK=2111
DAY_TOW=345600     # 2020-06-25 00:00:00 GPST
LAST_END=431100    # 23:45:00 GPST, end of the SP3 (no next-day orbit)
SESSION_S=7200
INTERVAL_S=30

skip() { echo "esbc_sessions: skipped: $*"; exit 0; }
[ -d "$ESBC" ] || skip "$ESBC not found (clone with ../shared beside the repository)"
for f in obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz obs/ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz \
         nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz products/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz \
         products/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz products/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz \
         products/igs20_pasa_scoa_gps.atx products/ngs_abs.pcv products/P1C12011.DCB rtklib/rtklib_ppp.conf; do
  [ -f "$ESBC/$f" ] || skip "$ESBC/$f missing"
done
command -v rnx2rtkp >/dev/null || skip "rnx2rtkp (RTKLIB) not installed (Debian: apt-get install rtklib)"
[ -x "$GILNAV" ] || skip "gilnav binary $GILNAV not found (build first, or set GILNAV=path/to/gilnav)"
[ -x "$PY" ] || skip "$PY not found"

W=$(mktemp -d "${TMPDIR:-/tmp}/esbc_sessions.XXXXXX")
if [ "${KEEP:-0}" = 1 ]; then
  echo "work directory kept: $W"
else
  trap 'rm -rf "$W"' EXIT
fi
mkdir -p "$W"/{obs,nav,products,rtklib,gilnav,rtk,json}

# RTKLIB needs uncompressed inputs; the configuration names ../products/... relative to its folder.
zcat "$ESBC/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz" > "$W/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx"
zcat "$ESBC/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz" > "$W/nav/ESBC00DNK_R_20201770000_01D_MN.rnx"
for f in "$ESBC"/products/*.gz; do zcat "$f" > "$W/products/$(basename "$f" .gz)"; done
cp "$ESBC"/products/*.atx "$ESBC"/products/*.pcv "$ESBC"/products/*.DCB "$W/products/"
cp "$ESBC/rtklib/rtklib_ppp.conf" "$W/rtklib/"

# hh:mm:ss of a time of week inside the day
hms() { local s=$(($1 - DAY_TOW)); printf '%02d:%02d:%02d' $((s / 3600)) $((s % 3600 / 60)) $((s % 60)); }

sets=()
for s in ${GILNAV_SETS:-}; do sets+=(--set "$s"); done

echo "== ESBC 2020-06-25 PPP-kinematic G+E, 12 sessions of 2 h (gilnav: $GILNAV, RTKLIB: $(command -v rnx2rtkp))"
t0=$(date +%s.%N)
for k in $(seq 0 11); do
  start=$((DAY_TOW + k * SESSION_S))
  end=$((start + SESSION_S - INTERVAL_S))      # inclusive: the next session's first epoch is not ours
  [ "$end" -gt "$LAST_END" ] && end=$LAST_END
  skip_s=$((end + INTERVAL_S - start - 1800))  # score the RMS over the last 30 min of the session
  [ "$k" -eq 11 ] && skip_s=$((end - start - 1800))
  tag=$(printf 's%02d' $((k * 2)))

  # gilnav: the shipped configuration, restricted to the session span
  if ! "$GILNAV" replay --config "$CONFIG" --out "$W/gilnav/$tag" \
      --set run.start_week=$WEEK --set run.start_tow=$start --set run.end_week=$WEEK --set run.end_tow=$end \
      --set output.trajectory_formats=[] "${sets[@]}" > "$W/gilnav/$tag.log" 2>&1; then
    echo "  $tag: gilnav replay failed (see below)"; tail -5 "$W/gilnav/$tag.log"
  fi
  "$GILNAV" eval --truth-xyz $TRUTH --est "$W/gilnav/$tag/trajectory.csv" --from $start --to $end --skip $skip_s --json \
    > "$W/json/gilnav_$tag.json" 2> "$W/json/gilnav_$tag.err" || true

  # RTKLIB: the same span (rnx2rtkp -ts/-te are GPST, inclusive)
  (cd "$W/rtklib" && rnx2rtkp -k rtklib_ppp.conf -ts 2020/06/25 "$(hms $start)" -te 2020/06/25 "$(hms $end)" \
    -o "../rtk/$tag.pos" ../obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx ../nav/ESBC00DNK_R_20201770000_01D_MN.rnx \
    ../products/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3 ../products/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3 \
    ../products/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK > /dev/null 2>&1) || echo "  $tag: rnx2rtkp failed"
  "$GILNAV" eval --truth-xyz $TRUTH --est "$W/rtk/$tag.pos" --from $start --to $end --skip $skip_s --json \
    > "$W/json/rtklib_$tag.json" 2> "$W/json/rtklib_$tag.err" || true
  printf '  session %s  %s .. %s GPST (TOW %d .. %d) done\n' "$tag" "$(hms $start)" "$(hms $end)" $start $end
done
t1=$(date +%s.%N)

"$PY" - "$W/json" "$t0" "$t1" <<'EOF'
import json, os, statistics, sys

jdir, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
tags = ["s%02d" % (2 * k) for k in range(12)]

def load(who, tag):
    p = os.path.join(jdir, "%s_%s.json" % (who, tag))
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError):
        err = p[:-5] + ".err"
        msg = open(err).read().strip().splitlines() if os.path.exists(err) else []
        sys.stderr.write("  %s %s: no evaluation (%s)\n" % (who, tag, msg[-1] if msg else "no output"))
        return None

res = {w: [load(w, t) for t in tags] for w in ("gilnav", "rtklib")}

def conv(j, key):  # minutes, None = never (or no result)
    if j is None or j.get(key) is None:
        return None
    return j[key] / 60.0

def fmt(v):
    return "  never" if v is None else "%7.1f" % v

def summary(vals):
    got = [v for v in vals if v is not None]
    never = len(vals) - len(got)
    if never:  # a session that never converges counts as longer than any other (median over all 12)
        inf = float("inf")
        allv = sorted(v if v is not None else inf for v in vals)
        med = statistics.median(allv)
        return (None if med == inf else med), None, never
    return statistics.median(got), max(got), 0

keys = [("conv_h_0p2_s", "H<0.2"), ("conv_h_0p1_s", "H<0.1")]
print()
print("Time to H below the threshold, staying below until the session end [min] (sessions restart every 2 h)")
print("%-8s | %8s %8s | %8s %8s" % ("start", "gilnav", "", "RTKLIB", ""))
print("%-8s | %8s %8s | %8s %8s" % ("[GPST]", "H<0.2", "H<0.1", "H<0.2", "H<0.1"))
print("-" * 46)
for i, t in enumerate(tags):
    g, r = res["gilnav"][i], res["rtklib"][i]
    print("%-8s | %8s %8s | %8s %8s" % ("%s:00" % t[1:], fmt(conv(g, keys[0][0])), fmt(conv(g, keys[1][0])),
                                         fmt(conv(r, keys[0][0])), fmt(conv(r, keys[1][0]))))
print("-" * 46)
rows = {}
for who in ("gilnav", "rtklib"):
    rows[who] = [summary([conv(j, k) for j in res[who]]) for k, _ in keys]
for label, idx in (("median", 0), ("max", 1)):
    cells = []
    for who in ("gilnav", "rtklib"):
        for s in rows[who]:
            cells.append(fmt(s[idx]))
    print("%-8s | %8s %8s | %8s %8s" % (label, *cells))
cells = ["%7d" % s[2] for who in ("gilnav", "rtklib") for s in rows[who]]
print("%-8s | %8s %8s | %8s %8s" % ("never", *cells))
print()
print("RMS E / N / U over the last 30 min of each session [m]: pooled over the sessions' epochs (the figure of")
print("sessions_summary.txt, which reproduces it) and the plain mean of the per-session RMS")
for who, name in (("gilnav", "gilnav"), ("rtklib", "RTKLIB")):
    ok = [j for j in res[who] if j is not None]
    if not ok:
        print("  %-7s no results" % name)
        continue
    n = sum(j["epochs"] for j in ok)
    pooled = [(sum(j["epochs"] * j["rmse_enu"][c] ** 2 for j in ok) / n) ** 0.5 for c in range(3)]
    m = [sum(j["rmse_enu"][c] for j in ok) / len(ok) for c in range(3)]
    worst = max(ok, key=lambda j: j["rms_2d"])
    print("  %-7s pooled %.3f / %.3f / %.3f   mean %.3f / %.3f / %.3f   (%d sessions; worst session 2D RMS %.3f m)" % (
        name, pooled[0], pooled[1], pooled[2], m[0], m[1], m[2], len(ok), worst["rms_2d"]))
print()
print("(RTKLIB's published figures, rtklib/sessions_summary.txt: H<0.2 median 3.2 max 13.0, H<0.1 median 18.0 max 38.0 min,")
print(" last-30-min RMS 0.023 / 0.015 / 0.032 m)")
print("wall time for the 24 runs and their evaluations: %.1f s" % (t1 - t0))
EOF
