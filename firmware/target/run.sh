#!/usr/bin/env bash
# Cortex-M3 runs of the portable core under QEMU, against the same scenario
# runner built natively.
#
#   run.sh test  <target_build_dir> <native_build_dir>
#       builds both runners, runs every golden scenario (scenarios.cpp) on the
#       emulated Cortex-M3 (qemu-system-arm -M mps2-an385) and natively, and
#       requires the DAC code sequences (with the amplifier-enable line) and
#       the host bytes to be equal, and checks safety invariants on every edge
#       in both builds (|V| <= 3 V; 0 V and amplifier off from the second edge
#       after the sensor disappears). One line per scenario, then "N passed, M
#       failed"; exit 1 on any mismatch or violation.
#   run.sh bench <target_build_dir> <native_build_dir>
#       instructions per tick of Firmware::tick() on the emulated CPU (the
#       emulator's instructions excluded), background service() cost per
#       command line, and the core's flash / static RAM from an image without
#       emulator or scenario code. Last line:
#       instructions_per_tick_max=N mean=M flash_bytes=F ram_bytes=R
#
# Needs: arm-none-eabi-g++ (Debian gcc-arm-none-eabi + libnewlib-arm-none-eabi
# + libstdc++-arm-none-eabi-newlib), qemu-system-arm, g++.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
FW="$(cd "$HERE/.." && pwd)"
REPO="$(cd "$FW/.." && pwd)"

usage() {
  echo "usage: $0 test|bench <target_build_dir> <native_build_dir>" >&2
  exit 2
}
[ $# -eq 3 ] || usage
MODE="$1"
case "$MODE" in test|bench) ;; *) usage ;; esac
TDIR="$(mkdir -p "$2" && cd "$2" && pwd)"
NDIR="$(mkdir -p "$3" && cd "$3" && pwd)/target-runner"
mkdir -p "$NDIR"

for tool in arm-none-eabi-g++ arm-none-eabi-size qemu-system-arm g++; do
  command -v "$tool" >/dev/null || { echo "run.sh: '$tool' not found; run 'make apt' (see the Makefile's APT_PACKAGES)" >&2; exit 2; }
done

BUILD_ID="$(git -C "$REPO" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
# -icount shift=10: every instruction advances virtual time by 1024 ns, i.e.
# 25.6 SysTick counts at the machine's 25 MHz: fine resolution for counting.
ICOUNT_SHIFT=10
QEMU=(qemu-system-arm -M mps2-an385 -cpu cortex-m3 -nographic -monitor none -serial none
      -semihosting-config enable=on,target=native -icount "shift=$ICOUNT_SHIFT,align=off")

WARN=(-Wall -Wextra -Wshadow -Wdouble-promotion)
COMMON=(-std=gnu++11 -fno-exceptions -fno-rtti -ffp-contract=off -fno-fast-math -fno-threadsafe-statics
        "-DMEESO_BUILD_ID=\"$BUILD_ID\"" -I"$FW/src/core" -I"$FW/native" -I"$HERE")
ARM=(arm-none-eabi-g++ -mcpu=cortex-m3 -mthumb -Os -ffunction-sections -fdata-sections "${COMMON[@]}" "${WARN[@]}")
ARM_LD=(-nostartfiles --specs=nano.specs -Wl,--gc-sections -T "$HERE/link.ld")
HOST=(g++ -O2 "${COMMON[@]}" "${WARN[@]}")

