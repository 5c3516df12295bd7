#!/usr/bin/env bash
# Builds the libFuzzer targets with clang++ (libFuzzer + ASan + UBSan) into
# <build_dir> and runs each for <seconds> from its seed corpus, side by side:
#   fuzz_protocol        host bytes into a virtual Due (corpus/)
#   fuzz_mlx90393_driver the firmware with its sensor behind a hostile bus (corpus_driver/)
# Exits non-zero if a fuzzer finds a crash, a sanitizer report or a broken
# invariant (see the .cpp files); the reproducer lands in <build_dir>/artifacts.
# Prints, per target, the number of inputs run.
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: $0 <build_dir> <seconds per target> [target ...]" >&2
  exit 2
fi
build_dir=$1
seconds=$2
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_protocol fuzz_mlx90393_driver)
here=$(cd "$(dirname "$0")" && pwd)
fw=$(dirname "$here")
cxx=${CXX_FUZZ:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "fuzz: $cxx not found; install clang and libclang-rt-14-dev (make apt)" >&2
  exit 2
fi
mkdir -p "$build_dir"
build_dir=$(cd "$build_dir" && pwd)

common=()
for f in "$fw"/src/core/*.cpp "$fw"/native/*.cpp; do
  case "$f" in */meeso_native_abi.cpp) continue ;; esac
  common+=("$f")
done

# Build every target first, then run them side by side (one process per
# target, FUZZ_PARALLEL=0 runs them one after the other): on two cores a
# one-hour run gives each target the whole hour.
for t in "${targets[@]}"; do
  case "$t" in
    fuzz_protocol | fuzz_mlx90393_driver) ;;
    *) echo "fuzz: unknown target $t" >&2; exit 2 ;;
  esac
  echo "fuzz: building $build_dir/$t ($(( ${#common[@]} + 1 )) sources)"
  nice "$cxx" -std=gnu++11 -O1 -g -fno-omit-frame-pointer -ffp-contract=off \
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -fno-exceptions -fno-rtti -DMEESO_BUILD_ID='"fuzz"' \
    -I "$fw/src/core" -I "$fw/native" "$here/$t.cpp" "${common[@]}" -o "$build_dir/$t"
done

run_one() {
  local t=$1 seeds
  case "$t" in
    fuzz_protocol) seeds="$here/corpus" ;;
    fuzz_mlx90393_driver) seeds="$here/corpus_driver" ;;
  esac
  local corpus="$build_dir/corpus_$t" artifacts="$build_dir/artifacts_$t" log="$build_dir/$t.log"
  mkdir -p "$corpus" "$artifacts"
  # The seeds are copied so the run's discoveries never land in the repository.
  cp -n "$seeds"/* "$corpus/" 2>/dev/null || true
  nice "$build_dir/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1
  echo $? >"$build_dir/$t.rc"
}

pids=()
for t in "${targets[@]}"; do
  rm -f "$build_dir/$t.rc"
  echo "fuzz: running $t for ${seconds}s (log: $build_dir/$t.log)"
  if [ "${FUZZ_PARALLEL:-1}" = 1 ]; then
    run_one "$t" &
    pids+=($!)
  else
    run_one "$t"
  fi
done
for p in "${pids[@]}"; do wait "$p" || true; done

failed=0
summary=()
for t in "${targets[@]}"; do
  log="$build_dir/$t.log"
  rc=$(cat "$build_dir/$t.rc" 2>/dev/null || echo 99)
  echo "--- $t"
  grep -E "^#[0-9]+[[:space:]]+(DONE|INITED)|ERROR|SUMMARY|stat::number_of_executed_units|stat::peak_rss|Test unit written|deadly signal" "$log" || true
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t FAILED (exit $rc); see $log and $build_dir/artifacts_$t/" >&2
    summary+=("$t: FAILED after ${runs:-?} inputs")
    failed=1
  else
    summary+=("$t: ${runs:-?} inputs in ${seconds}s, 0 crashes")
  fi
done
for s in "${summary[@]}"; do echo "fuzz: $s"; done
exit $failed
