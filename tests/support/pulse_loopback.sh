#!/usr/bin/env bash
# A private PulseAudio server with null sinks: real audio loopback on a machine
# without sound hardware (notes/platform.md). What is played to a sink comes
# back on its .monitor source at unity gain; PortAudio sees it through ALSA's
# "pulse" device (libasound2-plugins).
#
#   pulse_loopback.sh start DIR [CHANNELS] [OWNER_PID]
#   pulse_loopback.sh stop DIR
#   pulse_loopback.sh env DIR      # prints the exports a client needs
#
# start: DIR (created if missing, made 0700) becomes the server's
# XDG_RUNTIME_DIR and XDG_CONFIG_HOME, so nothing outside it is touched. Sinks:
#   lab  - CHANNELS channels (default 24), the default sink; lab.monitor the
#          default source
#   lab2 - 2 channels, for "too few channels" tests
# and DIR/alsa/asoundrc defines an ALSA device "lab2" that exposes exactly the
# two channels of sink lab2 (ALSA's "pulse" device always claims 32), and
# "benchloop": plays into sink lab and captures source benchloop_src, channel 0
# of lab.monitor on both of its two channels (module-remap-source; ALSA's
# route plugin under multi was refused at 48 kHz): a Helmholtz drive looped
# to the ME and the reference inputs at once, for the bench's tests. Open its
# input with 2 channels (the pulse device claims 32 and would upmix).
# Waits until `pactl info` answers (10 s at most); exit 0 when ready, 77 when
# pulseaudio is not installed, 1 otherwise (with the server's log).
# With OWNER_PID a watcher stops the server when that process ends, so a
# crashed test leaves nothing behind.
#
# stop: SIGKILL to the server by its PID (DIR/daemon.pid), then waits until it is gone.
# Clients (tests) need, in their environment before the first PortAudio /
# ALSA call: XDG_RUNTIME_DIR=DIR XDG_CONFIG_HOME=DIR PULSE_SERVER=unix:DIR/pulse/native
set -euo pipefail

usage() {
  echo "usage: $0 start DIR [CHANNELS] [OWNER_PID] | stop DIR | env DIR" >&2
  exit 2
}

# PulseAudio's own names in ALSA's channel order. The explicit map is what
# keeps channel k of a stream on channel k of the sink: with PulseAudio's
# default map for N channels, channels 2, 3, 5, 6, 7 come back remixed.
channel_map() {
  local n=$1
  local alsa=(front-left front-right rear-left rear-right front-center lfe side-left side-right)
  local map=() i
  for ((i = 0; i < n; ++i)); do
    if ((i < 8)); then map+=("${alsa[i]}"); else map+=("aux$((i - 8))"); fi
  done
  local IFS=,
  echo "${map[*]}"
}

start() {
  local dir=$1 channels=${2:-24} owner=${3:-}
  command -v pulseaudio >/dev/null && command -v pactl >/dev/null || {
    echo "pulse_loopback: pulseaudio / pactl not installed" >&2
    exit 77
  }
  if ((channels < 1 || channels > 32)); then
    echo "pulse_loopback: CHANNELS must be 1..32 (PulseAudio's limit)" >&2
    exit 2
  fi
  mkdir -p "$dir/alsa"
  chmod 700 "$dir"
  cat >"$dir/lab.pa" <<EOF
load-module module-native-protocol-unix auth-anonymous=1
load-module module-null-sink sink_name=lab rate=48000 format=float32le channels=$channels channel_map=$(channel_map "$channels")
load-module module-null-sink sink_name=lab2 rate=48000 format=float32le channels=2 channel_map=front-left,front-right
load-module module-remap-source source_name=benchloop_src master=lab.monitor master_channel_map=front-left,front-left channel_map=front-left,front-right remix=no
set-default-sink lab
set-default-source lab.monitor
EOF
  # ALSA's multi plugin fixes the channel count (route and plug accept any);
  # plug in between provides the mmap access multi needs from its slave.
  cat >"$dir/alsa/asoundrc" <<EOF
pcm.lab2 {
  type multi
  slaves.a { pcm { type plug slave.pcm { type pulse device lab2 } } channels 2 }
  bindings.0 { slave a channel 0 }
  bindings.1 { slave a channel 1 }
  hint { show on description "2-channel PulseAudio null sink lab2 (metrack tests)" }
}
pcm.benchloop {
  type asym
  playback.pcm "pulse"
  capture.pcm { type pulse device benchloop_src }
  hint { show on description "sink lab out; its channel 0 back on inputs 0 and 1 (metrack tests)" }
}
EOF
  export XDG_RUNTIME_DIR=$dir XDG_CONFIG_HOME=$dir
  unset PULSE_SERVER PULSE_SINK PULSE_SOURCE
  # Started from this script but detached from the caller's stdout/stderr:
  # a test runner waits for every process holding its pipes to close them.
  pulseaudio --daemonize=no --exit-idle-time=-1 -n -F "$dir/lab.pa" \
    --log-target="file:$dir/pa.log" </dev/null >/dev/null 2>&1 &
  local pid=$!
  echo "$pid" >"$dir/daemon.pid"
  local i
  for ((i = 0; i < 100; ++i)); do
    if pactl info >/dev/null 2>&1; then
      if [[ -n $owner ]]; then
        # Watcher: ends with the owner or the server, whichever goes first.
        (
          while kill -0 "$owner" 2>/dev/null && kill -0 "$pid" 2>/dev/null; do sleep 0.5; done
          kill "$pid" 2>/dev/null || true
        ) </dev/null >/dev/null 2>&1 &
        echo "$!" >"$dir/watcher.pid"
      fi
      return 0
    fi
    if ! kill -0 "$pid" 2>/dev/null; then break; fi
    sleep 0.1
  done
  echo "pulse_loopback: server did not come up; its log:" >&2
  cat "$dir/pa.log" >&2 2>/dev/null || true
  kill "$pid" 2>/dev/null || true
  exit 1
}

stop() {
  local dir=$1 pid
  if [[ -f $dir/watcher.pid ]]; then
    kill "$(cat "$dir/watcher.pid")" 2>/dev/null || true
    rm -f "$dir/watcher.pid"
  fi
  [[ -f $dir/daemon.pid ]] || return 0
  pid=$(cat "$dir/daemon.pid")
  # SIGKILL straight away: the server holds nothing worth saving, and on
  # SIGTERM it takes 1.6 s to exit here (waiting on D-Bus, which is absent).
  if kill -9 "$pid" 2>/dev/null; then
    local i
    for ((i = 0; i < 50; ++i)); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.02
    done
  fi
  rm -f "$dir/daemon.pid"
}

[[ $# -ge 2 ]] || usage
case $1 in
  start) start "$2" "${3:-24}" "${4:-}" ;;
  stop) stop "$2" ;;
  env) echo "export XDG_RUNTIME_DIR=$2 XDG_CONFIG_HOME=$2 PULSE_SERVER=unix:$2/pulse/native" ;;
  *) usage ;;
esac
