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

session_tsv() {  # session -> distances TSV (export's CSV: every 5th column a distance)
  "$metrack" export --session "$1" --csv "$1.csv" --force >/dev/null 2>&1
  awk -F, 'NR == 1 {printf "time_s"; for (i = 2; i <= NF; i += 5) {sub(/_distance_m$/, "", $i); printf "\t%s", $i}; print ""; next}
           {printf "%s", $1; for (i = 2; i <= NF; i += 5) printf "\t%s", $i; print ""}' "$1.csv" >"$2"
}
estimate() {  # dir estimator -> dir/estimator.tsv, offline or (LIVE=1) through the live engine
  if [ "${live:-0}" = 1 ]; then
    rm -f "$1/live-$2.h5"
    "$metrack" record --device "replay:$1/raw.wav" --rig "$1/rig.json" --reference "$1/reference.tsv" \
      --no-raw --estimator "$2" --out "$1/live-$2.h5" >/dev/null 2>&1
    session_tsv "$1/live-$2.h5" "$1/live-$2.tsv"
    echo "$1/live-$2.tsv"
  else
    "$metrack" process --rig "$1/rig.json" --audio "$1/raw.wav" --estimator "$2" \
      --out "$1/$2.tsv" --force >/dev/null 2>&1
    echo "$1/$2.tsv"
  fi
}

table() {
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
      tsv=$(estimate "$d" "$est")
      cells+=("$(mean_mae "$d/rig.json" "$tsv" "$d/reference.tsv")")
      [ "$scenario" = static ] && sds+=("$(mean_sd "$d/rig.json" "$tsv" "$d/reference.tsv")")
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
}

echo "Offline (metrack process):"
echo
live=0 table
if [ "${LIVE:-0}" = 1 ]; then
  echo
  echo "Live (metrack record from a replay: the engine's causal estimators):"
  echo
  live=1 table
fi
echo
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'); work dir: $work"
