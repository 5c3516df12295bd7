#!/usr/bin/env bash
# Builds the libFuzzer targets with clang++ (libFuzzer + ASan + UBSan) into
# <build_dir> and runs each for <seconds> from its seed corpus:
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

failed=0
summary=()
for t in "${targets[@]}"; do
  case "$t" in
    fuzz_protocol) seeds="$here/corpus" ;;
    fuzz_mlx90393_driver) seeds="$here/corpus_driver" ;;
    *) echo "fuzz: unknown target $t" >&2; exit 2 ;;
  esac
  bin="$build_dir/$t"
  corpus="$build_dir/corpus_$t"
  artifacts="$build_dir/artifacts_$t"
  log="$build_dir/$t.log"
  mkdir -p "$corpus" "$artifacts"
  echo "fuzz: building $bin ($(( ${#common[@]} + 1 )) sources)"
  nice "$cxx" -std=gnu++11 -O1 -g -fno-omit-frame-pointer -ffp-contract=off \
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -fno-exceptions -fno-rtti -DMEESO_BUILD_ID='"fuzz"' \
    -I "$fw/src/core" -I "$fw/native" "$here/$t.cpp" "${common[@]}" -o "$bin"
  # The seeds are copied so the run's discoveries never land in the repository.
  cp -n "$seeds"/* "$corpus/" 2>/dev/null || true
  echo "fuzz: running $t for ${seconds}s"
  set +e
  nice "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1
  rc=$?
  set -e
  grep -E "^#[0-9]+[[:space:]]+(DONE|INITED)|ERROR|SUMMARY|stat::number_of_executed_units|stat::peak_rss|Test unit written|deadly signal" "$log" || true
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t FAILED (exit $rc); see $log and $artifacts/" >&2
    summary+=("$t: FAILED after ${runs:-?} inputs")
    failed=1
  else
    summary+=("$t: ${runs:-?} inputs in ${seconds}s, 0 crashes")
  fi
done
for s in "${summary[@]}"; do echo "fuzz: $s"; done
exit $failed
