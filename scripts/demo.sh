#!/usr/bin/env bash
# The main job on a fresh Debian machine: set up, build, and run the best thing gilnav does today.
# Today: simulate the `partly_blocked` urban scenario (GNSS RINEX + products, MEMS IMU, truth; the
# LiDAR is switched off until the LiDAR filter lands), replay it with tightly coupled PPP/INS (the
# best mode the project has) and with GNSS-only PPP-kinematic, and print the `gilnav eval` tables
# against the simulated truth. Then, where ../shared/data and RTKLIB are present, the RTKLIB PPP
# baseline of the ESBC station and gilnav's own PPP on the same real files, side by side, and the
# loosely coupled INS on the real car drive with five 30 s GNSS outages.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
GILNAV=build/bin/gilnav
OUT=out/demo
MODE=${GILNAV_DEMO_MODE:-ppp_ins}
mkdir -p "$OUT"

echo
echo "== gilnav sim: partly_blocked (suburban streets, about 13 satellites of G+E+C, frequent blockages)"
$GILNAV sim --scenario partly_blocked --seed 1 --set lidar.enabled=false --out "$OUT/partly_blocked"
PLOT=()
for m in "$MODE" ppp_kinematic; do
  echo
  echo "== gilnav replay --mode $m on the simulated dataset, scored against its truth (first 30 s: alignment)"
  $GILNAV replay --dataset "$OUT/partly_blocked" --mode "$m" --out "$OUT/partly_blocked_$m"
  $GILNAV eval --truth "$OUT/partly_blocked/truth.csv" --est "$OUT/partly_blocked_$m/trajectory.csv" --skip 30 \
    --errors-out "$OUT/partly_blocked_${m}_errors.csv"
  PLOT+=(--est "$OUT/partly_blocked_$m/trajectory.csv" --label "gilnav $m")
done
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 scripts/plot_errors.py --gilnav "$GILNAV" --truth "$OUT/partly_blocked/truth.csv" "${PLOT[@]}" \
    --out "$OUT/partly_blocked.png"
fi

ESBC=../shared/data/esbc-2020-177
if [ -d "$ESBC" ] && command -v rnx2rtkp >/dev/null; then
  echo
  echo "== RTKLIB PPP-kinematic G+E on ESBC (2020-06-25), scored 00:30-23:45 by gilnav eval"
  W="$OUT/esbc"
  mkdir -p "$W"/{obs,nav,products,rtklib}
  zcat "$ESBC/obs/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz" > "$W/obs/o.rnx"
  zcat "$ESBC/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz" > "$W/nav/n.rnx"
  for f in "$ESBC"/products/*.gz; do zcat "$f" > "$W/products/$(basename "$f" .gz)"; done
  cp "$ESBC"/products/*.atx "$ESBC"/products/*.pcv "$ESBC"/products/*.DCB "$W/products/"
  cp "$ESBC/rtklib/rtklib_ppp.conf" "$W/rtklib/"
  (cd "$W/rtklib" && rnx2rtkp -k rtklib_ppp.conf -o ../rtklib_ppp_kin.pos ../obs/o.rnx ../nav/n.rnx \
    ../products/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3 ../products/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3 \
    ../products/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK 2>/dev/null)
  $GILNAV eval --truth-xyz 3582104.7655,532590.1789,5232755.1393 --est "$W/rtklib_ppp_kin.pos" --to 431100 --skip 1800
  rm -rf "$W"/{obs,nav,products}
  echo
  echo "== gilnav PPP-kinematic G+E on the same data (reads the Hatanaka-compressed RINEX directly)"
  $GILNAV replay --config config/esbc_ppp_kinematic.yaml --out "$OUT/esbc_ppp_kinematic"
  $GILNAV eval --truth-xyz 3582104.7655,532590.1789,5232755.1393 --est "$OUT/esbc_ppp_kinematic/trajectory.csv" --to 431100 --skip 1800
  if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
    /usr/bin/python3 scripts/plot_errors.py --gilnav "$GILNAV" --truth-xyz 3582104.7655,532590.1789,5232755.1393 \
      --est "$W/rtklib_ppp_kin.pos" --label RTKLIB --est "$OUT/esbc_ppp_kinematic/trajectory.csv" --label gilnav \
      --out "$OUT/esbc_ppp_kinematic.png" -- --to 431100
  fi
fi
DRIVE=../shared/data/rtklibexplorer-gnss-imu/drive_0708/gnss_1934_sf.pos
if [ -f "$DRIVE" ]; then
  echo
  echo "== loosely coupled INS on the real car drive (rtklibexplorer), five 30 s GNSS outages, against its RTK solution"
  W=(--outage 243380:243410 --outage 243470:243500 --outage 243560:243590 --outage 243650:243680 --outage 243740:243770)
  $GILNAV replay --config config/rtklibexplorer_lc_ins.yaml "${W[@]}" --out "$OUT/drive_lc_outages"
  $GILNAV eval --truth "$DRIVE" --est "$OUT/drive_lc_outages/trajectory.csv" --tolerance 0.01 "${W[@]}"
fi
echo
echo "demo outputs in $OUT/"
