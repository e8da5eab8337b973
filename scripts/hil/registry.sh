# shellcheck shell=bash
# Sourced (bash). Owns the catalogue of HIL checks: which checks exist, in which order, and what each declares it
# needs. Used by run-checks.sh (on any vcan host and inside the VM) and by hil-vm.sh (to pack the VM).
#
# A check NAME is the file checks.d/NN-NAME.sh (NN orders the default run), optionally with checks.d/NN-NAME.post.sh.
#   NN-NAME.sh       the bus part: runs where the vcan link is (inside the VM, or on the vcan host), bash + busybox +
#                    the declared tools only, no python; leaves its evidence in $HIL_OUT.
#   NN-NAME.post.sh  optional analysis on the host after the bus part passed (python3, build/bin/latctl, SIL results):
#                    reads $HIL_OUT as the bus part left it.
# Header lines in NN-NAME.sh declare what the bus part needs; a missing item is an error, never a skip:
#   # hil-check: <one line: what the check proves>
#   # hil-bin: latctl-fw latctl          project binaries, looked up in --bin-dir
#   # hil-tools: candump cangen          host programs the VM must contain (with their shared libraries)
#   # hil-data: firmware/config          paths the bus part reads (relative to the repository root, or absolute)
#   # hil-can-data: opendbc/x.dbc        paths under the shared CAN data ($LATCTL_CAN_DATA, exported to the check):
#                                        where they are absent hil-vm.sh skips the check and says so
#   # hil-modules: sch_tbf               kernel modules beyond the CAN stack (the VM loads them with dependencies)
#   # hil-timeout: 60                    seconds the bus part may take (default 60); exceeded = failure
#   # hil-host-reference: yes            hil-vm.sh also runs this check on the host, to compare host and VM

HIL_REGISTRY_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/checks.d"

# All check names in run order.
hil_registry_all() {
  local f b
  for f in "$HIL_REGISTRY_DIR"/[0-9][0-9]-*.sh; do
    [ -e "$f" ] || continue
    b="${f##*/}"
    case "$b" in *.post.sh) continue ;; esac
    b="${b#[0-9][0-9]-}"
    echo "${b%.sh}"
  done
}

# hil_registry_file NAME [post]: the path of the bus (or post) script; empty output when a post script does not exist.
hil_registry_file() {
  local name="$1" kind="${2:-bus}" f matches=()
  case "$name" in *[!a-z0-9_-]*|'') echo "hil: invalid check name '$name'" >&2; return 2 ;; esac
  for f in "$HIL_REGISTRY_DIR"/[0-9][0-9]-"$name".sh; do [ -e "$f" ] && matches+=("$f"); done
  if [ "${#matches[@]}" -ne 1 ]; then
    echo "hil: no check named '$name' (expected exactly one $HIL_REGISTRY_DIR/NN-$name.sh; have:" \
      "$(hil_registry_all | tr '\n' ' '))" >&2
    return 2
  fi
  if [ "$kind" = post ]; then
    f="${matches[0]%.sh}.post.sh"
    [ -e "$f" ] && echo "$f"
    return 0
  fi
  echo "${matches[0]}"
}

# hil_registry_meta FILE KEY: the words of every "# hil-KEY:" header line in FILE.
hil_registry_meta() {
  sed -n "s/^# hil-$2:[[:space:]]*//p" "$1" | tr '\n' ' ' | sed 's/[[:space:]]*$//'
}

hil_registry_timeout() {
  local t; t="$(hil_registry_meta "$1" timeout)"
  case "$t" in
    '') echo 60 ;;
    *[!0-9]*) echo "hil: $1: '# hil-timeout: $t' is not a whole number of seconds" >&2; return 2 ;;
    *) echo "$t" ;;
  esac
}

# hil_registry_keep_with_can_data DIR NAME...: prints the NAMEs whose '# hil-can-data:' paths all exist under DIR
# (the shared CAN data folder; an empty DIR has none), one per line, and says on stderr which it skips and why.
hil_registry_keep_with_can_data() {
  local dir="$1" n x missing; shift
  for n in "$@"; do
    missing=""
    for x in $(hil_registry_meta "$(hil_registry_file "$n")" can-data); do
      [ -n "$dir" ] && [ -e "$dir/$x" ] || missing="${dir:-${LATCTL_CAN_DATA:-LATCTL_CAN_DATA}}/$x"
    done
    if [ -n "$missing" ]; then
      echo "hil: check '$n' skipped: it needs $missing (the shared CAN data, LATCTL_CAN_DATA), which is absent" >&2
    else
      echo "$n"
    fi
  done
}
