#!/usr/bin/env bash
# Runs each fuzz target of arm-dynamics's readers for a bounded time and says
# what it found: `arm-dynamics/fuzz/run.sh [SECONDS-PER-TARGET]` (default 60).
# Needs cargo-fuzz (`cargo install cargo-fuzz`); builds on stable with the
# sanitizer off (`-s none`). The seeds in corpus/ are copied to a scratch
# corpus, so a run never adds files to the repository; a crash is kept in
# artifacts/TARGET/ (ignored by git) and makes the script exit 1.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
targets=(params log)
cargo fuzz build -s none
status=0
for target in "${targets[@]}"; do
  work="$(mktemp -d)"
  cp -r "fuzz/corpus/${target}/." "${work}/"
  mkdir -p "fuzz/artifacts/${target}"
  log="$(mktemp)"
  if cargo fuzz run -s none "${target}" "${work}" -- \
      -max_total_time="${seconds}" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="fuzz/artifacts/${target}/" > "${log}" 2>&1; then
    found=0
  else
    found=1
    status=1
  fi
  # libFuzzer ends with "Done N runs in T second(s)".
  runs="$(grep -Eo 'Done [0-9]+ runs' "${log}" | grep -Eo '[0-9]+' | tail -1)"
  echo "${target}: ${runs:-0} executions in ${seconds} s, $( [ "${found}" = 0 ] && echo 'no finding' || echo "a finding: see fuzz/artifacts/${target}/ and ${log}" )"
  [ "${found}" = 0 ] && rm -f "${log}"
  rm -rf "${work}"
done
exit "${status}"
