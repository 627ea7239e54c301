#!/usr/bin/env bash
# Runs a shell script inside a qemu VM with Debian's kernel and a vcan0 CAN interface up, and
# brings its results back. See README.md beside this file. Run prepare.sh once first.
#
#   run-in-vm.sh --files FILE... --script GUEST_SCRIPT --out HOST_DIR
#                [--timeout SECONDS] [--mem MIB] [--modules MODULE...] [--verbose]
#                [--mode auto|vm|native]
# --mode (or RTHS_HIL_MODE): native runs the script right here, on this machine's kernel, when it
# has a CAN interface vcan0 that is up (or, as root, can make one: modprobe vcan); vm always boots
# the VM; auto (the default) takes native when it can. Scripts find the listed files in
# $RTHS_HIL_FILES (/hil/bin in the VM, a staging folder natively) and write results to $RTHS_HIL_OUT.
#
# Exit status: the guest script's own exit status when it ran to its end; otherwise
#   120 the VM did not boot (the guest's init never started)
#   121 a kernel module failed to load in the guest
#   122 the guest's setup failed (mounts, vcan0, the 9p shared folder), or the results could
#       not be copied back
#   123 the VM died while the script ran (kernel panic, out of memory, ...)
#   124 the timeout hit (qemu was killed)
#   125 a harness error (usage, cache not prepared, qemu could not start)
# HOST_DIR/status says which, in one word and a message, so guest exit codes 120-125 stay readable.
# shellcheck source-path=SCRIPTDIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=lib.sh
. "$here/lib.sh"

readonly EXIT_BOOT=120 EXIT_MODULE=121 EXIT_SETUP=122 EXIT_DIED=123 EXIT_TIMEOUT=124 EXIT_HARNESS=125
# The kernel modules every guest loads (their dependencies come from modules.dep).
readonly BASE_MODULES=(can can-raw vcan virtio_pci 9pnet_virtio 9p)

prog=run-in-vm
say() { printf '%s: %s\n' "$prog" "$*" >&2; }
die() { say "error: $*"; exit "$EXIT_HARNESS"; }
usage() { awk 'NR > 1 && /^# shellcheck/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }

# ---- arguments ----------------------------------------------------------------------------------
files=() extra_modules=() script="" out="" timeout_s=300 mem=512 verbose=0 mode=${RTHS_HIL_MODE:-auto}
while [ $# -gt 0 ]; do
  case "$1" in
    --files)
      shift
      while [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; do files+=("$1"); shift; done ;;
    --modules)
      shift
      while [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; do extra_modules+=("$1"); shift; done ;;
    --script)  [ $# -ge 2 ] || die "--script needs a file"; script=$2; shift 2 ;;
    --out)     [ $# -ge 2 ] || die "--out needs a directory"; out=$2; shift 2 ;;
    --timeout) [ $# -ge 2 ] || die "--timeout needs seconds"; timeout_s=$2; shift 2 ;;
    --mem)     [ $# -ge 2 ] || die "--mem needs MiB"; mem=$2; shift 2 ;;
    --verbose) verbose=1; shift ;;
    --mode)    [ $# -ge 2 ] || die "--mode needs auto, vm or native"; mode=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown argument: $1" ;;
  esac
done
[ -n "$script" ] || die "--script is required"
[ -n "$out" ] || die "--out is required"
[ -f "$script" ] || die "no such script: $script"
if ! [[ "$timeout_s" =~ ^[0-9]+$ ]] || [ "$timeout_s" -eq 0 ]; then
  die "--timeout must be a positive integer"
fi
if ! [[ "$mem" =~ ^[0-9]+$ ]] || [ "$mem" -lt 64 ]; then
  die "--mem must be an integer number of MiB >= 64"
fi

case "$mode" in auto|vm|native) ;; *) die "--mode must be auto, vm or native (got '$mode')" ;; esac

