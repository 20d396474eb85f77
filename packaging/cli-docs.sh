#!/usr/bin/env bash
# Generates, from a built metrack's own --help (so they never drift from it):
#   COMPLETION   bash completion of metrack: subcommands (study table1 too), each
#                one's options, files for path values, the choices below
#   MAN_INCLUDE  a help2man include file: a COMMANDS section with every
#                subcommand's synopsis, description and options
#   bash packaging/cli-docs.sh METRACK COMPLETION MAN_INCLUDE
# Run by packaging/CMakeLists.txt after metrack is built.
set -euo pipefail
metrack="$1" completion="$2" man_include="$3"
mkdir -p "$(dirname "$completion")" "$(dirname "$man_include")"

# The values some options take, completed as words. Each one must still be an
# option of that command (checked below), so a renamed option fails the build.
declare -A choices=(
  ["metrack simulate --scenario"]="gait wand static characterization"
  ["metrack simulate --imperfections"]="default noise-only none"
  ["metrack simulate --element"]="S0-X S0-Y S0-Z S1-X S1-Y S1-Z S2-X S2-Y S2-Z S3-X S3-Y S3-Z"
  ["metrack process --estimator"]="paper precise"
  ["metrack calibrate --method"]="paper-gd lm"
  ["metrack calibrate --align"]="none auto"
  ["metrack study table1 --method"]="paper-gd lm"
  ["metrack record --device"]="sim portaudio: replay:"
  ["metrack record --scenario"]="gait wand static"
  ["metrack record --imperfections"]="default noise-only none"
)

help_of() {  # help_of [SUBCOMMAND...]: the --help text, program path shown as "metrack"
  "$metrack" "$@" --help | sed "s|^Usage: [^ ]*metrack|Usage: metrack|"
}

# "Subcommands:" lines of a help text: the names.
subcommands_in() { awk '/^Subcommands:/ {s = 1; next} s && /^  [^ ]/ {print $1}'; }

# Option lines of a help text, one per option: NAMES, TYPE, REST, DESCRIPTION
# separated by US (\x1f: fields may be empty, so not a tab).
# NAMES "-h,--help"; TYPE the value's type (TEXT, FLOAT, INT, UINT) or "" for a
# flag; REST what CLI11 shows after the type (default, REQUIRED, Excludes).
options_in() {
  awk '
    function flush() { if (names != "") printf "%s\037%s\037%s\037%s\n", names, type, rest, desc; names = "" }
    /^Options:/ { o = 1; next }
    /^Subcommands:/ { flush(); o = 0; next }
    !o { next }
    /^  -/ {
      flush()
      line = substr($0, 3)
      head = line; desc = ""
      if (match(line, /   +/)) { head = substr(line, 1, RSTART - 1); desc = substr(line, RSTART + RLENGTH) }
      split(head, w, " ")
      names = w[1]; type = ""; rest = ""
      start = 2
      if (w[2] ~ /^[A-Z]+(=.*)?$/) { type = w[2]; sub(/=.*/, "", type); rest = substr(w[2], length(type) + 1); start = 3 }
      for (i = start; i in w; i++) rest = rest (rest == "" ? "" : " ") w[i]
      next
    }
    /^      +[^ ]/ && names != "" { d = $0; sub(/^ +/, "", d); desc = desc (desc == "" ? "" : " ") d; next }
    /^$/ { flush() }
    END { flush() }'
}

roff() {  # escape text for roff: backslashes, dashes, a leading dot or quote
  sed -e 's/\\/\\e/g' -e 's/-/\\-/g' -e "s/^[.']/\\\\\&&/"
}

# Every command path: "metrack", "metrack simulate", ..., "metrack study table1".
commands=(metrack)
for s in $(help_of | subcommands_in); do
  commands+=("metrack $s")
  for t in $(help_of "$s" | subcommands_in); do commands+=("metrack $s $t"); done
done

declare -A subs opts valued
for c in "${commands[@]}"; do
  # shellcheck disable=SC2086 # the words after metrack, split on purpose
  text="$(help_of ${c#metrack})"
  subs["$c"]="$(subcommands_in <<<"$text" | xargs)"
  o="" v=""
  while IFS=$'\x1f' read -r names type _ _; do
    for n in ${names//,/ }; do
      o+="$n "
      [ -n "$type" ] && v+="$n=$type "
    done
  done < <(options_in <<<"$text")
  opts["$c"]="${o% }"
  valued["$c"]="${v% }"
done

for key in "${!choices[@]}"; do
  cmd="${key% *}" opt="${key##* }"
  case " ${valued[$cmd]:-} " in
    *" $opt="*) ;;
    *) echo "cli-docs: '$cmd $opt' (a completion choice) is no longer an option taking a value" >&2
       exit 1 ;;
  esac
