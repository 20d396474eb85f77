#!/usr/bin/env bash
# The live CPU budget (issue 15), measured on this machine:
#   1. metrack-studio on the simulated gait under Xvfb (1600 x 1000, fresh
#      settings), default layout and --tile: CPU of the whole process and of
#      each thread (utime + stime from /proc over MEASURE_S after WARM_S);
#   2. bench_engine_latency: the engine's CPU per second of audio without and
#      with recording a session with raw samples, and the latency (last sample
#      of a frame -> its distances: median, p99, max).
# usage: packaging/measure-live-cpu.sh [BUILD_DIR]   (WARM_S=10 MEASURE_S=30)
# Not part of CI; the README's table comes from its output.
set -euo pipefail
build=$(cd "$(dirname "$0")/.." && cd "${1:-build}" && pwd)
warm=${WARM_S:-10}
measure=${MEASURE_S:-30}
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $("$build/app/metrack-studio" --version)"

. "$(dirname "$0")/xvfb-studio.sh"

studio_cpu() {  # LAYOUT (default | tile)
  xvfb_start
  local args=()
  [ "$1" = tile ] && args=(--tile)
  xvfb_studio "$build/app/metrack-studio" "${args[@]}" >/dev/null 2>&1
  local pid=$STUDIO_PID
  sleep "$warm"
  # Per thread: name and utime + stime in clock ticks.
  snap() { for t in /proc/"$pid"/task/*; do printf '%s %s\n' "$(tr ' ' _ <"$t/comm")" "$(awk '{print $14 + $15}' "$t/stat")"; done; }
  local a b
  a=$(snap)
  sleep "$measure"
  b=$(snap)
  kill "$pid"
  wait "$pid" 2>/dev/null || true
  xvfb_stop
  echo "studio, $1 layout (% of one core over $measure s after $warm s):"
  /usr/bin/python3 - "$(getconf CLK_TCK)" "$measure" "$a" "$b" <<'PYEOF'
import sys, collections
tk, m = float(sys.argv[1]), float(sys.argv[2])
def parse(text):
    s = collections.Counter()
    for line in text.splitlines():
        name, ticks = line.rsplit(" ", 1)
        s[name.replace("metrack-studio", "GUI thread")] += float(ticks)
    return s
a, b = parse(sys.argv[3]), parse(sys.argv[4])
total = 0.0
for name in sorted(b, key=lambda k: -(b[k] - a.get(k, 0))):
    pct = (b[name] - a.get(name, 0)) / tk / m * 100
    total += pct
    if pct >= 0.1: print(f"  {name:<16} {pct:5.1f} %")
print(f"  {'total':<16} {total:5.1f} %")
PYEOF
}

studio_cpu default
studio_cpu tile
echo "engine (bench_engine_latency, 10 s of the simulated rig at 1x):"
bench_out=$("$build/tests/bench/bench_engine_latency" 2>/dev/null | grep '^BM_')
/usr/bin/python3 - "$bench_out" <<'PYEOF'
import re, sys
def us(v):  # Google Benchmark prints 1.2k for 1200
    return float(v[:-1]) * 1e3 if v.endswith("k") else float(v)
for line in sys.argv[1].splitlines():
    f = {k: us(v) for k, v in re.findall(r"(\w+)=([0-9.]+k?)", line)}
    rec = "while recording raw samples" if "rec:1" in line else "not recording"
    cpu, med, p99, mx = (f[k] for k in ("cpu_ms_per_audio_s", "latency_median_us",
                                           "latency_p99_us", "latency_max_us"))
    print(f"  {rec:<28} {cpu:6.1f} ms CPU per s of audio; latency median {med:.0f} us, "
          f"p99 {p99:.0f} us, max {mx:.0f} us")
PYEOF
