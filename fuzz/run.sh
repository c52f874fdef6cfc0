#!/usr/bin/env bash
# Runs the fuzz targets for a chosen time each and prints one table row per target (the table of
# docs/RELIABILITY.md): time, executions, coverage (libFuzzer's edges and features), corpus,
# crashes. The corpus each run grows (fuzz/corpus/<target>, not kept) starts from the minimised
# seeds kept in the repo (fuzz/seeds/<target>); with --minimise the run's corpus is minimised
# back into the seeds afterwards.
#
#   fuzz/run.sh [--jobs N] [--minimise] [SECONDS] [TARGET...]
#
# SECONDS defaults to 60; no TARGET means every target in fuzz/Cargo.toml. --jobs runs that many
# targets at once (default 1). Needs `cargo install cargo-fuzz`; a stable toolchain is enough
# (RUSTC_BOOTSTRAP=1 lets cargo fuzz pass its sanitizer flags).
set -euo pipefail
cd "$(dirname "$0")"

jobs=1
minimise=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs="$2"; shift 2 ;;
    --minimise) minimise=1; shift ;;
    *) break ;;
  esac
done
seconds="${1:-60}"
shift || true
if [[ $# -gt 0 ]]; then
  targets=("$@")
else
  mapfile -t targets < <(sed -n 's/^name = "\(.*\)"/\1/p' Cargo.toml | grep -v '^caustics-fuzz$')
fi

export RUSTC_BOOTSTRAP=1
cargo fuzz build -O >/dev/null
mkdir -p results

run_one() {
  local t="$1"
  mkdir -p "corpus/$t" "seeds/$t" "artifacts/$t"
  local started
  started=$(date +%s)
  local before
  before=$(find "artifacts/$t" -type f ! -name 'slow-unit-*' | wc -l)
  # -timeout: an input taking longer than 60 s (under the sanitizer, sharing the machine) is reported as a hang (a crash of its own);
  # -rss_limit_mb: one using more than 4 GiB as an out-of-memory failure.
  cargo fuzz run -O "$t" "corpus/$t" "seeds/$t" -- \
    -max_total_time="$seconds" -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="artifacts/$t/" >"results/$t.log" 2>&1 || true
  local after
  after=$(find "artifacts/$t" -type f ! -name 'slow-unit-*' | wc -l)
  echo "$((after - before))" >"results/$t.crashes"
  echo "$(($(date +%s) - started))" >"results/$t.time"
  grep -c '^Slowest unit' "results/$t.log" >"results/$t.slow" || true
}

running=0
for t in "${targets[@]}"; do
  run_one "$t" &
  running=$((running + 1))
  if [[ $running -ge $jobs ]]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

if [[ $minimise -eq 1 ]]; then
  for t in "${targets[@]}"; do
    rm -rf "seeds/$t.new" && mkdir -p "seeds/$t.new"
    # Inputs past 1 KiB cut to it: the seeds stay small.
    cargo fuzz run -O "$t" "seeds/$t.new" "corpus/$t" "seeds/$t" -- -merge=1 -max_len=1024 \
      >"results/$t.merge.log" 2>&1
    rm -rf "seeds/$t" && mv "seeds/$t.new" "seeds/$t"
  done
fi

echo "| target | time | executions | coverage (edges / features) | corpus | failures (crash, timeout, OOM) | slowest input |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for t in "${targets[@]}"; do
  log="results/$t.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  done_line=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$done_line")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$done_line")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$done_line")
  crashes=$(cat "results/$t.crashes")
  slowest=$(sed -n 's/^stat::slowest_unit_time_sec: *//p' "$log" | tail -1)
  took=$(cat "results/$t.time")
  echo "| \`$t\` | ${took} s | ${execs:-?} | ${cov:-?} / ${ft:-?} | ${corp:-?} | ${crashes} | ${slowest:-?} s |"
done
