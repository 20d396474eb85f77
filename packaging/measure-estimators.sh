#!/usr/bin/env bash
# Measures the paper's and the precise estimator on the same simulated
# recordings (the README's table "A more precise estimator"): gait 20 s and
# 60 s at 0.5 and 1.0 m/s, a wand and a static posture, each with ideal
# hardware (none), the hardware's noise only, and all of its imperfections
# (default). Prints a Markdown table: mean MAE over the 8 pairs, paper ->
# precise, and for the static posture the mean over pairs of each pair's
# standard deviation over 10 s.
#
# usage: packaging/measure-estimators.sh [BUILD_DIR] [WORK_DIR]
# Not part of CI (about two minutes on 2 cores). Uncalibrated; the calibrated
# figures come from `metrack study table1 --estimator precise`.
set -euo pipefail
build=${1:-build}
work=${2:-$(mktemp -d)}
metrack="$(cd "$build" && pwd)/app/metrack"
mkdir -p "$work"
cd "$work"

mean_mae() {  # rig distances reference -> mean MAE in cm
  "$metrack" evaluate --rig "$1" --distances "$2" --reference "$3" 2>/dev/null |
    awk '/^mean MAE/ {print $3}'
}
mean_sd() {  # rig distances reference -> mean over pairs of std_cm
  "$metrack" evaluate --rig "$1" --distances "$2" --reference "$3" 2>/dev/null |
    awk '$1 ~ /^A[0-9]+-S[0-9]+$/ {s += $6; n++} END {printf "%.3f", s / n}'
}

echo "| recording | none | noise-only | default |"
echo "|---|---|---|---|"
for rec in "gait 0.5 20" "gait 1.0 20" "gait 0.5 60" "gait 1.0 60" "wand 1.0 20" "static 0 10"; do
  read -r scenario speed duration <<<"$rec"
  label="$scenario"
  [ "$scenario" = gait ] && label="gait $speed m/s, $duration s"
  [ "$scenario" = wand ] && label="wand (A0-S0), $duration s"
  [ "$scenario" = static ] && label="static, $duration s: MAE"
  row="| $label |"
  sd_row="| static, $duration s: SD of each pair |"
  for imp in none noise-only default; do
    d="$scenario-$speed-$duration-$imp"
    speed_arg=()
    [ "$scenario" = gait ] && speed_arg=(--speed "$speed")
    [ -f "$d/raw.wav" ] || "$metrack" simulate --scenario "$scenario" "${speed_arg[@]}" \
      --duration "$duration" --seed 3 --imperfections "$imp" --out "$d" >/dev/null 2>&1
    cells=()
    sds=()
    for est in paper precise; do
      "$metrack" process --rig "$d/rig.json" --audio "$d/raw.wav" --estimator "$est" \
        --out "$d/$est.tsv" --force >/dev/null 2>&1
      cells+=("$(mean_mae "$d/rig.json" "$d/$est.tsv" "$d/reference.tsv")")
      [ "$scenario" = static ] && sds+=("$(mean_sd "$d/rig.json" "$d/$est.tsv" "$d/reference.tsv")")
    done
    row+=" ${cells[0]} → ${cells[1]} cm |"
    if [ "$scenario" = static ]; then
      ratio=$(awk -v a="${sds[0]}" -v b="${sds[1]}" 'BEGIN {if (b > 0) printf "%.2f", a / b; else print "-"}')
      sd_row+=" ${sds[0]} → ${sds[1]} cm (${ratio}×) |"
    fi
  done
  echo "$row"
  [ "$scenario" = static ] && echo "$sd_row"
done
echo
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'); work dir: $work"