CORE_SRC=("$FW"/src/core/*.cpp)
EMUL_SRC=("$FW/native/i2c_emul_bus.cpp" "$FW/native/mlx90393_emul.cpp")
RUNNER_SRC=("$HERE/scenario_runner.cpp" "$HERE/scenarios.cpp" "$HERE/scenario_board.cpp"
            "$HERE/runner_io.cpp" "$HERE/instr_counter.cpp" "$HERE/parts_bench.cpp" "$HERE/stack_probe.cpp")
ARM_RT_SRC=("$HERE/startup.cpp" "$HERE/semihost.cpp")

# compile <outdir> <compiler...> -- <sources...>: one object per source, in
# parallel; objects are named after the source's directory and file.
compile() {
  local out="$1"; shift
  local cc=()
  while [ "$1" != "--" ]; do cc+=("$1"); shift; done
  shift
  mkdir -p "$out"
  local pids=() objs=()
  for src in "$@"; do
    local obj="$out/$(basename "$(dirname "$src")")_$(basename "${src%.cpp}").o"
    objs+=("$obj")
    "${cc[@]}" -c "$src" -o "$obj" &
    pids+=($!)
  done
  local ok=1
  for p in "${pids[@]}"; do wait "$p" || ok=0; done
  [ $ok -eq 1 ] || { echo "run.sh: compilation failed in $out" >&2; exit 1; }
  OBJS=("${objs[@]}")
}

build_target_runner() {
  compile "$TDIR/obj" "${ARM[@]}" -- "${CORE_SRC[@]}" "${EMUL_SRC[@]}" "${RUNNER_SRC[@]}" "${ARM_RT_SRC[@]}"
  "${ARM[@]}" "${ARM_LD[@]}" -Wl,-Map,"$TDIR/scenario_runner.map" "${OBJS[@]}" -o "$TDIR/scenario_runner.elf"
}

build_native_runner() {
  compile "$NDIR/obj" "${HOST[@]}" -- "${CORE_SRC[@]}" "${EMUL_SRC[@]}" "${RUNNER_SRC[@]}"
  "${HOST[@]}" "${OBJS[@]}" -o "$NDIR/scenario_runner"
}

run_target() {
  rm -rf "$TDIR/out" && mkdir -p "$TDIR/out"
  # A hung image (a fault loop, a livelock) must not hang the build.
  (cd "$TDIR/out" && timeout 900 "${QEMU[@]}" -kernel "$TDIR/scenario_runner.elf") >"$TDIR/runner.log"
}

run_native() {
  rm -rf "$NDIR/out" && mkdir -p "$NDIR/out"
  (cd "$NDIR/out" && "$NDIR/scenario_runner") >"$NDIR/runner.log"
}

scenario_names() { sed -n 's/^scenario \([a-z0-9_]*\) ticks=.*/\1/p' "$1"; }

do_test() {
  echo "building: core + emulator + runner for cortex-m3 ($TDIR) and natively ($NDIR)"
  build_target_runner &
  local tp=$!
  build_native_runner
  wait $tp
  local trc=0 nrc=0
  run_target || trc=$?
  run_native || nrc=$?
  if [ $trc -ne 0 ]; then echo "FAIL: the QEMU run exited with $trc (log: $TDIR/runner.log)"; tail -5 "$TDIR/runner.log"; fi
  if [ $nrc -ne 0 ]; then echo "FAIL: the native run exited with $nrc (log: $NDIR/runner.log)"; tail -5 "$NDIR/runner.log"; fi
  local passed=0 failed=0
  local names
  names="$(scenario_names "$NDIR/runner.log")"
  [ -n "$names" ] || { echo "FAIL: the native runner reported no scenario"; failed=1; }
  for name in $names; do
    local ticks bytes verdict=PASS detail=""
    ticks=$(wc -l <"$NDIR/out/$name.dac")
    bytes=$(wc -c <"$NDIR/out/$name.tx")
    if [ ! -f "$TDIR/out/$name.dac" ] || [ ! -f "$TDIR/out/$name.tx" ]; then
      verdict=FAIL; detail=" no output from the QEMU run"
    else
      if ! cmp -s "$NDIR/out/$name.dac" "$TDIR/out/$name.dac"; then
        verdict=FAIL
        local first
        first=$({ cmp "$NDIR/out/$name.dac" "$TDIR/out/$name.dac" 2>&1 || true; } | sed -n 's/.*line \([0-9]*\).*/\1/p')
        detail=" DAC differs from tick $(( ${first:-1} - 1 )): native '$(sed -n "${first:-1}p" "$NDIR/out/$name.dac")' qemu '$(sed -n "${first:-1}p" "$TDIR/out/$name.dac")'"
      fi
      if ! cmp -s "$NDIR/out/$name.tx" "$TDIR/out/$name.tx"; then
        verdict=FAIL; detail="$detail host bytes differ ($({ cmp "$NDIR/out/$name.tx" "$TDIR/out/$name.tx" 2>&1 || true; } | head -1))"
      fi
    fi
    local log label
    for label in native qemu; do
      if [ $label = native ]; then log="$NDIR/runner.log"; else log="$TDIR/runner.log"; fi
      if grep -q "^scenario $name ticks=.*TOO_FEW_CODES" "$log"; then
        verdict=FAIL
        detail="$detail the output is stuck ($label): $(sed -n "s/^scenario $name ticks=.*\(distinct_codes=.*TOO_FEW_CODES([^)]*)\).*/\1/p" "$log")"
      fi
      if grep -q "^scenario $name ticks=.*SAFETY_VIOLATIONS" "$log"; then
        verdict=FAIL
        detail="$detail safety invariant violated ($label): $(sed -n "s/^scenario $name ticks=.*\(SAFETY.*\)/\1/p" "$log")"
      fi
    done
    local fnv codes
    fnv=$(sed -n "s/^scenario $name .*dac_fnv=\([0-9a-f]*\).*/\1/p" "$NDIR/runner.log")
    codes=$(sed -n "s/^scenario $name .*distinct_codes=\([0-9]*\).*/\1/p" "$NDIR/runner.log")
    if [ $verdict = PASS ]; then
      passed=$((passed + 1))
      echo "PASS $name: $ticks ticks, DAC sequence equal (fnv $fnv, $codes distinct codes), $bytes host bytes equal, safety invariants held"
    else
      failed=$((failed + 1))
      echo "FAIL $name:$detail"
    fi
  done
  [ $trc -eq 0 ] && [ $nrc -eq 0 ] || failed=$((failed + 1))
  echo "$passed passed, $failed failed"
  [ $failed -eq 0 ]
}

