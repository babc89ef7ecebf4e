#!/bin/sh
# A long fuzzing campaign: every harness (or the ones named) for SECONDS each (default 600),
# from its seed corpus, saved regressions and dictionary, in the ASan + UBSan build of .ci/test.
#
#   tests/fuzz/campaign.sh [SECONDS] [HARNESS ...]     e.g. tests/fuzz/campaign.sh 60 float planner
#
# A harness that stops on a finding is restarted for the rest of its time, so one campaign can
# keep several findings; each new crash input is copied to tests/fuzz/regressions/<name>/ as
# campaign-<sha1 prefix> (commit it with the fix, or with the oracle change, see README.md).
# The corpus grows in build/sanitize/tests/fuzz/campaign/<name>/ and is reused by the next run.
# Prints one summary line per harness: executions, final coverage and features, findings.
# HRMPLAN_FUZZ_SEED (default 20261216) seeds libFuzzer; HRMPLAN_FUZZ_BUILD the build directory.
set -eu
cd "$(dirname "$0")/../.."
each=${1:-600}
[ $# -gt 0 ] && shift
harnesses=${*:-scene plan robot numeric planner float}
build=${HRMPLAN_FUZZ_BUILD:-build/sanitize}
seed=${HRMPLAN_FUZZ_SEED:-20261216}

if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="${HRMPLAN_CLANG:-clang++-14}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DHRMPLAN_SANITIZE=address,undefined \
    -DHRMPLAN_BUILD_TESTS=ON -DHRMPLAN_BUILD_FUZZERS=ON
fi
targets=""
for name in $harnesses; do targets="$targets fuzz_$name"; done
# shellcheck disable=SC2086
cmake --build "$build" --target $targets

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
fdir=tests/fuzz
summary=""
for name in $harnesses; do
  bin="$build/tests/fuzz/fuzz_$name"
  corpus="$build/tests/fuzz/campaign/$name"
  artifacts="$build/tests/fuzz/campaign-artifacts/$name/"
  log="$build/tests/fuzz/campaign-$name.log"
  mkdir -p "$corpus" "$artifacts" "$fdir/regressions/$name"
  : > "$log"
  seeds="$fdir/regressions/$name"
  case $name in
    scene|plan) seeds="$seeds tests/data" ;;
    robot) seeds="$seeds python/hrmplan/data" ;;
    planner) seeds="$seeds python/hrmplan/data/scenes" ;;
  esac
  dict=""
  [ -f "$fdir/$name.dict" ] && dict="-dict=$fdir/$name.dict"
  start=$(date +%s)
  execs=0
  findings=0
  round=0
  while :; do
    left=$(( each - ($(date +%s) - start) ))
    [ "$left" -gt 0 ] || break
    round=$((round + 1))
    # shellcheck disable=SC2086
    if "$bin" -seed=$((seed + round)) -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
         -print_final_stats=1 -artifact_prefix="$artifacts" $dict "$corpus" $seeds > "$log.round" 2>&1; then
      :
    fi
    n=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log.round" | tail -n 1 | grep -o '[0-9]*$' || true)
    execs=$((execs + ${n:-0}))
    cat "$log.round" >> "$log"
    rm -f "$log.round"
    # Keep every new finding as a regression input (named by content, so reruns do not duplicate).
    for f in "$artifacts"*; do
      [ -f "$f" ] || continue
      h=$(sha1sum "$f" | cut -c1-12)
      dest="$fdir/regressions/$name/campaign-$h"
      if [ ! -f "$dest" ]; then
        cp "$f" "$dest"
        findings=$((findings + 1))
        echo "campaign: $name: new finding kept as $dest (from $f)"
      fi
      rm -f "$f"
    done
  done
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1 || true)
  line="$name: ${each} s, $execs executions, ${cov:-cov: ?}, $findings new finding(s), log $log"
  echo "campaign: $line"
  summary="$summary
$line"
done
echo "campaign summary (seed $seed):$summary"
