#!/bin/bash
# PPP/INS on one simulated drive with the scene's NLOS receptions (and multipath, diffraction) on, as the
# scenario has them, and off (LOS only: a reflected-only signal is lost instead of received long); LiDAR off.
# Prints the ppp_ins RMSE E/N/U of both: how much of the error the NLOS code bias makes.
# usage: scripts/nlos_ablation.sh SCENARIO SEED [DURATION_S] [OUT_DIR]   (from the repo root, after the build)
set -euo pipefail
S=${1:?scenario}; N=${2:?seed}; T=${3:-300}; D=${4:-out/nlos_ablation}/${S}_s$N
B=build/bin/gilnav
mkdir -p "$D"
for v in nlos los; do
  extra=()
  [ $v = los ] && extra=(--set gnss.fresnel_reflection=false --set gnss.nlos_cn0_loss_db=40 --set gnss.multipath=false --set gnss.diffraction=false)
  $B sim --scenario "$S" --seed "$N" --set scenario.duration_s="$T" --set lidar.enabled=false "${extra[@]}" --out "$D/$v" > "$D/$v.sim.log" 2>&1
  $B replay --dataset "$D/$v" --mode ppp_ins --out "$D/ppp_ins_$v" > "$D/ppp_ins_$v.log" 2>&1
  sats=$(grep -o '[0-9.]* LOS, [0-9.]* NLOS' "$D/$v.sim.log" || true)
  rmse=$($B eval --truth "$D/$v/truth.csv" --est "$D/ppp_ins_$v/trajectory.csv" --skip 15 | grep -m1 RMSE | awk '{print $2" / "$3" / "$4}')
  echo "$S seed $N $v ($sats per epoch): ppp_ins RMSE E/N/U $rmse m"
done
