#!/usr/bin/env bash
# Tests the Debian package on this machine: installs it with apt-get, runs the
# installed programs from a temporary folder outside the source tree, checks the
# installed files, then removes and purges the package again. Run by hand as
# root (or with sudo): it installs and removes a system package, and building
# the package takes a full build's time, so CI does not run it.
#   bash packaging/test-deb.sh [PACKAGE.deb]
# Without an argument the package is built first (packaging/make-deb.sh, into
# build-deb). Exits non-zero at the first failure; the package is removed
# again in any case (unless it was installed before: then nothing is done).
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive

say() { echo "test-deb: $*"; }
fail() {
  echo "test-deb: FAIL: $*" >&2
  exit 1
}

if [ $# -ge 1 ]; then
  deb="$(realpath "$1")"
else
  bash "$src/packaging/make-deb.sh" "$src/build-deb"
  debs=("$src"/build-deb/metrack_*.deb)
  deb="${debs[0]}"
fi
[ -f "$deb" ] || fail "no package $deb"

if dpkg-query -W -f='${Status}' metrack 2>/dev/null | grep -q "install ok installed"; then
  fail "a metrack package is installed already; remove it first (this test removes what it installs)"
fi

work="$(mktemp -d /tmp/metrack-test-deb.XXXXXX)"
installed=0
cleanup() {
  local rc=$?
  if [ "$installed" -eq 1 ]; then
    say "cleanup: purging metrack after a failure"
    $SUDO dpkg --purge metrack >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
# The studio keeps its settings under XDG_CONFIG_HOME: not in the user's.
export XDG_CONFIG_HOME="$work/config" XDG_CACHE_HOME="$work/cache" XDG_DATA_HOME="$work/data"
unset DISPLAY WAYLAND_DISPLAY QT_QPA_PLATFORM

say "installing $deb"
# Its dependencies come from the configured apt sources; they stay installed.
$SUDO apt-get install -y "$deb" | grep -E "^[0-9]+ upgraded" || true
installed=1
dpkg-query -W -f='${Status}' metrack | grep -q "install ok installed" || fail "metrack is not installed"
say "installed: $(dpkg-query -W -f='${Package} ${Version} ${Architecture}' metrack)"

cd "$work"
case "$(pwd -P)" in "$src"*) fail "the temporary folder $work is inside the source tree" ;; esac

[ "$(command -v metrack)" = /usr/bin/metrack ] || fail "metrack on PATH is $(command -v metrack)"
[ "$(command -v metrack-studio)" = /usr/bin/metrack-studio ] || fail "metrack-studio on PATH is $(command -v metrack-studio)"
# The plugins the command line loads on first use (decision 0033).
plugins=(/usr/lib/metrack/metrack-report.so /usr/lib/metrack/metrack-portaudio.so)
for p in /usr/bin/metrack /usr/bin/metrack-studio "${plugins[@]}"; do
  [ -f "$p" ] || fail "no $p"
  if ldd "$p" | grep -q "not found"; then fail "$p: a shared library is missing: $(ldd "$p" | grep 'not found')"; fi
done
if ldd /usr/bin/metrack | grep -E -q "Qt6|portaudio"; then
  fail "/usr/bin/metrack links Qt or PortAudio: $(ldd /usr/bin/metrack | grep -E 'Qt6|portaudio')"
fi

v="$(/usr/bin/metrack --version)" || fail "metrack --version exited $?"
say "metrack --version: $v"
[[ $v =~ ^metrack\ [0-9]+\.[0-9]+\.[0-9]+(\ \(git\ [^\)]+\))?$ ]] || fail "metrack --version printed '$v'"

sv="$(metrack-studio --version)" || fail "metrack-studio --version exited $? (without a display)"
say "metrack-studio --version: $sv"
[ "$sv" = "metrack-studio ${v#metrack }" ] || fail "metrack-studio --version '$sv' differs from metrack's '$v'"
metrack-studio --help | grep -q -- "--no-start" || fail "metrack-studio --help has no --no-start"

say "simulate, process"
metrack simulate --scenario gait --duration 5 --seed 1 --out d >/dev/null 2>&1 || fail "metrack simulate"
for f in d/rig.json d/raw.wav d/reference.tsv; do [ -s "$f" ] || fail "simulate wrote no $f"; done
metrack process --rig d/rig.json --audio d/raw.wav --out d/dist.tsv >/dev/null 2>&1 || fail "metrack process"
rows="$(grep -vc '^#' d/dist.tsv || true)"
rows=$((rows - 1))  # the header
say "d/dist.tsv: $rows rows"
[ "$rows" -ge 400 ] || fail "d/dist.tsv has $rows rows (5 s at 93.75 frames/s: about 468)"
metrack evaluate --rig d/rig.json --distances d/dist.tsv --reference d/reference.tsv >d/eval.txt 2>&1 \
  || fail "metrack evaluate: $(cat d/eval.txt)"

