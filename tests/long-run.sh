#!/usr/bin/env bash
# The reliability target of the streamed results: a 3000 s run at h = 1e-4 s (30 million
# communication steps) with a row at every point. Prints the peak resident memory and the wall
# time (env time -v), the size of results.csv, its row count and its last time.
# Usage: tests/long-run.sh [OUT_DIR] [STOP]   (defaults: out/long-run, 3000)
set -euo pipefail
out="${1:-out/long-run}"
stop="${2:-3000}"
runner="target/release/cosim-runner"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
env time -v "$runner" run --stop "$stop" --out "$out" >"$log" 2>&1 || status=$?
# Exit 1 is a check expected to hold that failed over the long horizon: the results are still
# written. Anything else is a failure of the run.
if [ "$status" -ne 0 ] && [ "$status" -ne 1 ]; then
    cat "$log" >&2
    exit "$status"
fi
grep -E "steps in|checks expected" "$log" || true
rss_kb="$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$log")"
wall="$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$log")"
bytes="$(stat -c %s "$out/results.csv")"
rows="$(($(wc -l <"$out/results.csv") - 1))"
last="$(tail -n 1 "$out/results.csv" | cut -d, -f1)"
echo "stop $stop s: peak resident memory $((rss_kb / 1024)) MB, wall time $wall, results.csv $((bytes / 1000000)) MB, $rows rows, last time $last s"
if [ "$rss_kb" -ge $((100 * 1024)) ]; then
    echo "peak resident memory is not below 100 MB" >&2
    exit 1
fi
