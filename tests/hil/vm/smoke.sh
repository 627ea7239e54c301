#!/usr/bin/env bash
# Smoke test of the VM harness (run-in-vm.sh). Run prepare.sh once first.
#
#   smoke.sh [--work DIR]                  CAN over vcan0 in the guest, a C++ program, the lateness
#                                          probe; the results are checked here on the host
#   smoke.sh --failure-modes [--work DIR]  the harness's own exit codes: the script's exit code,
#                                          the timeout, a module that fails to load, a VM that
#                                          does not boot, a kernel panic, a usage error
#
# DIR (default: a new temporary directory) gets the compiled probes and each VM run's results.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
run_in_vm="$here/run-in-vm.sh"

mode=smoke work=""
while [ $# -gt 0 ]; do
  case "$1" in
    --failure-modes) mode=failure-modes; shift ;;
    --work) [ $# -ge 2 ] || { echo "smoke: --work needs a directory" >&2; exit 2; }; work=$2; shift 2 ;;
    *) echo "smoke: unknown argument: $1" >&2; exit 2 ;;
  esac
done
if [ -z "$work" ]; then work=$(mktemp -d "${TMPDIR:-/tmp}/rths-hil-smoke.XXXXXX"); fi
mkdir -p "$work"
work=$(realpath "$work")

failures=0
check() {   # check DESCRIPTION COMMAND...: runs the command; a non-zero exit is a failure
  local what=$1
  shift
  if "$@"; then
    echo "  ok    $what"
  else
    echo "  FAIL  $what"
    failures=$((failures + 1))
  fi
}

# ---- failure modes ------------------------------------------------------------------------------
if [ "$mode" = failure-modes ]; then
  run() {   # run NAME TIMEOUT SCRIPT_TEXT [ENV=VALUE...]: one VM run; sets rc, status, wall
    local name=$1 tmo=$2 text=$3
    shift 3
    printf '%s\n' "$text" >"$work/$name.sh"
    local t0=$SECONDS
    set +e
    env "$@" "$run_in_vm" --script "$work/$name.sh" --out "$work/$name" --timeout "$tmo" \
      2>"$work/$name.harness.log"
    rc=$?
    set -e
    wall=$((SECONDS - t0))
    status=$(cut -d' ' -f1 "$work/$name/status" 2>/dev/null || echo none)
    echo "$name: exit $rc, status $status, ${wall} s"
  }

  run exit7 120 'echo to-stdout; echo to-stderr >&2; exit 7'
  check "the script's exit code comes back (7)" [ "$rc" -eq 7 ]
  check "status script-failed" [ "$status" = script-failed ]
  check "its stdout comes back" grep -qx to-stdout "$work/exit7/stdout"
  check "its stderr comes back" grep -qx to-stderr "$work/exit7/stderr"

  # A busy loop: a guest 'sleep' would not do, its virtual time is skipped (icount sleep=off).
  run timeout 30 'while :; do :; done'
  check "the timeout gives 124" [ "$rc" -eq 124 ]
  check "status timeout" [ "$status" = timeout ]
  check "the harness returns soon after the timeout (${wall} s <= 30 + 15)" [ "$wall" -le 45 ]

  run module 120 'exit 0' RTHS_HIL_FAULT=module
  check "a module that fails to load gives 121" [ "$rc" -eq 121 ]
  check "status module-failed" [ "$status" = module-failed ]

  run boot 120 'exit 0' RTHS_HIL_FAULT=boot
  check "a VM whose init cannot start gives 120" [ "$rc" -eq 120 ]
  check "status boot-failed" [ "$status" = boot-failed ]

  run crash 120 'echo c >/proc/sysrq-trigger; sleep 5; exit 0'
  check "a guest kernel panic while the script runs gives 123" [ "$rc" -eq 123 ]
  check "status vm-died" [ "$status" = vm-died ]

  set +e
  "$run_in_vm" --out "$work/usage" 2>"$work/usage.harness.log"
  rc=$?
  set -e
  check "a usage error gives 125" [ "$rc" -eq 125 ]

  if [ "$failures" -ne 0 ]; then echo "smoke --failure-modes: $failures check(s) failed"; exit 1; fi
  echo "smoke --failure-modes: all checks passed"
  exit 0
fi

# ---- the smoke test -----------------------------------------------------------------------------
cache_kdir="${RTHS_HIL_CACHE:-$HOME/.cache/rths-hil}/kernel/current"
[ -f "$cache_kdir/kernel.env" ] || { echo "smoke: no kernel cache: run $here/prepare.sh" >&2; exit 1; }
krel=$(sed -n 's/^KREL=//p' "$cache_kdir/kernel.env")

