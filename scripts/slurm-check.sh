#!/usr/bin/env bash
# `make slurm-check`: a sharded feature-level Monte Carlo through Slurm on the one-node cluster
# of scripts/slurm-local.sh, compared with the unsharded Monte Carlo of the same seed.
#
#   scripts/slurm-check.sh BUILD_DIR
#
# 1. brings the local cluster up (scripts/slurm-local.sh up);
# 2. submits CHECK_RUNS runs of seed CHECK_SEED in CHECK_SHARDS shards with eval/slurm/submit.sh
#    (the job array, then the merge-and-report job);
# 3. meanwhile runs the same Monte Carlo unsharded, outside Slurm;
# 4. waits for both jobs, requires every array task and the merge to be COMPLETED with exit
#    code 0, and compares the merge with the unsharded run: every run's estimate.csv,
#    errors.csv and trajectory.tum byte for byte (the files test/eval/monte_carlo_test.cc
#    compares; the others hold wall-clock timings), nees_v.csv byte for byte, and summary.csv
#    without its ms_per_frame column.
# Exit code 0 only if all of that holds. Output in BUILD_DIR/slurm-check/ (build output: every
# check starts it afresh).
set -euo pipefail

build=${1:?usage: $0 BUILD_DIR}
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "$build" && pwd)
mc=$build/apps/sirvio_mc
config=${CHECK_CONFIG:-$repo/config/experiments/montecarlo.yaml}
runs=${CHECK_RUNS:-8}
seed=${CHECK_SEED:-1}
shards=${CHECK_SHARDS:-4}
timeout=${CHECK_TIMEOUT:-1800}  # s to wait for the jobs
# The first 10 s (101 frames) of each MAHD descent, every estimator, no rendering.
mc_args=(--mode features --set sim.duration=10)
out=$build/slurm-check

die() { echo "slurm-check: FAIL: $*" >&2; exit 1; }
[[ -x $mc ]] || die "no $mc (build sirvio_mc first)"

bash "$repo/scripts/slurm-local.sh" up
eval "$(bash "$repo/scripts/slurm-local.sh" env)"
rm -rf "$out"
mkdir -p "$out"

echo "slurm-check: $(date -u +%FT%TZ), load: $(uptime | sed 's/.*load average: //')"
t0=$(date +%s)
ids=$(SIRVIO_MC=$mc bash "$repo/eval/slurm/submit.sh" "$config" "$runs" "$seed" "$out/sharded" \
  "$shards" "${mc_args[@]}")
array=$(awk '$1 == "array" {print $2}' <<<"$ids")
merge=$(awk '$1 == "merge" {print $2}' <<<"$ids")
echo "slurm-check: submitted $runs runs of seed $seed in $shards shards:" \
  "array job $array, merge job $merge (afterok:$array)"

echo "slurm-check: the unsharded reference meanwhile (log: $out/unsharded.log)"
TIMEFORMAT="unsharded: %R s wall, %U s user, %S s sys"
time nice -n 10 "$mc" --config "$config" --runs "$runs" --seed "$seed" --out "$out/unsharded" \
  "${mc_args[@]}" --plots=false >"$out/unsharded.log" 2>&1 ||
  die "the unsharded run failed: $(tail -n 5 "$out/unsharded.log")"

waited=0
while [[ -n $(squeue -h -j "$array,$merge" -o %i 2>/dev/null) ]]; do
  ((waited < timeout)) || die "jobs still queued after $timeout s: $(squeue -j "$array,$merge")"
  sleep 5
  waited=$((waited + 5))
done
t1=$(date +%s)

# One record per array task, then the merge.
states=$(scontrol -o show job "$array"; scontrol -o show job "$merge")
echo "slurm-check: jobs (all left the queue $((t1 - t0)) s after submission):"
bad=0
while read -r line; do
  [[ -n $line ]] || continue
  id=$(grep -o 'JobId=[0-9]*' <<<"$line" | head -n 1)
  task=$(grep -o 'ArrayTaskId=[0-9]*' <<<"$line" || true)
  state=$(grep -o 'JobState=[A-Z_]*' <<<"$line")
  code=$(grep -o ' ExitCode=[0-9:]*' <<<"$line")
  run=$(grep -o 'RunTime=[0-9:-]*' <<<"$line")
  start=$(grep -o 'StartTime=[^ ]*' <<<"$line")
  end=$(grep -o 'EndTime=[^ ]*' <<<"$line")
  echo "  $id ${task:-merge} $state$code $run $start $end"
  [[ $state == JobState=COMPLETED && $code == " ExitCode=0:0" ]] || bad=1
done <<<"$states"
for f in "$out"/sharded/logs/*.out; do grep -h -E '^(shard|merge) ?[0-9]*:' "$f" || true; done
((bad == 0)) || die "a job did not complete (logs: $out/sharded/logs/)"

a=$out/sharded/merged
b=$out/unsharded
compared=0
differ=0
same() {  # same FILE_A FILE_B: counts, reports a difference
  compared=$((compared + 1))
  if ! cmp -s "$1" "$2"; then
    echo "  DIFFER: $1 vs $2"
    differ=$((differ + 1))
  fi
}
estimators=$(sed -n 's/^estimators: //p' "$b/manifest.txt" | tr ',' ' ')
[[ -n $estimators ]] || die "no estimators in $b/manifest.txt"
for ((k = 0; k < runs; ++k)); do
  for e in $estimators; do
    for f in estimate.csv errors.csv trajectory.tum; do
      [[ -f $a/runs/$k/$e/$f ]] || die "missing $a/runs/$k/$e/$f"
      same "$a/runs/$k/$e/$f" "$b/runs/$k/$e/$f"
    done
  done
done
same "$a/manifest.txt" "$b/manifest.txt"
same "$a/config.yaml" "$b/config.yaml"
same "$a/nees_v.csv" "$b/nees_v.csv"
same <(cut -d, -f1-9 "$a/summary.csv") <(cut -d, -f1-9 "$b/summary.csv")
[[ $(ls "$a/runs") == "$(ls "$b/runs")" ]] ||
  die "the merged and unsharded run folders differ: $(ls "$a/runs") vs $(ls "$b/runs")"
echo "slurm-check: merged vs unsharded: $compared files compared, $differ differ"
((differ == 0)) || die "the merged Monte Carlo differs from the unsharded one"
echo "slurm-check: summary.csv of the merge ($a/summary.csv):"
cat "$a/summary.csv"
echo "slurm-check: PASS ($(date -u +%FT%TZ), load: $(uptime | sed 's/.*load average: //'))"
