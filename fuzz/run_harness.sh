#!/usr/bin/env bash
# One harness for a few seconds on its seeds (ctest's pose_fuzz_smoke_<name>, ./pose.sh fuzz):
#   fuzz/run_harness.sh HARNESS SECONDS SEED_DIR WORK_DIR
# New inputs go to WORK_DIR/corpus (the seed folder is only read), crashes to WORK_DIR/.
# Prints the executions reached (libFuzzer's final stats, or the replay driver's count).
set -uo pipefail
harness=$1 seconds=$2 seeds=$3 work=$4
mkdir -p "$work/corpus"
"$harness" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work/corpus" "$seeds" >"$work/last_run.log" 2>&1
rc=$?
grep -E 'stat::number_of_executed_units|replay driver|ERROR|SUMMARY|untyped|Test unit written' "$work/last_run.log"
if ((rc != 0)); then
  echo "$(basename "$harness"): exit $rc; the log: $work/last_run.log" >&2
  tail -40 "$work/last_run.log" >&2
fi
exit "$rc"