# ---- native: this kernel has vcan ---------------------------------------------------------------
host_vcan_up() {
  local ipcmd
  ipcmd=$(command -v ip || true)
  [ -n "$ipcmd" ] || return 1
  if ! "$ipcmd" link show vcan0 >/dev/null 2>&1; then
    [ "$(id -u)" -eq 0 ] || return 1
    modprobe vcan 2>/dev/null || true
    "$ipcmd" link add dev vcan0 type vcan 2>/dev/null || return 1
  fi
  "$ipcmd" link show vcan0 2>/dev/null | grep -q "state UP\|,UP" && return 0
  [ "$(id -u)" -eq 0 ] && "$ipcmd" link set vcan0 up 2>/dev/null
}
run_native() {
  mkdir -p "$out"
  rm -rf "$out/files" "$out/stdout" "$out/stderr" "$out/exit_code" "$out/status" "$out/timing.txt" "$out/native"
  mkdir -p "$out/files" "$out/native/bin" "$out/native/tmp"
  local spec src dest rel
  for spec in "${files[@]}"; do
    src=${spec%%=*}
    if [ "$src" != "$spec" ]; then dest=${spec#*=}; else dest=/hil/bin/$(basename "$src"); fi
    [ -e "$src" ] || die "no such file: $src"
    case "$dest" in
      /hil/bin/*) rel=${dest#/hil/bin/} ;;
      *) die "native mode stages files under \$RTHS_HIL_FILES only; $spec names another guest path (use --mode vm)" ;;
    esac
    mkdir -p "$(dirname "$out/native/bin/$rel")"
    cp -a "$src" "$out/native/bin/$rel"
  done
  local t0 rc
  t0=$EPOCHREALTIME
  set +e
  ( cd "$out/native/tmp" && RTHS_HIL_OUT="$(cd "$out/files" && pwd)" RTHS_HIL_FILES="$(cd "$out/native/bin" && pwd)" \
      PATH="$(cd "$out/native/bin" && pwd):$PATH" TMPDIR="$(pwd)" \
      timeout -k 5 "$timeout_s" sh "$(realpath "$script")" >"$out/stdout" 2>"$out/stderr" )
  rc=$?
  set -e
  printf 'native_script_s %s\n' "$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }')" >"$out/timing.txt"
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    printf 'timeout native: timeout after %s s; the script was killed\n' "$timeout_s" >"$out/status"
    say "timeout: the native script was killed after $timeout_s s"
    exit "$EXIT_TIMEOUT"
  fi
  printf '%s\n' "$rc" >"$out/exit_code"
  if [ "$rc" -eq 0 ]; then printf 'ok native: script exited 0\n' >"$out/status"; else printf 'script-failed native: script exited %s\n' "$rc" >"$out/status"; fi
  say "native run on this kernel's vcan0: script exited $rc ($(sed -n 's/^native_script_s //p' "$out/timing.txt") s)"
  exit "$rc"
}
if [ "$mode" = native ] || { [ "$mode" = auto ] && host_vcan_up; }; then
  [ "$mode" = auto ] || host_vcan_up || die "--mode native: this kernel has no usable vcan0 (modprobe vcan; ip link add dev vcan0 type vcan; ip link set vcan0 up)"
  run_native
fi

qemu=${RTHS_HIL_QEMU:-qemu-system-x86_64}
command -v "$qemu" >/dev/null || die "$qemu not found: run $here/prepare.sh"
command -v cpio >/dev/null || die "cpio not found: run $here/prepare.sh"
busybox=/bin/busybox
[ -x "$busybox" ] || die "no $busybox (busybox-static): run $here/prepare.sh"
case "$(LC_ALL=C ldd "$busybox" 2>&1 || true)" in
  *"=>"*) die "$busybox is not the static one (busybox-static): run $here/prepare.sh" ;;
esac

cache=$(hil_cache_dir)
kdir="$cache/kernel/current"
[ -f "$kdir/.complete" ] || die "no kernel in $cache/kernel: run $here/prepare.sh"
krel=$(sed -n 's/^KREL=//p' "$kdir/kernel.env")
kernel="$kdir/vmlinux"   # uncompressed, booted through PVH; else the bzImage
[ -f "$kernel" ] || kernel="$kdir/vmlinuz"
[ -n "$krel" ] || die "$kdir/kernel.env has no KREL"

# ---- what goes into the initramfs ---------------------------------------------------------------
t_build0=$EPOCHREALTIME
work=$(mktemp -d "${TMPDIR:-/tmp}/rths-hil.XXXXXX")
qpid="" grace_pid=""
# shellcheck disable=SC2317  # run by the trap
cleanup() {
  if [ -n "$grace_pid" ]; then kill "$grace_pid" 2>/dev/null || true; fi
  if [ -n "$qpid" ] && kill -0 "$qpid" 2>/dev/null; then
    kill -TERM "$qpid" 2>/dev/null || true
    sleep 1
    kill -KILL "$qpid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'say "interrupted"; exit "$EXIT_HARNESS"' INT TERM

declare -A src_of=()   # guest path -> host file
add() {   # add HOST_FILE GUEST_PATH
  local src=$1 dest=$2
  [[ "$dest" = /* ]] || die "guest path must be absolute: $dest"
  if [ -n "${src_of[$dest]:-}" ] && [ "${src_of[$dest]}" != "$src" ] \
     && ! cmp -s "${src_of[$dest]}" "$src"; then
    die "two different files for $dest: ${src_of[$dest]} and $src"
  fi
  src_of[$dest]=$src
}
is_elf() { local magic=""; LC_ALL=C read -r -n 4 magic <"$1" || true; [ "$magic" = $'\x7fELF' ]; }
add_with_libs() {   # add_with_libs HOST_FILE GUEST_PATH: the file and, for ELF, its shared libraries
  local src=$1 dest=$2 line lib
  add "$src" "$dest"
  is_elf "$src" || return 0
  local lddout
  if ! lddout=$(LC_ALL=C ldd "$src" 2>&1); then
    case "$lddout" in
      *"not a dynamic executable"*|*"statically linked"*) return 0 ;;
      *) die "ldd $src failed: $lddout" ;;
    esac
  fi
  while IFS= read -r line; do
    case "$line" in
      *"=> not found"*) die "$src needs a library that is not found: ${line%%=>*}" ;;
      *"=> /"*) lib=${line#*=> }; lib=${lib%% (*} ;;
      *"statically linked"*) continue ;;
      *) lib=${line#"${line%%[![:space:]]*}"}; lib=${lib%% (*}   # the dynamic loader: /lib64/ld-...
         [[ "$lib" = /* ]] || continue ;;                         # linux-vdso.so.1
    esac
    add "$lib" "$lib"
  done <<<"$lddout"
}

gen="$work/gen"
mkdir -p "$gen"
add_with_libs "$busybox" /usr/bin/busybox

# The listed files: FILE goes to /hil/bin/<name>; FILE=/guest/path puts it there instead.
# A directory goes there with everything under it.
for spec in "${files[@]}"; do
  src=${spec%%=*}
  if [ "$src" != "$spec" ]; then dest=${spec#*=}; else dest=/hil/bin/$(basename "$src"); fi
  [ -e "$src" ] || die "no such file: $src"
  src=$(realpath "$src")
  if [ -d "$src" ]; then
    while IFS= read -r -d '' f; do
      add_with_libs "$f" "$dest/${f#"$src"/}"
    done < <(find -L "$src" -type f -print0)
  else
    add_with_libs "$src" "$dest"
  fi
done

# busybox's ip may not know 'type vcan'; iproute2's ip is the guest's fallback.
if [ -x /usr/sbin/ip ] || [ -x /sbin/ip ]; then
  iproute_ip=/usr/sbin/ip
  [ -x "$iproute_ip" ] || iproute_ip=/sbin/ip
  add_with_libs "$iproute_ip" /hil/lib/iproute2/ip
fi

# Kernel modules.
modules_txt=$(hil_module_closure "$kdir/modules.dep" "${BASE_MODULES[@]}" "${extra_modules[@]}" 2>"$work/badmods") \
  || die "not a module of kernel $krel: $(tr '\n' ' ' <"$work/badmods")"
: >"$gen/modules.load"
while IFS= read -r rel; do
  [ -f "$kdir/modules/$rel" ] \
    || die "module $rel is not in the cache: add it to guest_modules in prepare.sh and run it"
  add "$kdir/modules/$rel" "/lib/modules/$krel/$rel"
  printf '%s\n' "$rel" >>"$gen/modules.load"
done <<<"$modules_txt"

# Fault injection, to test the harness's own failure paths (smoke.sh --failure-modes).
fault=${RTHS_HIL_FAULT:-}
case "$fault" in
  "") ;;
  module) printf 'not a kernel module\n' >"$gen/bogus.ko"
          add "$gen/bogus.ko" "/lib/modules/$krel/hil-fault/bogus.ko"
          printf 'hil-fault/bogus.ko\n' >>"$gen/modules.load" ;;
  boot) ;;   # /init is left without its execute bit below: the kernel cannot start it
  *) die "unknown RTHS_HIL_FAULT=$fault (module|boot)" ;;
esac

cp "$script" "$gen/script.sh"
printf 'root:x:0:0:root:/tmp:/bin/sh\n' >"$gen/passwd"
printf 'root:x:0:\n' >"$gen/group"
printf '127.0.0.1 localhost\n::1 localhost\n' >"$gen/hosts"
cat >"$gen/init" <<EOF
#!/bin/sh
# The guest's init, written by run-in-vm.sh.
KREL=$krel
EOF
cat >>"$gen/init" <<'EOF'
/usr/bin/busybox --install -s
PATH=/hil/bin:/usr/sbin:/usr/bin:/sbin:/bin
export PATH
mark() { echo "RTHS-HIL: $*"; }
uptime_s() { read -r u _ </proc/uptime; echo "$u"; }
halt_vm() {
  sleep 0.2          # let the serial console drain (virtual time: no wall-clock cost)
  poweroff -f
  reboot -f
}
fail() {   # fail KIND MESSAGE: report on the console and power off
  kind=$1; shift
  mark "$kind $*"
  dmesg | tail -n 20
  halt_vm
}

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2>/dev/null || mount -t tmpfs -o mode=0755 dev /dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /dev/pts
mount -t tmpfs -o mode=1777 shm /dev/shm
mount -t tmpfs -o mode=1777 tmp /tmp
mount -t tmpfs -o mode=0755 run /run
hostname rths-hil
mark "init uptime=$(uptime_s)"

while read -r m; do
  insmod "/lib/modules/$KREL/$m" || fail module-failed "$m"
done </hil/modules.load
mark "modules-loaded uptime=$(uptime_s)"

ip link set lo up || fail setup-failed "ip link set lo up"
ipcmd=ip
if ! ip link add dev vcan0 type vcan 2>/dev/null; then
  ipcmd=/hil/lib/iproute2/ip
  [ -x "$ipcmd" ] || fail setup-failed "busybox ip cannot add a vcan link and iproute2's ip is absent"
  "$ipcmd" link add dev vcan0 type vcan || fail setup-failed "ip link add dev vcan0 type vcan"
fi
"$ipcmd" link set vcan0 up || fail setup-failed "ip link set vcan0 up"
[ "$(cat /sys/class/net/vcan0/operstate 2>/dev/null)" != down ] || fail setup-failed "vcan0 is down"
mark "vcan0-up via=$ipcmd"

# The shared folder is mounted (and tested) now but used only after the script: with
# -icount sleep=off, a guest that idles waiting for host I/O (9p is served by qemu's worker
# threads) has its virtual clock jump to its next timer, seconds ahead. So the script reads and
# writes RAM only (tmpfs), and its results are copied out once it has ended.
mkdir -p /hil/share
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 hilout /hil/share \
  || fail setup-failed "mount the 9p shared folder"
mkdir -p /hil/share/files || fail setup-failed "write to the 9p shared folder"
mkdir -p /hil/out /run/hil

RTHS_HIL_OUT=/hil/out RTHS_HIL_FILES=/hil/bin HOME=/tmp TMPDIR=/tmp
export RTHS_HIL_OUT RTHS_HIL_FILES HOME TMPDIR
cd /tmp
mark "script-start uptime=$(uptime_s)"
/bin/sh /hil/script.sh </dev/null >/run/hil/stdout 2>/run/hil/stderr
rc=$?
mark "script-end rc=$rc uptime=$(uptime_s)"
cd /
if cp /run/hil/stdout /run/hil/stderr /hil/share/ && cp -R /hil/out/. /hil/share/files/ \
   && echo "$rc" >/hil/share/exit_code && sync; then
  mark "results-copied"
else
  mark "results-failed copying the results to the 9p shared folder"
fi
umount /hil/share
halt_vm
EOF
if [ "$fault" = boot ]; then chmod 0644 "$gen/init"; else chmod 0755 "$gen/init"; fi
chmod 0644 "$gen/script.sh"
add "$gen/init" /init
add "$gen/script.sh" /hil/script.sh
add "$gen/modules.load" /hil/modules.load
add "$gen/passwd" /etc/passwd
add "$gen/group" /etc/group
add "$gen/hosts" /etc/hosts

# ---- the initramfs, cached by content hash ------------------------------------------------------
mapfile -t dests < <(printf '%s\n' "${!src_of[@]}" | LC_ALL=C sort)
manifest="$work/manifest"
{
  printf 'format 1\nharness %s\nkernel %s\n' \
    "$(sha256sum "${BASH_SOURCE[0]}" | cut -d' ' -f1)" "$(readlink "$kdir")"
  srcs=()
  for d in "${dests[@]}"; do srcs+=("${src_of[$d]}"); done
  mapfile -t modes < <(stat -L -c %a -- "${srcs[@]}")
  mapfile -t sums < <(sha256sum -- "${srcs[@]}")
  if [ ${#modes[@]} -ne ${#dests[@]} ] || [ ${#sums[@]} -ne ${#dests[@]} ]; then
    die "cannot hash the files"
  fi
  for i in "${!dests[@]}"; do
    sum=${sums[$i]#\\}
    printf '%s %s %s\n' "${dests[$i]}" "${modes[$i]}" "${sum:0:64}"
  done
} >"$manifest"
hash=$(sha256sum <"$manifest" | cut -d' ' -f1)
mkdir -p "$cache/initramfs"
initrd="$cache/initramfs/$hash.cpio"
if [ -f "$initrd" ]; then
  touch "$initrd"
  build_note="cached"
else
  root="$work/root"
  mkdir -p "$root"/{usr/bin,usr/sbin,usr/lib,usr/lib64,dev,proc,sys,tmp,run,etc,hil/bin,hil/share}
  for d in bin sbin lib lib64; do ln -s "usr/$d" "$root/$d"; done
  for d in "${dests[@]}"; do
    mkdir -p "$root$(dirname "$d")"
    cp -L --preserve=mode "${src_of[$d]}" "$root$d"
  done
  ln -s busybox "$root/usr/bin/sh"   # the other applets: 'busybox --install -s' in init

  # A first archive with /dev/console (a device node needs no root in a hand-written archive), so
  # that the kernel gives init a console; the kernel unpacks concatenated archives in order.
  newc() {   # newc NAME MODE(hex) RDEVMAJOR RDEVMINOR INO
    local name=$1 namesize=$(( ${#1} + 1 ))
    printf '070701%08X%08X%08X%08X%08X%08X%08X%08X%08X%08X%08X%08X%08X' \
      "$5" "0x$2" 0 0 1 0 0 0 0 "$3" "$4" "$namesize" 0
    printf '%s\0' "$name"
    head -c $(( (4 - (110 + namesize) % 4) % 4 )) /dev/zero
  }
  {
    newc dev 41ED 0 0 1          # directory, 0755
    newc dev/console 2180 5 1 2  # character device 5:1, 0600
    newc 'TRAILER!!!' 0 0 0 0
  } >"$work/console.cpio"
  (cd "$root" && find . -mindepth 1 | LC_ALL=C sort \
    | cpio -o -H newc -R 0:0 --reproducible --quiet) >"$work/root.cpio"
  cat "$work/console.cpio" "$work/root.cpio" >"$work/initrd.tmp"
  mv "$work/initrd.tmp" "$initrd.tmp.$$"
  mv "$initrd.tmp.$$" "$initrd"
  build_note="built"
  # Keep the 10 most recently used images.
  find "$cache/initramfs" -maxdepth 1 -name '*.cpio' -printf '%T@ %p\n' | sort -rn | tail -n +11 \
    | cut -d' ' -f2- | while IFS= read -r old; do rm -f "$old"; done
fi
t_build1=$EPOCHREALTIME
say "initramfs $build_note: $initrd ($(( $(stat -c %s "$initrd") / 1024 )) KiB, ${#dests[@]} files)"

# ---- the VM -------------------------------------------------------------------------------------
mkdir -p "$out"
out=$(realpath "$out")
rm -rf "$out/files" "$out/stdout" "$out/stderr" "$out/exit_code" "$out/console.log" \
       "$out/status" "$out/timing.txt" "$out/qemu.stderr"
mkdir -p "$out/files"

# mitigations=off and cryptomgr.notests: no page-table isolation and no crypto self-tests, which
# cost emulated time (the self-tests alone take 1.8 s of the guest's 3.2 s boot) and test nothing here.
# init=/init too: should /init fail, the kernel panics (and qemu exits) instead of falling back
# to an interactive /bin/sh on the console.
cmdline="console=ttyS0 panic=-1 rdinit=/init init=/init quiet mitigations=off cryptomgr.notests"
[ "$verbose" -eq 0 ] || cmdline=${cmdline/ quiet/}
cmdline="$cmdline ${RTHS_HIL_KERNEL_ARGS:-}"
# shellcheck disable=SC2054  # the commas are inside single qemu arguments
qemu_args=(
  -machine pc -accel tcg -cpu "${RTHS_HIL_QEMU_CPU:-qemu64}" -smp 1 -m "$mem"
  -icount shift=1,sleep=off          # deterministic virtual time: 2 ns per instruction, no idling
  -nographic -nodefaults -no-user-config -serial stdio -no-reboot
  -kernel "$kernel" -initrd "$initrd" -append "$cmdline"
  -virtfs "local,path=$out,mount_tag=hilout,security_model=none,id=hilout"
)
mkfifo "$work/console.fifo"
t0=$EPOCHREALTIME
timeout --signal=TERM --kill-after=5 "$timeout_s" "$qemu" "${qemu_args[@]}" \
  </dev/null >"$work/console.fifo" 2>"$out/qemu.stderr" &
qpid=$!

elapsed() { awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }'; }
declare -A at=()
script_rc="" fail_kind="" fail_msg="" vcan_via=""
{
  printf 'initramfs_%s_s %s\n' "$build_note" \
    "$(awk -v a="$t_build0" -v b="$t_build1" 'BEGIN { printf "%.3f", b - a }')"
  printf 'qemu_start_s 0.000\n'
} >"$out/timing.txt"
while IFS= read -r line || [ -n "$line" ]; do
  line=${line%$'\r'}
  printf '%s\n' "$line" >>"$out/console.log"
  [ "$verbose" -eq 0 ] || printf '[vm] %s\n' "$line" >&2
  case "$line" in
    *"RTHS-HIL: "*)
      marker=${line#*RTHS-HIL: }
      word=${marker%% *}
      [ -n "${at[$word]:-}" ] && continue
      at[$word]=$(elapsed)
      guest_up=$(sed -n 's/.*uptime=\([0-9.]*\).*/\1/p' <<<"$marker")
      printf '%s_s %s%s\n' "${word//-/_}" "${at[$word]}" "${guest_up:+ guest_uptime_s=$guest_up}" \
        >>"$out/timing.txt"
      case "$word" in
        module-failed|setup-failed|results-failed) fail_kind=$word; fail_msg=${marker#"$word"} ;;&
        vcan0-up) vcan_via=${marker#*via=} ;;
        script-end)
          script_rc=$(sed -n 's/.*rc=\([0-9]*\).*/\1/p' <<<"$marker") ;;
        results-copied|results-failed)
          # The guest powers off next; should it hang, do not wait for the whole timeout. (Not from
          # script-end: copying large results, e.g. the soak's 220 MB of logs, takes a while; a copy
          # that hangs ends at --timeout.)
          ( exec </dev/null >/dev/null 2>&1; sleep 20; kill -TERM "$qpid" ) &
          grace_pid=$! ;;
      esac ;;
  esac