size_of() {  # prints "text data bss"
  arm-none-eabi-size "$1" | awk 'NR == 2 { print $1, $2, $3 }'
}

do_bench() {
  echo "building the cortex-m3 scenario runner and the size images ($TDIR)"
  build_target_runner
  compile "$TDIR/obj-size" "${ARM[@]}" -- "${CORE_SRC[@]}" "$HERE/size_image.cpp" "${ARM_RT_SRC[@]}"
  "${ARM[@]}" "${ARM_LD[@]}" -Wl,-Map,"$TDIR/size_image.map" "${OBJS[@]}" -o "$TDIR/size_image.elf"
  "${ARM[@]}" -DMEESO_SIZE_BASELINE "${ARM_LD[@]}" "$HERE/size_image.cpp" "${ARM_RT_SRC[@]}" -o "$TDIR/size_baseline.elf"
  run_target || { echo "FAIL: the QEMU run failed (log: $TDIR/runner.log)"; tail -5 "$TDIR/runner.log"; exit 1; }
  grep -E '^(calibration|bench |part |soft_float|adoption)' "$TDIR/runner.log"
  local total
  total=$(grep '^bench_total ' "$TDIR/runner.log") || { echo "FAIL: no bench_total line"; exit 1; }
  echo "$total"
  local tmax tmean smax smean
  tmax=$(sed -n 's/.* tick_max=\([0-9]*\).*/\1/p' <<<"$total")
  tmean=$(sed -n 's/.* tick_mean=\([0-9]*\).*/\1/p' <<<"$total")
  smax=$(sed -n 's/.* service_cmd_max=\([0-9]*\).*/\1/p' <<<"$total")
  smean=$(sed -n 's/.* service_cmd_mean=\([0-9]*\).*/\1/p' <<<"$total")
  read -r text data bss <<<"$(size_of "$TDIR/size_image.elf")"
  read -r btext bdata bbss <<<"$(size_of "$TDIR/size_baseline.elf")"
  local flash=$((text + data)) ram=$((data + bss))
  echo "service() per command line (informative): max=$smax mean=$smean instructions (includes any telemetry formatting in the same call)"
  echo "size image (core + stub board + startup + libgcc/newlib-nano it pulls in): text=$text data=$data bss=$bss"
  echo "baseline image (stub main + startup, no core): text=$btext data=$bdata bss=$bbss -> the core's own share: flash=$((flash - btext - bdata)) ram=$((ram - bdata - bbss))"
  echo "flash_bytes = text + data of the size image; ram_bytes = data + bss (static RAM; the stack is not included)"
  echo "stack below the scenario loop (tick + service + the emulator's frames under the driver): max $(sed -n 's/.* stack_bytes_max=\([0-9]*\).*/\1/p' <<<"$total") bytes (informative)"
  local verdict="within"
  if [ "$tmax" -gt 3000 ] || [ "$flash" -gt 40960 ] || [ "$ram" -gt 8192 ]; then verdict="OVER"; fi
  echo "budget (max 3000 instructions/tick, 40 KB flash, 8 KB RAM): $verdict"
  echo "instructions_per_tick_max=$tmax mean=$tmean flash_bytes=$flash ram_bytes=$ram"
}

if [ "$MODE" = test ]; then do_test; else do_bench; fi
