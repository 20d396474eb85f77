#!/usr/bin/env bash
# Writes docs/user/cli.md, the command-line reference, from a built metrack's own
# --help, so that the reference never drifts from the program:
#   bash packaging/cli-reference.sh [METRACK] [OUT]
# METRACK defaults to build/app/metrack, OUT to docs/user/cli.md. Run it after a
# change to any command's options and commit the result.
set -euo pipefail
cd "$(dirname "$0")/.."
metrack="${1:-build/app/metrack}" out="${2:-docs/user/cli.md}"

help_of() {  # help_of [SUBCOMMAND...]: the --help text, program path shown as "metrack"
  "$metrack" "$@" --help | sed "s|^Usage: [^ ]*metrack|Usage: metrack|"
}
subcommands_in() { awk '/^Subcommands:/ {s = 1; next} s && /^  [^ ]/ {print $1}'; }

tmp="$(mktemp "$(dirname "$out")/.cli.md.XXXXXX")"
trap 'rm -f "$tmp"' EXIT
{
  echo "# metrack command-line reference"
  echo
  echo "Generated from \`metrack <command> --help\` by \`bash packaging/cli-reference.sh\`"
  echo "(after building the \`metrack\` target); do not edit by hand. Walkthroughs that use"
  echo "these commands: [live](live.md), [characterize](characterize.md),"
  echo "[calibrate](calibrate.md), [review and export](review-and-export.md). Exit status:"
  echo "0 on success, non-zero with one line on stderr naming the file, key or option on"
  echo "error, 130 when interrupted (Ctrl-C, SIGTERM, SIGHUP), and no half-written file in any case"
  echo "([your files](your-files.md))."
  echo
  echo '```text'
  help_of
  echo '```'
  for cmd in $(help_of | subcommands_in); do
    echo
    echo "## metrack $cmd"
    echo
    echo '```text'
    help_of "$cmd"
    echo '```'
    for sub in $(help_of "$cmd" | subcommands_in); do
      echo
      echo "### metrack $cmd $sub"
      echo
      echo '```text'
      help_of "$cmd" "$sub"
      echo '```'
    done
  done
} > "$tmp"
mv "$tmp" "$out"
trap - EXIT
