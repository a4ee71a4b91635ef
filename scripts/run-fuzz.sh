#!/usr/bin/env bash
# Runs every libFuzzer harness of a SIRVIO_FUZZ build (make fuzz) for a fixed budget and
# prints, per harness, the executions, the coverage and the findings.
#   scripts/run-fuzz.sh BUILD_DIR [HARNESS...]
#   FUZZ_RUNS     executions per harness (default 1000000)
#   FUZZ_SECONDS  seconds per harness instead of FUZZ_RUNS, when set
# Each harness starts from test/fuzz/corpus/NAME and test/fuzz/regressions/NAME and grows
# its own copy in BUILD_DIR/fuzz/corpus/NAME (the seed folders are never written). A
# finding (crash, sanitizer report, broken invariant, timeout, leak, out of memory) is saved
# as BUILD_DIR/fuzz/findings/NAME/<kind>-<sha1>; the script exits 1 when there is any.
set -uo pipefail

build=${1:?usage: run-fuzz.sh BUILD_DIR [HARNESS...]}
shift
src=$(cd "$(dirname "$0")/.." && pwd)
runs=${FUZZ_RUNS:-1000000}
seconds=${FUZZ_SECONDS:-}
if [[ $# -gt 0 ]]; then
  harnesses=("$@")
else
  mapfile -t harnesses < "$build/fuzz_harnesses.txt"
fi
# Scratch files of the harnesses go to memory when it can.
[[ -d /dev/shm && -w /dev/shm ]] && export TMPDIR=/dev/shm

if [[ -n "$seconds" ]]; then budget=(-max_total_time="$seconds"); else budget=(-runs="$runs"); fi
summary=()
total_findings=0
for h in "${harnesses[@]}"; do
  [[ -z "$h" ]] && continue
  exe="$build/test/fuzz/fuzz_$h"
  [[ -x "$exe" ]] || { echo "run-fuzz: $exe is missing" >&2; exit 2; }
  work="$build/fuzz/corpus/$h"
  findings="$build/fuzz/findings/$h"
  log="$build/fuzz/$h.log"
  mkdir -p "$work" "$findings"
  seeds=("$src/test/fuzz/corpus/$h")
  [[ -d "$src/test/fuzz/regressions/$h" ]] && seeds+=("$src/test/fuzz/regressions/$h")
  echo "== fuzz_$h (${budget[*]})"
  start=$(date +%s)
  "$exe" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$work" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  edges=$(sed -n 's/.*(\([0-9]*\) inline 8-bit counters).*/\1/p' "$log" | head -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  corpus=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<< "$last")
  found=$(find "$findings" -type f | wc -l)
  if [[ $rc -ne 0 && $found -eq 0 ]]; then found=1; fi  # died without an artifact
  total_findings=$((total_findings + found))
  line=$(printf '%-24s %10s execs %6ss  cov %6s/%-6s  ft %6s  corpus %5s  findings %d' \
         "$h" "${execs:-?}" "$elapsed" "${cov:-?}" "${edges:-?}" "${ft:-?}" "${corpus:-?}" "$found")
  echo "$line"
  [[ $found -gt 0 ]] && { grep -m1 -E 'FUZZ FINDING|ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error' "$log"; ls "$findings"; }
  summary+=("$line")
done
echo
echo "== fuzz summary (cov: edges reached / instrumented edges; log: $build/fuzz/NAME.log)"
printf '%s\n' "${summary[@]}"
echo "findings: $total_findings"
[[ $total_findings -eq 0 ]]
