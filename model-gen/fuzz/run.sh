#!/usr/bin/env bash
# Builds the fuzz targets and runs each for a bounded time (default 60 s),
# then prints its executions and findings (exit 2 if one cannot run).
#
#   model-gen/fuzz/run.sh [seconds-per-target]
#
# libFuzzer runs in fork mode (-fork=1) with crashes, timeouts and OOMs
# ignored, so a finding does not end the run: each is written to
# artifacts/<target>/ (crash-*, timeout-*, oom-*) and counted here. The
# corpus grows in scratch/<target>/, copied afresh from the checked-in seeds
# in corpus/<target>/ at each run (scratch/ and artifacts/ are ignored by
# git), with the dictionary <target>.dict of the format's words. Stable
# Rust with `-s none` (no sanitizer); the exit status is 1 when any target
# has a finding.
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
targets=(topology formula)
status=0
for t in "${targets[@]}"; do
    rm -rf "scratch/$t" "artifacts/$t"
    mkdir -p "scratch/$t" "artifacts/$t"
    cp corpus/"$t"/* "scratch/$t/"
    log="artifacts/$t.log"
    # -timeout: one input taking more than 10 s is a finding (a hang);
    # -rss_limit_mb: more than 2 GB is a finding (an OOM).
    cargo fuzz run -s none "$t" "scratch/$t" -- \
        -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
        -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="artifacts/$t/" -dict="$t.dict" >"$log" 2>&1 || true
    execs=$(grep -oE '^#[0-9]+:' "$log" | tail -1 | tr -d '#:' || true)
    # No execution at all: the build (which `cargo fuzz run` does itself, with
    # the options of a run; a separate `cargo fuzz build` would build twice)
    # or libFuzzer failed.
    [ -n "$execs" ] || { tail -n 30 "$log"; exit 2; }
    findings=$(find "artifacts/$t" -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
    printf '%-10s %12s executions in %ss, %d findings\n' "$t" "${execs:-0}" "$seconds" "$findings"
    find "artifacts/$t" -type f | sort | sed 's/^/    /'
    [ "$findings" -eq 0 ] || status=1
done
exit $status