done <"$work/console.fifo"
set +e
wait "$qpid"
qrc=$?
set -e
qpid=""
printf 'qemu_exit_s %s\n' "$(elapsed)" >>"$out/timing.txt"

status="" code=0 msg=""
if [ -n "$script_rc" ]; then
  file_rc=$(cat "$out/exit_code" 2>/dev/null || true)
  if [ -n "$file_rc" ] && [ "$file_rc" != "$script_rc" ]; then
    say "warning: exit code $file_rc in the shared folder, $script_rc on the console; using the console"
  fi
  code=$script_rc
  if [ "$code" -eq 0 ]; then status="ok"; else status="script-failed"; fi
  msg="guest script exited $code"
  [ "$qrc" -eq 0 ] || msg="$msg (qemu did not power off by itself: exit $qrc)"
  if [ "$fail_kind" = results-failed ] || [ -z "${at[results-copied]:-}" ]; then
    status="results-failed" code=$EXIT_SETUP
    msg="$msg, but its results were not copied to $out"
  fi
elif [ "$qrc" -eq 124 ] || [ "$qrc" -eq 137 ]; then
  status="timeout" code=$EXIT_TIMEOUT msg="timeout after ${timeout_s} s; qemu killed"
elif [ "$qrc" -ne 0 ]; then
  status="qemu-failed" code=$EXIT_HARNESS msg="qemu exited $qrc: $(tail -n 3 "$out/qemu.stderr" | tr '\n' ' ')"
elif [ -z "${at[init]:-}" ]; then
  status="boot-failed" code=$EXIT_BOOT msg="the VM did not boot: the guest's init never started"
elif [ "$fail_kind" = module-failed ]; then
  status="module-failed" code=$EXIT_MODULE msg="kernel module failed to load:$fail_msg"
elif [ "$fail_kind" = setup-failed ]; then
  status="setup-failed" code=$EXIT_SETUP msg="guest setup failed:$fail_msg"
else
  status="vm-died" code=$EXIT_DIED msg="the VM stopped before the script ended"
fi
printf '%s %s\n' "$status" "$msg" >"$out/status"
if [ "$status" = ok ] || [ "$status" = script-failed ]; then
  say "$msg; vcan0 via ${vcan_via:-?}; boot-to-script ${at[script-start]:-?} s, total $(sed -n 's/^qemu_exit_s //p' "$out/timing.txt") s (host wall clock)"
else
  say "$status: $msg"
  say "last console lines ($out/console.log):"
  tail -n 25 "$out/console.log" >&2 || true
fi
exit "$code"
