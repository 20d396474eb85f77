# Sourced (not run) by the scripts that measure metrack-studio under Xvfb
# (measure-live-cpu.sh, soak-studio.sh).
#   xvfb_start   a virtual 1600 x 1000 screen on a free display number, and a
#                fresh settings folder (the layout a new user gets); sets
#                XVFB_DISPLAY, XVFB_PID and XVFB_CONFIG
#   xvfb_studio  runs its arguments (the studio) on that screen with those
#                settings, in the background; sets STUDIO_PID
#   xvfb_stop    ends the screen and removes the settings folder
xvfb_start() {
  local n=90
  while [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ]; do n=$((n + 1)); done
  Xvfb ":$n" -screen 0 1600x1000x24 >/dev/null 2>&1 &
  XVFB_PID=$!
  XVFB_DISPLAY=":$n"
  XVFB_CONFIG=$(mktemp -d)
  sleep 1
}

xvfb_studio() {
  DISPLAY="$XVFB_DISPLAY" XDG_CONFIG_HOME="$XVFB_CONFIG" XDG_RUNTIME_DIR="$XVFB_CONFIG" "$@" &
  STUDIO_PID=$!
}

xvfb_stop() {
  kill "$XVFB_PID" 2>/dev/null || true
  rm -rf "$XVFB_CONFIG"
}
