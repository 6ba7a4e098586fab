#!/usr/bin/env bash
# The main job on a fresh Debian machine: set up, build, and run the best thing gilnav does today.
# Today: simulate the `partly_blocked` urban scenario (GNSS RINEX + products, MEMS IMU, VLP-16 LiDAR,
# truth; about 1 GB, 20 s), replay it with the best mode the project has (GNSS-only PPP-kinematic
# until the INS/LiDAR filter lands) and print the `gilnav eval` table against the simulated truth. Then,
# where ../shared/data and RTKLIB are present, the RTKLIB PPP baseline of the ESBC station and
# gilnav's own PPP on the same real files, side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
GILNAV=build/bin/gilnav
OUT=out/demo
MODE=${GILNAV_DEMO_MODE:-ppp_kinematic}
mkdir -p "$OUT"

echo
echo "== gilnav sim: partly_blocked (suburban streets, about 13 satellites of G+E+C, frequent blockages)"
$GILNAV sim --scenario partly_blocked --seed 1 --out "$OUT/partly_blocked"
echo
echo "== gilnav replay --mode $MODE on the simulated dataset, scored against its truth"
$GILNAV replay --dataset "$OUT/partly_blocked" --mode "$MODE" --out "$OUT/partly_blocked_$MODE"
$GILNAV eval --truth "$OUT/partly_blocked/truth.csv" --est "$OUT/partly_blocked_$MODE/trajectory.csv" \
  --errors-out "$OUT/partly_blocked_${MODE}_errors.csv"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 scripts/plot_errors.py --gilnav "$GILNAV" --truth "$OUT/partly_blocked/truth.csv" \
    --est "$OUT/partly_blocked_$MODE/trajectory.csv" --label "gilnav $MODE" --out "$OUT/partly_blocked_$MODE.png"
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
echo
echo "demo outputs in $OUT/"
