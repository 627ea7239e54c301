# Shared by the HIL shell scripts (source it after `set -euo pipefail`): their common arguments, the
# paths and settings they share, and the VM run with the two rig programs.
#   . "$(dirname "$0")/lib.sh"
#   hil_args SCRIPT_NAME "USAGE_TAIL" "$@"   # --bin BUILD_DIR --work DIR; the rest in hil_rest
#   hil_vm [run-in-vm.sh options] -- [more files]   # the programs, the model and the record go along
# After hil_args: $bin, $work (made empty), $here, $root, $model, $record, $dt, ${scale[@]}.

here="$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
model="$root/examples/paper_2dof.toml"             # the paper's 2-DOF model
record="$root/data/ground_motions/elcentro_1940_ns_chopra.csv"   # El Centro 1940 N-S (data/ground_motions/README.md)
dt=0.00048828125                                   # 1/2048 s
scale=(--force-lsb-n 0.002 --displacement-lsb-m 0.000002)   # the protocol's scaling for this model

# hil_args NAME USAGE_TAIL ARGS...: --bin and --work (both required); the other arguments, in order,
# go to the array hil_rest for the script to read.
hil_args() {
  local name="$1" usage="$2"; shift 2
  bin="" work="" hil_rest=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --bin) bin="$2"; shift 2 ;;
      --work) work="$2"; shift 2 ;;
      *) hil_rest+=("$1"); shift ;;
    esac
  done
  if [ -z "$bin" ] || [ -z "$work" ]; then
    echo "usage: $name --bin BUILD_DIR --work DIR${usage:+ $usage}" >&2
    exit 2
  fi
  rm -rf "$work"; mkdir -p "$work"
}

# hil_vm RUN_IN_VM_OPTIONS... [-- FILES...]: boots the VM on $work/guest.sh with its results in
# $work/vm, carrying rths-controller and rths-actuator of $bin, the model, and the record as
# /hil/bin/elcentro.csv, and any FILES after `--`.
hil_vm() {
  local opts=() files=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do opts+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  files=("$@")
  bash "$here/vm/run-in-vm.sh" "${opts[@]}" --out "$work/vm" --script "$work/guest.sh" --files \
    "$bin/host_sim/rths-controller" "$bin/host_sim/rths-actuator" "$model" "$record=/hil/bin/elcentro.csv" "${files[@]}"
}
