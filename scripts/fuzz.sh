#!/usr/bin/env bash
# Fuzzes the parsers with libFuzzer: configures a clang build with FBSIM_FUZZ=ON
# (-fsanitize=fuzzer,address,undefined) into ${FBSIM_FUZZ_BUILD_DIR:-build-fuzz}, builds
# the fuzz targets, and runs each for a fixed budget on its seed corpus in fuzz/corpus/.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET ...]     (default 60 s; all targets)
#
# Targets: config, urdf, stewart_geometry (fuzz/fuzz_<target>.cpp). New inputs that reach
# new code go to <build>/corpus/<target>/ (the repository's seeds are read, not written);
# a crash, leak, hang (> 10 s per input) or out-of-memory (> 2 GB) is written to
# fuzz/crashes/<target>/ (gitignored). Keep a fixed finding in fuzz/regressions/<target>/:
# the normal build runs it in ctest (fuzz_regression.<target>).
# Environment: FBSIM_FUZZ_BUILD_DIR, FBSIM_JOBS (build jobs), FBSIM_FUZZ_ARGS (extra
# libFuzzer flags, e.g. "-max_len=65536").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBSIM_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${1:-60}"
shift || true
targets=("$@")
if (( ${#targets[@]} == 0 )); then targets=(config urdf stewart_geometry); fi

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev; see scripts/packages.txt)" >&2
  exit 1
fi

jobs="${FBSIM_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DFBSIM_FUZZ=ON -DFBSIM_BENCH=OFF -DFBSIM_WERROR=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

status=0
for target in "${targets[@]}"; do
  seeds="$root/fuzz/corpus/$target"
  work="$build/corpus/$target"
  crashes="$root/fuzz/crashes/$target"
  mkdir -p "$work" "$crashes"
  dict=()
  case "$target" in
    urdf) dict=(-dict="$root/fuzz/dict/urdf.dict") ;;
    *) dict=(-dict="$root/fuzz/dict/json.dict") ;;
  esac
  echo "fuzz: $target for ${seconds} s (seeds $seeds, corpus $work, crashes $crashes)"
  # shellcheck disable=SC2086
  if ! ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/fuzz/fuzz_$target" "$work" "$seeds" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 -artifact_prefix="$crashes/" ${FBSIM_FUZZ_ARGS:-}; then
    echo "fuzz: $target FOUND A PROBLEM: see $crashes/" >&2
    status=1
  fi
done
exit "$status"