say "the plugins: devices, record and export --report"
devices="$(metrack devices 2>&1)" || true
if grep -q "needs the plugin" <<<"$devices"; then fail "metrack devices: $devices"; fi
metrack record --device sim --fast --duration 40 --subject P01 --task walk --out walk.h5 >/dev/null 2>&1 \
  || fail "metrack record --device sim"
metrack export --session walk.h5 --report walk.pdf >report.txt 2>&1 || fail "metrack export --report: $(cat report.txt)"
[ -s walk.pdf ] || fail "export --report wrote no walk.pdf"

say "the installed example recording"
ex=/usr/share/metrack/examples/gait
for f in rig.json raw.wav reference.tsv README; do [ -s "$ex/$f" ] || fail "no $ex/$f"; done
metrack process --rig "$ex/rig.json" --audio "$ex/raw.wav" --out ex.tsv >/dev/null 2>&1 || fail "process of $ex"
[ "$(grep -vc '^#' ex.tsv)" -ge 100 ] || fail "ex.tsv has too few rows"
[ -f /usr/share/metrack/examples/study/Snakefile ] || fail "no study workflow"

say "man pages"
for m in metrack metrack-studio; do
  page="$(man -w "$m")" || fail "man -w $m"
  say "  $page"
  [[ $page == /usr/share/man/man1/$m.1.gz ]] || fail "man -w $m: $page"
  zcat "$page" | grep -q '^\.SH' || fail "$page is no man page"
done
zcat /usr/share/man/man1/metrack.1.gz | grep -q 'metrack simulate' || fail "metrack.1 lacks the subcommands"

say "bash completion"
comp=/usr/share/bash-completion/completions/metrack
[ -f "$comp" ] || fail "no $comp"
# shellcheck disable=SC2016
got="$(bash -c 'source "$1"; COMP_WORDS=(metrack simulate --scen); COMP_CWORD=2; _metrack; echo "${COMPREPLY[*]}"' _ "$comp")"
[ "$got" = "--scenario" ] || fail "completion of 'metrack simulate --scen' gave '$got'"

say "desktop entry, metainfo, icon, docs"
app=io.github.metrack.Studio
for f in /usr/share/applications/$app.desktop /usr/share/metainfo/$app.metainfo.xml \
  /usr/share/icons/hicolor/scalable/apps/$app.svg /usr/share/doc/metrack/copyright \
  /usr/share/doc/metrack/changelog.gz; do
  [ -f "$f" ] || fail "no $f"
done
if command -v desktop-file-validate >/dev/null; then
  desktop-file-validate /usr/share/applications/$app.desktop || fail "desktop-file-validate"
fi
if command -v appstreamcli >/dev/null; then
  appstreamcli validate --no-net /usr/share/metainfo/$app.metainfo.xml >/dev/null \
    || fail "appstreamcli validate: $(appstreamcli validate --no-net /usr/share/metainfo/$app.metainfo.xml)"
fi

say "metrack-studio offscreen for 5 s (the simulated rig runs; timeout ends it)"
set +e
QT_QPA_PLATFORM=offscreen timeout 5 metrack-studio >studio.log 2>&1
rc=$?
set -e
[ "$rc" -eq 124 ] || fail "metrack-studio exited $rc before the timeout (124 expected): $(tail -5 studio.log)"
say "  killed by the timeout (124), as expected"

cd /
say "removing"
$SUDO apt-get remove -y -qq metrack >/dev/null
[ ! -e /usr/bin/metrack ] || fail "/usr/bin/metrack is still there after apt-get remove"
[ ! -e /usr/bin/metrack-studio ] || fail "/usr/bin/metrack-studio is still there after apt-get remove"
# A package from a file is unknown to apt once removed: dpkg purges what is left.
$SUDO dpkg --purge metrack >/dev/null 2>&1
installed=0
if dpkg-query -W -f='${Status}' metrack 2>/dev/null | grep -q "installed\|config-files"; then
  fail "dpkg still knows metrack: $(dpkg-query -W -f='${Status}' metrack)"
fi
[ ! -e /usr/share/metrack ] || fail "/usr/share/metrack is still there"
say "PASS"
