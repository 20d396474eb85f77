#!/usr/bin/env bash
# Soak test of the recorder (issue 14): a long accelerated recording of the
# simulated rig (`metrack record --device sim --fast`, every frame's results),
# with the recorder's RSS sampled every 5 s of wall time (SOAK_SAMPLE_S), then
# checked:
#   - the frame count equals round(duration x 93.75) exactly, with 0 overruns;
#   - RSS stays within 5 % of its first sample;
#   - the session opens (h5py, read-only) and says it closed cleanly;
#   - distances in the last minute are as accurate as in the first (against
#     the simulator's truth stored per frame): last-minute MAE <= 1.25 x the
#     first minute's + 0.02 cm;
#   - time stamps: the last frame's time_s equals (end_sample - (L+1)/2)/fs
#     to better than one sample.
#
# usage: packaging/soak-record.sh SECONDS [raw|no-raw] [WORK_DIR] [BUILD_DIR]
#   e.g. 28800 no-raw (8 hours, about 1 GB), 3600 raw (1 hour, about 10 GB).
# Not part of CI. Prints a summary and exits non-zero when a check fails; the
# session and rss.tsv stay in WORK_DIR.
set -euo pipefail
seconds=${1:?usage: soak-record.sh SECONDS [raw|no-raw] [WORK_DIR] [BUILD_DIR]}
mode=${2:-no-raw}
work=${3:-$(mktemp -d)}
build=${4:-build}
metrack="$(cd "$(dirname "$0")/.." && cd "$build" && pwd)/app/metrack"
python=/usr/bin/python3
mkdir -p "$work"
session="$work/soak.h5"
[ -e "$session" ] && { echo "soak: $session exists" >&2; exit 1; }
raw_flag=()
[ "$mode" = no-raw ] && raw_flag=(--no-raw)

echo "soak: $seconds s of simulated gait, $mode, into $session ($("$metrack" --version))"
echo "soak: CPU $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
start=$(date +%s)
"$metrack" record --device sim --fast --duration "$seconds" "${raw_flag[@]}" --out "$session" \
  >"$work/record.log" 2>&1 &
pid=$!
printf 'sample\trss_kb\tcpu_s\n' >"$work/rss.tsv"
minute=0
clock_ticks=$(getconf CLK_TCK)
# Sampled every 5 s of wall time: the accelerated recorder runs ~40x real
# time, so that is every few minutes of audio.
interval=${SOAK_SAMPLE_S:-5}
next=$((start + interval))
while kill -0 "$pid" 2>/dev/null; do
  sleep 1
  [ "$(date +%s)" -ge "$next" ] || continue
  kill -0 "$pid" 2>/dev/null || break
  next=$((next + interval))
  minute=$((minute + 1))
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo "")
  cpu=$(awk -v t="$clock_ticks" '{printf "%.1f", ($14 + $15) / t}' "/proc/$pid/stat" 2>/dev/null || echo "")
  [ -n "$rss" ] && printf '%d\t%s\t%s\n' "$minute" "$rss" "$cpu" >>"$work/rss.tsv"
done
set +e
wait "$pid"
rc=$?
set -e
elapsed=$(($(date +%s) - start))
tail -2 "$work/record.log"
[ "$rc" -eq 0 ] || { echo "soak: FAIL: record exited $rc" >&2; exit 1; }

"$python" - "$session" "$seconds" "$work/rss.tsv" "$work/record.log" "$elapsed" <<'PYEOF'
import re, sys
import h5py, numpy as np

path, seconds, rss_path, log_path, elapsed = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5])
fail = []
log = open(log_path).read()
m = re.search(r"(\d+) frames .*?(\d+) overruns", log.splitlines()[-1])
overruns = int(m.group(2)) if m else -1
with h5py.File(path, "r") as f:  # opens read-only: the file is complete
    frames = f["frames/time_s"].shape[0]
    # A session closed cleanly has its closed_utc and end reason (docs/user/formats/session-format.md).
    closed = "closed_utc" in f.attrs and bool(f.attrs.get("end_reason", b""))
    t = f["frames/time_s"][:]
    end = f["frames/end_sample"][:]
    import json
    rig = json.loads(f["rig_json"][()])
    fs = rig.get("sample_rate_hz", 48000.0)
    L = rig.get("matched_filter_length", 1920)
    per_min = int(round(60 * fs / rig.get("frame_size", 512)))
    def mae(rows):
        d = f["frames/distance_m"][rows]
        r = f["frames/reference_distance_m"][rows]
        ok = np.isfinite(d) & np.isfinite(r) & (r <= 0.6)
        return float(np.mean(np.abs(d[ok] - r[ok])))
    first = mae(slice(per_min // 10, per_min))  # after the window fills
    last = mae(slice(max(frames - per_min, 0), frames))
want = int(np.floor(seconds * fs / rig.get("frame_size", 512) + 0.5))  # as record rounds
print(f"soak: {frames} frames (expected {want}), {overruns} overruns, closed cleanly: {closed}")
if frames != want: fail.append(f"{frames} frames, expected {want}")
if overruns != 0: fail.append(f"{overruns} overruns")
if not closed: fail.append("not closed cleanly")
drift = abs(t[-1] - (end[-1] - (L + 1) / 2) / fs) * fs
print(f"soak: last time stamp off by {drift:.2e} samples")
if drift >= 1: fail.append(f"time stamps drift {drift} samples")
print(f"soak: MAE first minute {100 * first:.4f} cm, last minute {100 * last:.4f} cm")
if last > 1.25 * first + 2e-4: fail.append("the last minute is less accurate than the first")
rows = [l.split("\t") for l in open(rss_path).read().splitlines()[1:]]
if len(rows) >= 2:
    rss = np.array([float(r[1]) for r in rows])
    base = rss[0]
    worst = float(np.max(np.abs(rss - base)) / base)
    print(f"soak: RSS at the first sample {base / 1024:.1f} MB, max {rss.max() / 1024:.1f} MB, "
          f"worst deviation {100 * worst:.2f} % over {len(rss)} samples")
    if worst > 0.05: fail.append(f"RSS moved by {100 * worst:.1f} %")
else:
    print("soak: fewer than 2 RSS samples (a short run): RSS not checked")
print(f"soak: {elapsed} s of wall time for {seconds:.0f} s of audio")
if fail:
    print("soak: FAIL: " + "; ".join(fail))
    sys.exit(1)
print("soak: PASS")
PYEOF
