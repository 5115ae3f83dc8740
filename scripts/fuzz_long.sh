#!/usr/bin/env bash
# The long fuzz runs (nightly + cargo-fuzz): each target for RUNS executions (default 10^6), starting from the
# committed corpus (fuzz/corpus/<target>/, read only) and writing what it finds to fuzz/corpus-work/<target>/.
# Prints "target: Done N runs in S second(s)" per target; a crash stops with libFuzzer's report and the input in
# fuzz/artifacts/<target>/. RELIABILITY.md has the figures.
#   cargo install cargo-fuzz        # once
#   scripts/fuzz_long.sh [RUNS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS="${1:-1000000}"
shift || true
TARGETS=("${@:-scene wire replay fmi}")
# shellcheck disable=SC2206
TARGETS=(${TARGETS[*]})
for t in "${TARGETS[@]}"; do
  # The FMI target steps a flume: with trace-compares instrumentation its pair loop ran at 91 sequences/s,
  # dominated by __sanitizer_cov_trace_*cmp*; without it (its own target dir) ASan and edge coverage remain.
  build=()
  [ "$t" = fmi ] && build=(--no-trace-compares --target-dir fuzz/target-fmi)
  mkdir -p "fuzz/corpus-work/$t"
  cargo +nightly fuzz build "${build[@]}" "$t"
  start=$(date +%s)
  cargo +nightly fuzz run "${build[@]}" "$t" "fuzz/corpus-work/$t" "fuzz/corpus/$t" -- \
    -runs="$RUNS" -max_len=65536 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
    > "fuzz/corpus-work/$t.log" 2>&1 || { tail -40 "fuzz/corpus-work/$t.log"; exit 1; }
  end=$(date +%s)
  echo "$t: $(grep -E '^Done [0-9]+ runs' "fuzz/corpus-work/$t.log") (wall $((end - start)) s);" \
    "$(grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "fuzz/corpus-work/$t.log" | tr '\n' ' ')"
done
