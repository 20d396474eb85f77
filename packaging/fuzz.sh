#!/usr/bin/env bash
# Fuzzes the file readers with libFuzzer + ASan + UBSan (tests/fuzz/README.md).
#
#   packaging/fuzz.sh [SECONDS_PER_TARGET (default 60)] [TARGET...]
#   targets: rig calibration reference distances audio session
#            characterization_session calibration_set session_exports annotations
#            lsl_query lsl_stream_info lsl_feed_headers lsl_samples lsl_timedata
#            (default: all)
#
# Builds ./build-fuzz with clang: everything with -fsanitize=address,undefined
# and coverage instrumentation (fuzzer-no-link), the fuzz_<name> binaries with
# libFuzzer; no GUI. Each target then runs for SECONDS_PER_TARGET on
# build-fuzz/corpus/<name>/ (the seeds and the regression inputs copied in,
# new entries kept there across runs; the repository's corpus is only read).
#
# A finding (crash, uncaught exception, error message without the file name,
# sanitizer report, timeout > 10 s, more than 2 GB) is written by libFuzzer to
# tests/fuzz/regressions/<name>/ (-artifact_prefix), minimized when that is
# quick (crashes only, FUZZ_MINIMIZE_SECONDS, default 30), and then moved to
# tests/fuzz/pending/<name>/: it still fails, and ctest replays regressions/.
# Move it back to regressions/ once the bug is fixed. libFuzzer stops at the
# first finding; the script restarts it for the rest of the time and keeps one
# input per distinct finding (signature: kind + top metrack frames), at most
# FUZZ_MAX_RESTARTS (default 100) restarts per target. Minimizing does not
# count against SECONDS_PER_TARGET.
#
# Not part of CI. Needs clang and libclang-rt (packaging/install-deps.sh).
# Logs: build-fuzz/logs/. Idempotent: rerun to continue on the same corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

all=(rig calibration reference distances audio session characterization_session calibration_set
     session_exports annotations lsl_query lsl_stream_info lsl_feed_headers lsl_samples lsl_timedata)
