#!/usr/bin/env bash
# The bare-metal example (firmware/bare_metal/) on an emulated Cortex-M4F board (qemu-system-arm
# -M mps2-an386, output by semihosting), compared with the same program built for the host with
# double precision (rths-m4-example-host).
#   m4_example.sh CORTEX_M4_BUILD_DIR HOST_BUILD_DIR [--no-fpu]
# --no-fpu: the soft-float, fixed-point build: its disassembly must hold no VFP instruction.
# Passes when the image exits 0, links no heap (no malloc / _sbrk / operator new in the ELF), and
# every printed x1 and command is within 1e-4 (single-rate run) and 1e-3 (multi-rate run) of the
# peak |x1| of the double-precision run.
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
if [ "$(grep -c "^armed: limit artifact accepted" "$work/m4.txt")" -eq 2 ]; then
  echo "ok   armed on the board twice: the compiled-in single- and multi-rate limit artifacts' integrity, model hash and rates check out"
else
  echo "FAIL the image did not arm:"; grep -m1 -E "^(error|armed)" "$work/m4.txt" || true; fail=1
fi
"$host/firmware/bare_metal/rths-m4-example-host" > "$work/host.txt"
/usr/bin/python3 - "$work/m4.txt" "$work/host.txt" <<'PY' || fail=1
import sys
# The output holds two runs, each starting with a "loop:" line: single rate, then multi-rate.
def runs(path):
    out = []
    for line in open(path):
        if line.startswith("loop:"):
            out.append({"loop": line.strip(), "rows": [], "summary": ""})
        elif out and line[:1].isdigit():
            out[-1]["rows"].append(line.split())
        elif out and line.startswith("summary"):
            out[-1]["summary"] = line.strip()
    return out
a, b = runs(sys.argv[1]), runs(sys.argv[2])
# Bars, relative to the run's peak |x1|. Multi-rate is 1e-3: the float and double runs drift apart
# where rounding flips one LSB of the protocol's quantised force (2 mN), and at the integration step
# Delta t = 10 dt such a flip moves the numerical floor (Delta t / dt)^2 = 100 x more than at single
# rate. The host's own float build differs from its double build by as much (docs/cross-compiling.md).
bars = {"loop: substeps 1 target_latency_ticks 0": 1e-4, "loop: substeps 10 target_latency_ticks 4": 1e-3}
ok = len(a) == 2 and len(b) == 2 and [r["loop"] for r in a] == list(bars) and [r["loop"] for r in b] == list(bars)
for x, y in zip(a, b):
    if len(x["rows"]) != len(y["rows"]) or not x["rows"]:
        print(f"FAIL {x['loop']}: {len(x['rows'])} lines from the image, {len(y['rows'])} from the host"); ok = False; continue
    peak = max(abs(int(r[1])) for r in y["rows"])
    worst = [max(abs(int(p[i]) - int(q[i])) for p, q in zip(x["rows"], y["rows"])) for i in (1, 2, 3)]
    bar = bars.get(x["loop"], 0.0)
    good = (worst[0] <= bar * peak and worst[1] <= bar * peak and "state RUNNING" in x["summary"]
            and "feedback_lost 0 send_failures 0" in x["summary"])
    print(f"{x['loop']}: {len(x['rows'])} samples; peak |x1| {peak} nm; largest difference from the host double build: "
          f"x1 {worst[0]} nm, command {worst[1]} nm, force {worst[2]} mN ({worst[0] / peak:.2e} of the peak, bar {bar:g})")
    print(f"     {x['summary']}")
    ok = ok and good
print(("ok   " if ok else "FAIL ") + "both Cortex-M4 runs match the host double build (single rate within 1e-4, multi-rate 1e-3 of the peak)")
sys.exit(0 if ok else 1)
PY
exit $fail