done

# --- bash completion ------------------------------------------------------------
{
  cat <<'EOF'
# bash completion for metrack(1): subcommands, their options, file names for
# path values, the known choices of some. Generated from metrack's --help when
# metrack was built (packaging/cli-docs.sh); do not edit.

_metrack() {
  local cur prev words cword
  if declare -F _init_completion >/dev/null; then
    _init_completion || return
  else
    words=("${COMP_WORDS[@]}") cword=$COMP_CWORD
    cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
  fi
  local -A subs=(
EOF
  for c in "${commands[@]}"; do
    [ -n "${subs[$c]}" ] && printf '    [%q]=%q\n' "$c" "${subs[$c]}"
  done
  echo '  )'
  echo '  local -A opts=('
  for c in "${commands[@]}"; do printf '    [%q]=%q\n' "$c" "${opts[$c]}"; done
  echo '  )'
  echo '  # OPTION=TYPE of the options that take a value'
  echo '  local -A valued=('
  for c in "${commands[@]}"; do
    [ -n "${valued[$c]}" ] && printf '    [%q]=%q\n' "$c" "${valued[$c]}"
  done
  echo '  )'
  echo '  local -A choices=('
  for key in $(printf '%s\n' "${!choices[@]}" | sed 's/ /\x1f/g' | sort); do
    key="${key//$'\x1f'/ }"
    printf '    [%q]=%q\n' "$key" "${choices[$key]}"
  done
  echo '  )'
  cat <<'EOF'
  # The command so far (e.g. "metrack study table1"); an option's value is skipped.
  local cmd=metrack i w t
  for ((i = 1; i < cword; i++)); do
    w=${words[i]}
    if [[ " ${subs[$cmd]-} " == *" $w "* ]]; then
      cmd+=" $w"
    elif [[ $w == -* && " ${valued[$cmd]-} " == *" $w="* ]]; then
      ((i++))
    fi
  done
  if [[ $prev == -* && " ${valued[$cmd]-} " == *" $prev="* ]]; then
    t=" ${valued[$cmd]} "
    t=${t#*" $prev="}
    t=${t%% *}
    if [[ -n ${choices["$cmd $prev"]-} ]]; then
      COMPREPLY=($(compgen -W "${choices["$cmd $prev"]}" -- "$cur"))
      [[ ${COMPREPLY[0]-} == *: ]] && compopt -o nospace 2>/dev/null
    elif [[ $t == TEXT ]]; then
      if declare -F _filedir >/dev/null; then _filedir; else COMPREPLY=($(compgen -f -- "$cur")); fi
    fi
    return
  fi
  if [[ $cur == -* || -z ${subs[$cmd]-} ]]; then
    COMPREPLY=($(compgen -W "${opts[$cmd]}" -- "$cur"))
  else
    COMPREPLY=($(compgen -W "${subs[$cmd]}" -- "$cur"))
  fi
}
complete -F _metrack metrack
EOF
} >"$completion.tmp"
bash -n "$completion.tmp"
mv "$completion.tmp" "$completion"

# --- help2man include: the subcommands -------------------------------------------
{
  echo '[COMMANDS]'
  echo 'Every command has \fB\-\-help\fR. The commands and their options:'
  for c in "${commands[@]}"; do
    [ "$c" = metrack ] && continue
    # shellcheck disable=SC2086
    text="$(help_of ${c#metrack})"
    usage="$(sed -n 's/^Usage: //p' <<<"$text" | head -1)"
    printf '.SS "%s"\n' "$(roff <<<"$usage")"
    head -1 <<<"$text" | roff
    while IFS=$'\x1f' read -r names type rest desc; do
      [ "$names" = "-h,--help" ] && continue
      echo '.TP'
      line="\\fB$(roff <<<"${names//,/, }")\\fR"
      [ -n "$type" ] && line+=" \\fI$type\\fR"
      case "$rest" in
        "") ;;
        =*) line+="$(roff <<<"$rest")" ;;
        *) line+=" $(roff <<<"$rest")" ;;
      esac
      echo "$line"
      [ -n "$desc" ] && roff <<<"$desc"
    done < <(options_in <<<"$text")
  done
} >"$man_include.tmp"
mv "$man_include.tmp" "$man_include"
