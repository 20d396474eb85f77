#!/bin/sh
# Runs a command in a private network namespace whose only interface is loopback
# (docs/dev/testing.md#network-tests): the LSL tests open discovery and data sockets,
# which must reach nothing beyond this machine. Fails, never skips, without one.
if ! unshare -n true 2>/dev/null; then
  echo "in_private_netns: cannot create a private network namespace (unshare -n needs root);" \
       "the network tests must run in one and do not run without it" >&2
  exit 1
fi
exec unshare -n sh -c 'ip link set lo up || { echo "in_private_netns: cannot bring up lo (iproute2)" >&2; exit 1; }; exec "$@"' in_private_netns "$@"
