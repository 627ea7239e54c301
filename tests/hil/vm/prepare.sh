#!/usr/bin/env bash
# Prepares the qemu VM harness of the HIL tests (run-in-vm.sh):
#   1. installs the Debian 12 packages it needs (apt-get only; idempotent, non-interactive);
#   2. fetches Debian's kernel package WITHOUT installing it on this machine (apt-get download +
#      dpkg-deb -x) and keeps its vmlinuz and the modules the guest needs (CAN, vcan, 9p/virtio)
#      in the cache, keyed by the kernel package and its version. A second run downloads nothing.
#
# Run it as root, through sudo, or as yourself (it then uses sudo for apt-get only).
# Cache: ${RTHS_HIL_CACHE:-$HOME/.cache/rths-hil}; through sudo, the invoking user's home is used
# and the cache is handed to that user, so that run-in-vm.sh run as that user finds it.
# shellcheck source-path=SCRIPTDIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=lib.sh
. "$here/lib.sh"

log() { printf 'prepare: %s\n' "$*"; }
die() { printf 'prepare: error: %s\n' "$*" >&2; exit 1; }

packages=(
  qemu-system-x86   # qemu-system-x86_64 (TCG with -icount: no KVM needed)
  busybox-static    # the guest's shell and tools
  cpio              # packs the initramfs
  kmod              # depmod: the kernel package ships no modules.dep
  xz-utils          # unpacks the kernel image for a direct (PVH) boot
  iproute2          # 'ip link add vcan0 type vcan' if busybox's ip cannot
  can-utils         # cansend / candump, used by smoke.sh inside the guest
  gcc g++ libc6-dev # smoke.sh compiles its probes with the host compiler
  valgrind          # valgrind_hil.sh: memcheck on rths-controller and rths-actuator in the guest
  libc6-dbg         # valgrind needs ld.so's symbols (strlen redirection), here in its debug file
)
# The kernel modules the guest loads, in any order (dependencies are added from modules.dep).
# can-bcm, can-gw and can-isotp are kept so later tests can load them with run-in-vm.sh --modules.
guest_modules=(can can-raw vcan can-bcm can-gw can-isotp virtio_pci 9pnet_virtio 9p)

as_root() {   # as_root COMMAND...: runs it as root (directly, or through sudo)
  if [ "$(id -u)" -eq 0 ]; then
    "$@"
  elif command -v sudo >/dev/null; then
    sudo DEBIAN_FRONTEND=noninteractive "$@"
  else
    die "$1 needs root, and this is not root and has no sudo"
  fi
}
export DEBIAN_FRONTEND=noninteractive

