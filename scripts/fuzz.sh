#!/usr/bin/env bash
# Runs the libFuzzer targets (fuzz/) one after another and prints, per target, executions, wall
# time and findings (crash, sanitizer report, leak, input over 5 s or allocation over 2 GiB).
#   scripts/fuzz.sh [--build DIR] [--configure] [--runs N] [--seconds S] [--work DIR] [target...]
# --configure builds DIR (default build-fuzz) with clang first. Each target stops at N
# executions or S seconds, whichever comes first (default 10^5 executions). Targets are named with or
# without the fuzz_ prefix; default: every fuzz_* program in DIR/fuzz. The committed corpus
# (fuzz/corpus/<target>) is copied to the work folder, which keeps what the run adds and its
# findings (<work>/findings/<target>/); the inputs of past findings (fuzz/regressions/<target>)
# run first. Exits 1 when anything was found.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-fuzz configure=0 limit=() work=""
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --configure) configure=1; shift ;;
    --runs) limit+=(-runs="$2"); shift 2 ;;
    --seconds) limit+=(-max_total_time="$2"); shift 2 ;;
    --work) work=$2; shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) targets+=("fuzz_${1#fuzz_}"); shift ;;
  esac
done
[ ${#limit[@]} -gt 0 ] || limit=(-runs=100000)
if [ "$configure" = 1 ]; then
  CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S . -B "$build" -DLOOKAROUND_FUZZ=ON \
    -DLOOKAROUND_BUILD_TESTS=OFF -DLOOKAROUND_BUILD_EXAMPLES=OFF -DLOOKAROUND_WITH_HDF5=ON \
    -DLOOKAROUND_NATIVE=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$build" -j2 --target lookaround_fuzz
fi
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$build"/fuzz/fuzz_*; do [ -x "$f" ] && targets+=("$(basename "$f")"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "fuzz.sh: no fuzz targets in $build/fuzz (use --configure)" >&2; exit 2; }
work=${work:-$build/fuzz-work}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

status=0
printf '%-16s %12s %9s %9s  %s\n' target executions seconds findings corpus
for t in "${targets[@]}"; do
  bin=$build/fuzz/$t
  [ -x "$bin" ] || { echo "fuzz.sh: $bin not built" >&2; status=1; continue; }
  mkdir -p "$work/corpus/$t" "$work/findings/$t"
  [ -d "fuzz/corpus/$t" ] && cp -n fuzz/corpus/"$t"/* "$work/corpus/$t/" 2>/dev/null || true
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  log=$work/$t.log
  # The inputs of past findings first, each once (fuzz/regressions/<target>/).
  if [ -d "fuzz/regressions/$t" ] &&
    ! "$bin" -timeout=5 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      -artifact_prefix="$work/findings/$t/" fuzz/regressions/"$t"/* >"$work/$t.regressions.log" 2>&1; then
    echo "$t: a past finding is back (fuzz/regressions/$t):" >&2
    grep -m3 -E '^==[0-9]+==ERROR|runtime error|ALARM|out-of-memory|deadly signal|Running: ' \
      "$work/$t.regressions.log" >&2 || true
    [ "$(find "$work/findings/$t" -type f | wc -l)" -gt 0 ] || touch "$work/findings/$t/regression"
  fi
  start=$(date +%s)
  rc=0
  "$bin" "${limit[@]}" "${dict[@]}" -timeout=5 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$work/findings/$t/" "$work/corpus/$t" >"$log" 2>&1 || rc=$?
  seconds=$(($(date +%s) - start))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$runs" ] || runs=$(sed -n 's/^#\([0-9]*\).*/\1/p' "$log" | tail -1)
  findings=$(find "$work/findings/$t" -type f | wc -l)
  [ "$rc" -eq 0 ] || [ "$findings" -gt 0 ] || findings=1  # died without an artifact
  printf '%-16s %12s %9s %9s  %s\n' "$t" "${runs:-?}" "$seconds" "$findings" \
    "$(find "$work/corpus/$t" -type f | wc -l) files"
  if [ "$findings" -gt 0 ]; then
    status=1
    grep -m1 -E '^==[0-9]+==ERROR|runtime error|ALARM|out-of-memory|deadly signal' "$log" >&2 || true
    echo "  log: $log  artifacts: $work/findings/$t/" >&2
  fi
done
exit $status
