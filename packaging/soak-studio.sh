#!/usr/bin/env bash
# Soak test of the studio (issue 14): metrack-studio --tile (every live view
# visible) on the simulated rig, in real time under Xvfb, for SECONDS (3600 =
# one hour). The studio appends its RSS, CPU time and QObject / active-timer
# counts once a minute (--stats). Checked:
#   - RSS grows by less than 10 MB from the end of the first minute;
#   - the numbers of QObjects and of active timers do not grow after the
#     first minute (the last sample is not above the first; a transient
#     object, a tooltip say, is reported but no failure);
#   - the CPU of each later minute stays within 10 % of the first full minute's
#     (minute 1 -> 2; minute 0 -> 1 holds the start-up).
# usage: packaging/soak-studio.sh SECONDS [WORK_DIR] [BUILD_DIR]
# Not part of CI. Prints a summary, exits non-zero when a check fails; the
# stats file stays in WORK_DIR.
set -euo pipefail
seconds=${1:?usage: soak-studio.sh SECONDS [WORK_DIR] [BUILD_DIR]}
work=${2:-$(mktemp -d)}
build=${3:-build}
studio="$(cd "$(dirname "$0")/.." && cd "$build" && pwd)/app/metrack-studio"
mkdir -p "$work"
stats="$work/studio-stats.tsv"
[ -e "$stats" ] && { echo "soak-studio: $stats exists" >&2; exit 1; }
. "$(dirname "$0")/xvfb-studio.sh"
xvfb_start
trap xvfb_stop EXIT
echo "soak-studio: $seconds s, $("$studio" --version), CPU $(lscpu | sed -n 's/^Model name: *//p')"
xvfb_studio "$studio" --tile --stats "$stats" >"$work/studio.log" 2>&1
pid=$STUDIO_PID
sleep "$seconds"
kill -0 "$pid" 2>/dev/null || { echo "soak-studio: FAIL: the studio exited early" >&2; cat "$work/studio.log" >&2; exit 1; }
kill "$pid"
wait "$pid" 2>/dev/null || true

/usr/bin/python3 - "$stats" <<'PYEOF'
import sys
rows = [l.split("\t") for l in open(sys.argv[1]).read().splitlines()[1:]]
t, rss, cpu, obj, tim = (list(map(float, c)) for c in zip(*rows))
fail = []
if len(t) < 4:
    sys.exit("soak-studio: FAIL: fewer than 4 samples (run at least 4 minutes)")
# t[0] is the end of minute 1; CPU per minute from differences.
per_min = [(cpu[i + 1] - cpu[i]) / (t[i + 1] - t[i]) * 100.0 for i in range(len(t) - 1)]
first = per_min[0]
worst_cpu = max(abs(c - first) / first for c in per_min)
growth_mb = (max(rss) - rss[0]) / 1024.0
print(f"soak-studio: {len(t)} samples over {t[-1]:.0f} s")
print(f"soak-studio: RSS {rss[0]/1024:.1f} MB after the first minute, max {max(rss)/1024:.1f} MB, "
      f"last {rss[-1]/1024:.1f} MB (growth {growth_mb:.2f} MB)")
print(f"soak-studio: QObjects {int(obj[0])} .. {int(max(obj))}, active timers {int(tim[0])} .. {int(max(tim))}")
print(f"soak-studio: CPU {first:.1f} % of one core in minute 2, range {min(per_min):.1f}-{max(per_min):.1f} %, "
      f"worst deviation {100*worst_cpu:.1f} %")
if growth_mb >= 10.0: fail.append(f"RSS grew {growth_mb:.1f} MB")
if obj[-1] > obj[0]: fail.append("QObjects grew")
if tim[-1] > tim[0]: fail.append("active timers grew")
if worst_cpu > 0.10: fail.append(f"CPU moved {100*worst_cpu:.1f} %")
print("soak-studio: " + ("FAIL: " + "; ".join(fail) if fail else "PASS"))
sys.exit(1 if fail else 0)
PYEOF
