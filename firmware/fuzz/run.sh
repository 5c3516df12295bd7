#!/usr/bin/env bash
# Builds the protocol fuzzer with clang++ (libFuzzer + ASan + UBSan) into
# <build_dir> and runs it for <seconds> from the seed corpus in this folder.
# Exits non-zero if the fuzzer finds a crash, a sanitizer report or a broken
# invariant (see fuzz_protocol.cpp); the reproducer lands in <build_dir>.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 <build_dir> <seconds>" >&2
  exit 2
fi
build_dir=$1
seconds=$2
here=$(cd "$(dirname "$0")" && pwd)
fw=$(dirname "$here")
cxx=${CXX_FUZZ:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "fuzz: $cxx not found; install clang and libclang-rt-14-dev (make apt)" >&2
  exit 2
fi
mkdir -p "$build_dir/corpus" "$build_dir/artifacts"
build_dir=$(cd "$build_dir" && pwd)

sources=("$here/fuzz_protocol.cpp")
for f in "$fw"/src/core/*.cpp "$fw"/native/*.cpp; do
  case "$f" in */meeso_native_abi.cpp) continue ;; esac
  sources+=("$f")
done

bin="$build_dir/fuzz_protocol"
echo "fuzz: building $bin (${#sources[@]} sources)"
"$cxx" -std=gnu++11 -O1 -g -fno-omit-frame-pointer -ffp-contract=off \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -fno-exceptions -fno-rtti -DMEESO_BUILD_ID='"fuzz"' \
  -I "$fw/src/core" -I "$fw/native" "${sources[@]}" -o "$bin"

# The seeds are copied so the run's discoveries never land in the repository.
cp -n "$here"/corpus/* "$build_dir/corpus/" 2>/dev/null || true
echo "fuzz: running for ${seconds}s"
set +e
"$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
  -artifact_prefix="$build_dir/artifacts/" "$build_dir/corpus" 2>&1 | tee "$build_dir/fuzz.log" | \
  grep -E "^#[0-9]+[[:space:]]+(DONE|INITED)|ERROR|SUMMARY|stat::number_of_executed_units|stat::peak_rss|Test unit written|deadly signal"
rc=${PIPESTATUS[0]}
set -e
if [ "$rc" -ne 0 ]; then
  echo "fuzz: FAILED (exit $rc); see $build_dir/fuzz.log and $build_dir/artifacts/" >&2
  exit 1
fi
echo "fuzz: ok, no crash in ${seconds}s"
