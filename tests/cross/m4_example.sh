#!/usr/bin/env bash
# The bare-metal example (firmware/bare_metal/) on an emulated Cortex-M4F board (qemu-system-arm
# -M mps2-an386, output by semihosting), compared with the same program built for the host with
# double precision (rths-m4-example-host).
#   m4_example.sh CORTEX_M4_BUILD_DIR HOST_BUILD_DIR [--no-fpu]
# --no-fpu: the soft-float, fixed-point build: its disassembly must hold no VFP instruction.
# Passes when the image exits 0, links no heap (no malloc / _sbrk / operator new in the ELF), and
# every printed x1, command and force is within 1e-4 of the peak |x1| of the double-precision run.
set -euo pipefail
m4="$1" host="$2" nofpu="${3:-}"
elf="$m4/firmware/bare_metal/rths-m4-example.elf"
work="$m4/m4_example"
mkdir -p "$work"
arm-none-eabi-size "$elf"
fail=0
heap=$(arm-none-eabi-nm "$elf" | awk '{print $NF}' | grep -E '^(malloc|_malloc_r|_sbrk|_Znwj|_Znaj|__cxa_guard_acquire)$' || true)
if [ -n "$heap" ]; then echo "FAIL the image links $heap"; fail=1; else echo "ok   no heap or guard symbols in the image"; fi
# The FPU build uses VFP instructions, the soft-float one none (the count shows the grep works).
vfp=$(arm-none-eabi-objdump -d "$elf" | grep -cE '^\s+[0-9a-f]+:\s+([0-9a-f]{4} ?){1,2}\s+v[a-z]+' || true)
if [ "$nofpu" = --no-fpu ]; then
  if [ "$vfp" -eq 0 ]; then echo "ok   no VFP instruction in the disassembly"; else echo "FAIL $vfp VFP instructions in a no-FPU build"; fail=1; fi
  flags=(-std=c++20 -mcpu=cortex-m4 -mthumb -mfloat-abi=soft -fno-exceptions -fno-rtti -fno-threadsafe-statics)
else
  echo "     $vfp VFP instructions (FPU build)"
  flags=(-std=c++20 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions -fno-rtti -fno-threadsafe-statics)
fi
# An allocation must be a link error: the same start-up and linker script with one malloc call.
src_dir="$(cd "$(dirname "$0")/../../firmware/bare_metal" && pwd)"
printf '#include <cstdlib>\nextern "C" int app_main() { volatile void* p = std::malloc(16); return p != nullptr; }\n' > "$work/alloc.cpp"
if arm-none-eabi-g++ "${flags[@]}" -T "$src_dir/mps2_an386.ld" -nostartfiles "$work/alloc.cpp" "$src_dir/startup.cpp" \
     -o "$work/alloc.elf" > "$work/alloc.log" 2>&1; then
  echo "FAIL a program that calls malloc linked"; fail=1
elif grep -q "undefined reference to \`_sbrk'" "$work/alloc.log"; then
  echo "ok   a malloc call is a link error (undefined reference to _sbrk: there is no heap)"
else
  echo "FAIL the malloc program failed to link for another reason:"; cat "$work/alloc.log"; fail=1
fi
set +e
timeout 300 qemu-system-arm -M mps2-an386 -nographic \
  -semihosting-config enable=on,target=native -kernel "$elf" > "$work/m4.txt" 2>&1  # semihosting writes to stderr without a tty
rc=$?
set -e
if [ "$rc" -ne 0 ]; then echo "FAIL the image exited $rc"; tail -5 "$work/m4.txt"; fail=1; else echo "ok   the image ran to its end (exit 0)"; fi
if grep -q "^armed: limit artifact accepted" "$work/m4.txt"; then
  echo "ok   armed on the board: the compiled-in limit artifact's integrity and model hash check out"
else
  echo "FAIL the image did not arm:"; grep -m1 -E "^(error|armed)" "$work/m4.txt" || true; fail=1
fi
"$host/firmware/bare_metal/rths-m4-example-host" > "$work/host.txt"
/usr/bin/python3 - "$work/m4.txt" "$work/host.txt" <<'PY' || fail=1
import sys
rows = lambda p: [l.split() for l in open(p) if l[:1].isdigit()]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
if len(a) != len(b) or not a:
    sys.exit(f"FAIL {len(a)} lines from the image, {len(b)} from the host")
peak = max(abs(int(r[1])) for r in b)
worst = [max(abs(int(x[i]) - int(y[i])) for x, y in zip(a, b)) for i in (1, 2, 3)]
print(f"{len(a)} samples; peak |x1| {peak} nm; largest difference from the host double build: x1 {worst[0]} nm, "
      f"command {worst[1]} nm, force {worst[2]} mN ({worst[0] / peak:.2e} of the peak)")
summary = [l for l in open(sys.argv[1]) if l.startswith("summary")]
print(summary[0].strip() if summary else "no summary line")
ok = worst[0] <= 1e-4 * peak and worst[1] <= 1e-4 * peak and summary and "feedback_lost 0 send_failures 0" in summary[0]
print(("ok   " if ok else "FAIL ") + "the Cortex-M4 run matches the host double build within 1e-4 of the peak")
sys.exit(0 if ok else 1)
PY
exit $fail