# ---- 1. packages --------------------------------------------------------------------------------
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
updated=0
if [ ${#missing[@]} -eq 0 ]; then
  log "all ${#packages[@]} packages already installed"
else
  log "installing ${missing[*]}"
  as_root apt-get update -qq
  updated=1
  as_root apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ---- 2. the kernel ------------------------------------------------------------------------------
cache_owner=""
if [ -z "${RTHS_HIL_CACHE:-}" ] && [ "$(id -u)" -eq 0 ] && [ -n "${SUDO_USER:-}" ] \
   && [ "${SUDO_USER}" != root ]; then
  user_home=$(getent passwd "$SUDO_USER" | cut -d: -f6)
  [ -n "$user_home" ] || die "cannot find the home of $SUDO_USER"
  cache="$user_home/.cache/rths-hil"
  cache_owner="$SUDO_USER"
else
  cache=$(hil_cache_dir)
fi
mkdir -p "$cache/kernel"

# linux-image-amd64 is a metapackage; the real package is its linux-image-<abi>-amd64 dependency.
resolve_kernel() {
  apt-cache depends linux-image-amd64 2>/dev/null \
    | awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9]/ { print $2; exit }'
}
kpkg=$(resolve_kernel)
if [ -z "$kpkg" ] && [ "$updated" -eq 0 ]; then
  log "linux-image-amd64 not in the package lists; running apt-get update"
  as_root apt-get update -qq
  updated=1
  kpkg=$(resolve_kernel)
fi
[ -n "$kpkg" ] || die "cannot resolve the package behind linux-image-amd64 (apt-cache depends)"
kpkgver=$(apt-cache show --no-all-versions "$kpkg" | awk '$1 == "Version:" { print $2; exit }')
[ -n "$kpkgver" ] || die "no version for $kpkg"
key="${kpkg}_${kpkgver//:/%}"
kdir="$cache/kernel/$key"

if [ -f "$kdir/.complete" ]; then
  log "kernel $kpkg $kpkgver already in $kdir"
else
  log "fetching $kpkg $kpkgver (not installed on this machine)"
  tmp=$(mktemp -d "$cache/kernel/.tmp.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  download() {
    # As root, apt's download sandbox user (_apt) cannot write into a private temp dir.
    local sandbox=()
    [ "$(id -u)" -ne 0 ] || sandbox=(-o APT::Sandbox::User=root)
    (cd "$tmp" && apt-get -qq "${sandbox[@]}" download "$kpkg=$kpkgver")
  }
  if ! download; then
    [ "$updated" -eq 0 ] || die "apt-get download $kpkg=$kpkgver failed"
    log "download failed; running apt-get update and trying again"
    as_root apt-get update -qq
    kpkg=$(resolve_kernel)
    kpkgver=$(apt-cache show --no-all-versions "$kpkg" | awk '$1 == "Version:" { print $2; exit }')
    key="${kpkg}_${kpkgver//:/%}"
    kdir="$cache/kernel/$key"
    download || die "apt-get download $kpkg=$kpkgver failed"
  fi
  deb=$(find "$tmp" -maxdepth 1 -name '*.deb' | head -n1)
  [ -n "$deb" ] || die "apt-get download left no .deb"
  dpkg-deb -x "$deb" "$tmp/x"

  moddirs=("$tmp"/x/lib/modules/*/)
  if [ ${#moddirs[@]} -ne 1 ] || [ ! -d "${moddirs[0]}" ]; then
    die "expected one lib/modules/<release> in $deb"
  fi
  mdir=${moddirs[0]%/}
  krel=${mdir##*/}
  [ -f "$tmp/x/boot/vmlinuz-$krel" ] || die "no boot/vmlinuz-$krel in $deb"

  out="$tmp/kernel"
  mkdir -p "$out/modules"
  cp "$tmp/x/boot/vmlinuz-$krel" "$out/vmlinuz"
  cp "$tmp/x/boot/config-$krel" "$out/config"
  # The uncompressed kernel, booted by qemu through its PVH entry point: this skips the
  # decompression of the bzImage inside the emulated CPU (about 3 s of each boot here).
  if grep -qx 'CONFIG_PVH=y' "$out/config" && grep -qx 'CONFIG_KERNEL_XZ=y' "$out/config"; then
    while IFS=: read -r off _; do
      tail -c +$((off + 1)) "$out/vmlinuz" | xz -dc --single-stream >"$out/vmlinux" 2>/dev/null || true
      [ "$(head -c 4 "$out/vmlinux" | od -An -tx1 | tr -d ' \n')" = 7f454c46 ] && break
      rm -f "$out/vmlinux"
    done < <(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$out/vmlinuz" || true)
  fi
  [ -f "$out/vmlinux" ] || log "no uncompressed kernel: the guest boots the bzImage (slower)"
  # modules.dep is made by depmod when a kernel is installed; make it for the extracted tree.
  depmod_bin=$(PATH="$PATH:/usr/sbin:/sbin" command -v depmod) || die "depmod not found (kmod)"
  "$depmod_bin" -b "$tmp/x" "$krel"
  [ -s "$mdir/modules.dep" ] || die "depmod made no modules.dep"
  cp "$mdir/modules.dep" "$mdir/modules.builtin" "$out/"

  # Each module and its modules.dep dependencies, dependencies first.
  loadable=()
  for m in "${guest_modules[@]}"; do
    if [ -n "$(hil_module_relpath "$mdir/modules.dep" "$m")" ]; then
      loadable+=("$m")
    elif grep -Eq "/${m//[-_]/[-_]}\.ko\$" "$mdir/modules.builtin"; then
      log "module $m is built into $krel"
    else
      die "module $m is neither in modules.dep nor built into $krel"
    fi
  done
  closure=$(hil_module_closure "$mdir/modules.dep" "${loadable[@]}") || die "module closure failed"
  mapfile -t order <<<"$closure"
  : >"$out/modules.load"
  for rel in "${order[@]}"; do
    mkdir -p "$out/modules/$(dirname "$rel")"
    # Debian 12 ships its modules uncompressed (CONFIG_MODULE_COMPRESS_NONE).
    case "$rel" in
      *.ko) cp "$mdir/$rel" "$out/modules/$rel" ;;
      *)    die "module file $rel is compressed; only plain .ko files are supported" ;;
    esac
    printf '%s\n' "$rel" >>"$out/modules.load"
  done
  {
    printf 'KPKG=%s\n' "$kpkg"
    printf 'KPKGVER=%s\n' "$kpkgver"
    printf 'KREL=%s\n' "$krel"
  } >"$out/kernel.env"

  rm -rf "$kdir"
  mv "$out" "$kdir"
  touch "$kdir/.complete"
  log "kernel $krel: vmlinuz and $(wc -l <"$kdir/modules.load") modules in $kdir"
  rm -rf "$tmp"
  trap - EXIT
fi
ln -sfn "$key" "$cache/kernel/current"
[ -z "$cache_owner" ] || chown -R "$cache_owner": "$cache"
log "ready: kernel $(sed -n 's/^KREL=//p' "$kdir/kernel.env"), cache $cache"