bin="$work/bin"
mkdir -p "$bin"
cc -O2 -Wall -Wextra -Werror -o "$bin/can_smoke" "$here/can_smoke.c"
cc -O2 -Wall -Wextra -Werror -o "$bin/lateness_probe" "$here/lateness_probe.c"
c++ -O2 -Wall -Wextra -Werror -std=c++17 -pthread -o "$bin/cxx_probe" "$here/cxx_probe.cpp"

# 64 frames: standard and extended IDs, 0 to 8 data bytes.
frames="$bin/frames.txt"
: >"$frames"
for i in $(seq 0 63); do
  if [ $((i % 2)) -eq 0 ]; then id=$(printf '%03X' $(( (i * 37 + 1) % 0x800 )))
  else id=$(printf '%08X' $(( (i * 2654435761) % 0x20000000 ))); fi
  data=""
  for ((b = 0; b < i % 9; b++)); do data+=$(printf '%02X' $(( (i * 7 + b * 31) % 256 ))); done
  printf '%s#%s\n' "$id" "$data" >>"$frames"
done

guest="$work/guest.sh"
cat >"$guest" <<'EOF'
set -eu -o pipefail
out=$RTHS_HIL_OUT
echo "kernel $(uname -r)"
/hil/lib/iproute2/ip -d link show vcan0 >"$out/ip_link.txt"
nframes=$(wc -l </hil/bin/frames.txt)

# can-utils: candump records what cansend sends.
timeout 30 candump -L -n "$nframes" vcan0 >"$out/candump.log" &
dump=$!
sleep 1
while read -r frame; do cansend vcan0 "$frame"; done </hil/bin/frames.txt
wait "$dump"
echo "candump: $(wc -l <"$out/candump.log") frames"

# Raw CAN sockets from our own program.
can_smoke vcan0 /hil/bin/frames.txt "$out/can_smoke_received.txt"

# A C++ program (libstdc++, pthreads).
cxx_probe "$out/cxx_probe.txt"

# Wake-up lateness at 2048 Hz for 2 s: a real-time thread, then an ordinary process.
lateness_probe 2048 2 "$out/lateness_samples.txt" | tee "$out/lateness.json"
lateness_probe --other 2048 2 | tee "$out/lateness_other.json"

# /tmp is writable; the monotonic clock is there.
echo tmp-ok >/tmp/probe && cat /tmp/probe
cat /proc/uptime
EOF

echo "smoke: running the guest script in the VM"
out="$work/out"
set +e
"$run_in_vm" --files "$bin/can_smoke" "$bin/lateness_probe" "$bin/cxx_probe" "$frames" \
  /usr/bin/cansend /usr/bin/candump --script "$guest" --out "$out" --timeout 300
rc=$?
set -e
echo "smoke: run-in-vm exit $rc; guest stdout:"
sed 's/^/  | /' "$out/stdout" 2>/dev/null || true
if [ -s "$out/stderr" ]; then echo "smoke: guest stderr:"; sed 's/^/  | /' "$out/stderr"; fi

echo "smoke: checks on the host"
check "run-in-vm exited 0" [ "$rc" -eq 0 ]
check "status ok" grep -q '^ok ' "$out/status"
check "the guest ran Debian's kernel $krel" grep -qx "kernel $krel" "$out/stdout"
check "vcan0 is a CAN link (iproute2 in the guest)" grep -q 'link/can' "$out/files/ip_link.txt"
check "candump received exactly the 64 frames cansend sent" \
  diff <(awk '{ print $3 }' "$out/files/candump.log") "$frames"
check "can_smoke received exactly the 64 frames it sent (raw CAN sockets)" \
  diff "$out/files/can_smoke_received.txt" "$frames"
check "the C++ probe ran (threads, exception, /tmp, steady_clock)" \
  grep -q '^cxx_probe ok ' "$out/files/cxx_probe.txt"
check "the lateness probe took 4096 samples as SCHED_FIFO" \
  grep -q '"samples": 4096, "policy": "SCHED_FIFO",' "$out/files/lateness.json"
check "and 4096 as an ordinary process" \
  grep -q '"samples": 4096, "policy": "SCHED_OTHER, default timer slack",' "$out/files/lateness_other.json"
# shellcheck disable=SC2016  # an awk program
check "4096 lateness samples, none negative" \
  awk 'BEGIN { n = 0; bad = 0 } { n++; if ($1 < 0) bad++ } END { exit !(n == 4096 && bad == 0) }' \
    "$out/files/lateness_samples.txt"
check "/tmp is writable" grep -qx tmp-ok "$out/stdout"

echo "smoke: lateness in the VM (icount shift=1,sleep=off), virtual time:"
echo "  $(cat "$out/files/lateness.json" 2>/dev/null)"
echo "  $(cat "$out/files/lateness_other.json" 2>/dev/null)"
echo "smoke: timing (host wall clock, seconds since qemu started):"
sed 's/^/  /' "$out/timing.txt"
if [ "$failures" -ne 0 ]; then echo "smoke: $failures check(s) failed"; exit 1; fi
echo "smoke: all checks passed"