seconds=${1:-60}
[ $# -gt 0 ] && shift
if ! [[ $seconds =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: $0 [SECONDS_PER_TARGET] [TARGET...]  (targets: ${all[*]})" >&2
  exit 2
fi
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz: unknown target $t (${all[*]})" >&2; exit 2; }
done
minimize_s=${FUZZ_MINIMIZE_SECONDS:-30}
max_restarts=${FUZZ_MAX_RESTARTS:-100}

cxx=$(command -v clang++-14 || command -v clang++ || true)
cc=$(command -v clang-14 || command -v clang || true)
if [ -z "$cxx" ] || [ -z "$cc" ]; then
  echo "fuzz: clang not found; run packaging/install-deps.sh" >&2
  exit 1
fi

build=build-fuzz
# -fno-sanitize-recover: a UBSan report must end the run, or libFuzzer never
# sees it. fuzzer-no-link: coverage for libFuzzer in every library.
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMETRACK_BUILD_GUI=OFF -DMETRACK_FUZZERS=ON \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$san -fsanitize=fuzzer-no-link" \
  -DCMAKE_CXX_FLAGS="$san -fsanitize=fuzzer-no-link" \
  -DCMAKE_EXE_LINKER_FLAGS="$san" >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

mkdir -p "$build/logs" "$build/findings"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

# One line naming a finding in a libFuzzer log: its kind and up to three
# metrack frames of the stack, so that a restart hitting the same bug again is
# recognized.
signature() {
  local log=$1 kind t frames
  if grep -q 'ERROR: libFuzzer: timeout' "$log"; then
    kind="timeout"
  elif grep -q 'ERROR: libFuzzer: out-of-memory (malloc' "$log"; then
    kind="out-of-memory (malloc)"
  elif grep -q 'ERROR: libFuzzer: out-of-memory' "$log"; then
    kind="out-of-memory (rss)"
  elif grep -q 'ERROR: LeakSanitizer' "$log"; then
    kind="leak"
  elif grep -q 'fuzz: metrack::Error does not name the file' "$log"; then
    kind="error message without the file name"
  elif grep -q 'HDF5 objects left open' "$log"; then
    kind="HDF5 objects left open"
  elif t=$(grep -m1 -o "terminate called after throwing an instance of '[^']*'" "$log"); then
    kind="uncaught ${t#*instance of }"
  elif t=$(grep -m1 -o 'runtime error: .*' "$log"); then
    kind="ubsan: $(sed -E 's/[0-9]+/N/g' <<<"${t#runtime error: }" | cut -c1-80)"
  elif t=$(grep -m1 -oE 'ERROR: AddressSanitizer: [A-Za-z-]+' "$log"); then
    kind="asan: ${t##* }"
  elif grep -q 'ERROR: libFuzzer: deadly signal' "$log"; then
    kind="deadly signal"
  else
    kind="unknown"
  fi
  frames=$(grep -E '^ +#[0-9]+ 0x[0-9a-f]+ in ' "$log" |
    sed -E 's/^ +#[0-9]+ 0x[0-9a-f]+ in //; s/\(anonymous namespace\)/{anon}/g; s/\(.*$//; s/.* //; s/<.*$//' |
    grep -E '^metrack::' | head -3 | paste -sd '<' - || true)
  echo "$kind @ ${frames:-no metrack frame}"
}

# Executions a libFuzzer log reports (final stats, else the last status line).
executions() {
  local n
  n=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$1" | tail -1 | grep -o '[0-9]*$' || true)
  [ -n "$n" ] || n=$(grep -oE '^#[0-9]+' "$1" | tail -1 | tr -d '#' || true)
  echo "${n:-0}"
}

summary=()
for name in "${targets[@]}"; do
  bin=$build/tests/fuzz/fuzz_$name
  corpus=$build/corpus/$name
  regressions=$root/tests/fuzz/regressions/$name
  pending=$root/tests/fuzz/pending/$name
  sigs=$build/findings/$name.tsv  # signature <TAB> saved input
  mkdir -p "$corpus" "$regressions" "$pending"
  touch "$sigs"
  # The seeds and the fixed findings, copied (never written back).
  find "$root/tests/fuzz/corpus/$name" "$regressions" -type f ! -name README.md ! -name '.*' \
    -exec cp -n -t "$corpus" {} +
  case $name in
    audio | session | characterization_session | calibration_set) max_len=262144 ;;
    *) max_len=65536 ;;
  esac
  # LeakSanitizer on, except where noted.
  asan="detect_leaks=1:allocator_may_return_null=0"
  case $name in
    session | characterization_session | calibration_set)
      # HDF5 1.10.8 leaks on damaged files: with leaks on, libFuzzer stopped
      # within the first 100 inputs on 424 bytes that HDF5 allocated inside
      # H5Dopen2 (H5O_protect <- H5O_obj_type <- H5D__open_name) and never
      # freed after the open failed, with every metrack id closed
      # (tests/fuzz/pending/session/README.md). Off here so that the fuzzer
      # gets past it; the ASan ctest run replays the corpus with leaks on.
      asan="detect_leaks=0:allocator_may_return_null=0" ;;
  esac
  corpus_before=$(find "$corpus" -type f | wc -l)
  execs=0 runs=0 new=0 repeats=0 fuzzed_ms=0  # time in libFuzzer runs
  new_findings=()
  while :; do
    remaining=$(((seconds * 1000 - fuzzed_ms) / 1000))
    [ "$remaining" -ge 1 ] || break
    runs=$((runs + 1))
    run_start=$(date +%s%3N)
    log=$build/logs/$name-$(date +%Y%m%d-%H%M%S)-$runs.log
    before=$(ls -A "$regressions")
    rc=0
    ASAN_OPTIONS=$asan "$bin" "$corpus" -max_total_time="$remaining" -timeout=10 \
      -rss_limit_mb=2048 -max_len="$max_len" -dict="$root/tests/fuzz/dict/$name.dict" \
      -artifact_prefix="$regressions/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
    fuzzed_ms=$((fuzzed_ms + $(date +%s%3N) - run_start))
    execs=$((execs + $(executions "$log")))
    # Artifacts of this run (crash-, timeout-, oom-, leak-, slow-unit-...).
    artifacts=()
    for f in "$regressions"/*; do
      b=$(basename "$f")
      [ -f "$f" ] && [ "$b" != README.md ] || continue
      grep -qxF "$b" <<<"$before" || artifacts+=("$f")
    done
    for f in "${artifacts[@]}"; do
      b=$(basename "$f")
      if [[ $b == slow-unit-* ]]; then
        sig="slow unit (over 10 s, under the timeout)"
      else
        sig=$(signature "$log")
      fi
      seen=""
      while IFS=$'\t' read -r s p; do
        [ "$s" == "$sig" ] && [ -f "$p" ] && seen=$p
      done <"$sigs"
      # A corpus entry that crashes (e.g. a seed, at start-up) would stop
      # every restart: drop it from the working corpus.
      sha=$(sha1sum "$f" | cut -d' ' -f1)
      find "$corpus" -type f -exec sha1sum {} + | awk -v s="$sha" '$1 == s {print $2}' |
        xargs -r rm -f
      if [ -n "$seen" ]; then
        repeats=$((repeats + 1))
        rm -f "$f"
        continue
      fi
      if [[ $b == crash-* || $b == leak-* ]] && [ "$minimize_s" -gt 0 ]; then
        min=$build/logs/minimized-$b
        # -minimize_crash gives every step -max_total_time; timeout caps the
        # whole (it signals its process group: the steps too).
        ASAN_OPTIONS=$asan timeout "$minimize_s" "$bin" -minimize_crash=1 \
          -max_total_time=$((minimize_s / 3 + 1)) -timeout=10 -rss_limit_mb=2048 \
          -exact_artifact_path="$min" "$f" >"$log.minimize" 2>&1 || true
        if [ -s "$min" ] && [ "$(stat -c %s "$min")" -lt "$(stat -c %s "$f")" ]; then
          # Keep the smaller input only if it is still the same finding.
          ASAN_OPTIONS=$asan "$bin" -timeout=10 -rss_limit_mb=2048 \
            -artifact_prefix="$build/logs/check-" "$min" >"$log.check" 2>&1 || true
          if [ "$(signature "$log.check")" == "$sig" ]; then
            msha=$(sha1sum "$min" | cut -d' ' -f1)
            mv "$min" "$regressions/${b%%-*}-$msha"
            rm -f "$f"
            f=$regressions/${b%%-*}-$msha
            b=$(basename "$f")
          fi
        fi
        rm -f "$min"
      fi
      mv "$f" "$pending/$b"
      printf '%s\t%s\n' "$sig" "$pending/$b" >>"$sigs"
      new=$((new + 1))
      new_findings+=("tests/fuzz/pending/$name/$b: $sig (log $log)")
      echo "fuzz: $name: finding: tests/fuzz/pending/$name/$b: $sig"
    done
    [ "$rc" -ne 0 ] || break  # ran out its time
    if [ ${#artifacts[@]} -eq 0 ]; then
      echo "fuzz: $name: libFuzzer exited with $rc and no artifact; see $log" >&2
      break
    fi
    if [ "$runs" -gt "$max_restarts" ]; then
      echo "fuzz: $name: $max_restarts restarts, stopping early" >&2
      break
    fi
  done
  elapsed=$(((fuzzed_ms + 500) / 1000))
  corpus_after=$(find "$corpus" -type f | wc -l)
  corpus_bytes=$(du -sb "$corpus" | cut -f1)
  rate=$((execs * 1000 / (fuzzed_ms > 0 ? fuzzed_ms : 1)))
  line=$(printf '%-11s %10d execs  %5d s  %7d exec/s  corpus %5d files %9d B (+%d)  findings: %d new, %d repeated  (%d runs)' \
    "$name" "$execs" "$elapsed" "$rate" "$corpus_after" "$corpus_bytes" \
    $((corpus_after - corpus_before)) "$new" "$repeats" "$runs")
  echo "fuzz: $line"
  summary+=("$line")
  for f in "${new_findings[@]}"; do summary+=("    $f"); done
done

echo
echo "fuzz: summary ($seconds s per target, $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores)"
printf '  %s\n' "${summary[@]}"
