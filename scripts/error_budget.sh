#!/usr/bin/env bash
# The landing error budget (issue 18): landings with one error source taken away at a time, on
# drawn airframes calibrated then flown, calm and in 5 m/s wind with 1.5 m/s gusts. Prints the
# pooled 2σ touch-down ellipse of each configuration (scripts/pool_landings.py).
#   scripts/error_budget.sh [ROOST] [OUT] [AIRFRAMES] [SORTIES]
# Defaults: build/roost, out/budget, airframes 351-358 (seed = airframe), 8 sorties each: 64
# landings a configuration, about 12 min on 2 cores plus each airframe's calibration (65 s, once,
# cached in OUT/airframes). Run from the repository (schedules/, config/).
set -euo pipefail
roost=$(realpath "${1:-build/roost}")
out=${2:-out/budget}
airframes=${3:-"351 352 353 354 355 356 357 358"}
sorties=${4:-8}
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$out"
# Two profiles of the budget's own: the default profile without its imaging errors, and
# without its stamp errors (then the stack's calibrated offset is set to 0 as well).
cat > "$out/imaging_off.yaml" <<'YAML'
camera: {noise_dn: 0.0, exposure_ns: 2.0e6, gain_walk_sigma: 0.0, gain_tau_s: 5.0, blur_samples: 1,
         blur_px_per_sample: 0.5, stamp_errors: true, lens_psf_sigma_px: 0.0}
YAML
cat > "$out/stamps_off.yaml" <<'YAML'
camera: {noise_dn: 2.0, exposure_ns: 2.0e6, gain_walk_sigma: 0.02, gain_tau_s: 5.0, blur_samples: 16,
         blur_px_per_sample: 0.5, stamp_errors: false, lens_psf_sigma_px: 0.7}
YAML
# Calibrate each airframe once (two at a time), so the configurations do not race for it.
for a in $airframes; do echo "$a"; done | xargs -P 2 -I{} "$roost" sim --airframe-seed {} --seconds 0.001 \
  --no-log --quiet --calibration-cache "$out/airframes" > /dev/null
run() {  # name, then the arguments of every run ({} is the airframe)
  local name=$1
  shift
  for a in $airframes; do echo "$a"; done | xargs -P 2 -I{} sh -c \
    "'$roost' sim --seed {} --sorties $sorties --no-log --quiet --calibration-cache '$out/airframes' --out '$out/$name-{}' $* > /dev/null"
}
gust="--world-set vehicle.wind_mean_W_mps=[5,0,0] --world-set vehicle.gust_sigma_mps=1.5"
for wind in calm gust; do
  w=""
  [ "$wind" = gust ] && w="$gust"
  run "$wind-full" "--airframe-seed {} $w"
  run "$wind-imaging_off" "--airframe-seed {} --camera-profile '$out/imaging_off.yaml' $w"
  run "$wind-stamps_off" "--airframe-seed {} --camera-profile '$out/stamps_off.yaml' --set vision.camera_time_offset_ns=0 $w"
  run "$wind-nominal" "--airframe-seed 0 $w"
  run "$wind-uncalibrated" "--airframe-seed {} --no-calibrate $w"
done
# What is left on the nominal airframe, calm: without the GPS's errors, the IMU's noise, or the
# camera's imaging errors (the nominal airframe has no stamp offset).
gps_off="--world-set gps.gps.gm_sigma_h_m=0 --world-set gps.gps.gm_sigma_v_m=0 --world-set gps.gps.white_sigma_h_m=0 --world-set gps.gps.white_sigma_v_m=0 --world-set gps.gps.vel_sigma_mps=0"
imu_off="--world-set imu.gyro_noise_density=0 --world-set imu.accel_noise_density=0 --world-set imu.gyro_bias_walk=0 --world-set imu.accel_bias_walk=0"
run calm-nominal_gps_off "--airframe-seed 0 $gps_off"
run calm-nominal_imu_off "--airframe-seed 0 $imu_off"
run calm-nominal_imaging_off "--airframe-seed 0 --camera-profile '$out/imaging_off.yaml'"
run calm-nominal_all_off "--airframe-seed 0 $gps_off $imu_off --camera-profile '$out/imaging_off.yaml'"
for wind in calm gust; do
  for c in full imaging_off stamps_off nominal uncalibrated nominal_gps_off nominal_imu_off nominal_imaging_off nominal_all_off; do
    [ -n "$(ls -d "$out/$wind-$c-"* 2>/dev/null)" ] || continue
    printf '%-5s %-13s ' "$wind" "$c"
    pooled=$(/usr/bin/python3 "$here/scripts/pool_landings.py" "$out/$wind-$c-*/summary.json")
    sed -n '1,2p' <<< "$pooled" | tr '\n' ' '
    echo
  done
done
