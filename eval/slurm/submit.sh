#!/usr/bin/env bash
# Submits a sharded sirvio_mc Monte Carlo to Slurm: a job array of SHARDS tasks, one shard
# each, then a merge-and-report job that starts only when every task succeeded.
#
#   eval/slurm/submit.sh CONFIG RUNS SEED OUT SHARDS [extra sirvio_mc args ...]
#
# e.g. eval/slurm/submit.sh config/experiments/montecarlo.yaml 100 1 /scratch/mc 20 --mode features
#
# Prints "array <id>" and "merge <id>" on stdout. Results: OUT/shard-<i>/ (each task's
# shard), OUT/merged/ (the merged Monte Carlo, summary.csv, summary.md, plots/), per-task
# logs OUT/logs/shard-<array id>_<i>.out and OUT/logs/merge-<id>.out.
# Environment:
#   SIRVIO_MC          the binary (default: build/apps/sirvio_mc of this checkout)
#   SIRVIO_SBATCH_ARGS more sbatch options for both jobs, e.g. "--partition=cpu --time=4:00:00"
#   SIRVIO_MERGE_ARGS  more sirvio_mc merge options, e.g. "--plots=false" without matplotlib
# A re-submission with the same arguments, once the earlier jobs have left the queue, resumes
# the shards (finished runs are kept; two live tasks of one shard would race on its runs); it
# is refused once OUT/merged exists.
set -euo pipefail

if [[ $# -lt 5 ]]; then
  echo "usage: $0 CONFIG RUNS SEED OUT SHARDS [extra sirvio_mc args ...]" >&2
  exit 2
fi
config=$1 runs=$2 seed=$3 out=$4 shards=$5
shift 5
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
mc=${SIRVIO_MC:-$repo/build/apps/sirvio_mc}

die() { echo "submit: $*" >&2; exit 1; }
[[ -x $mc ]] || die "no sirvio_mc binary at $mc (build it, or set SIRVIO_MC)"
[[ -f $config ]] || die "$config: config file not found"
[[ $runs =~ ^[1-9][0-9]*$ ]] || die "RUNS must be a positive integer, got '$runs'"
[[ $seed =~ ^[0-9]+$ ]] || die "SEED must be a non-negative integer, got '$seed'"
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "SHARDS must be a positive integer, got '$shards'"
((shards <= runs)) || die "SHARDS ($shards) > RUNS ($runs) would leave empty shards"
[[ ! -e $out/merged ]] ||
  die "$out/merged exists: this Monte Carlo is merged already (use another OUT)"
command -v sbatch >/dev/null || die "sbatch not found (on this machine: scripts/slurm-local.sh up)"

# The jobs may start in another working directory: every path they get is absolute.
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)
config=$(cd "$(dirname "$config")" && pwd)/$(basename "$config")
mc=$(cd "$(dirname "$mc")" && pwd)/$(basename "$mc")
read -r -a sbatch_args <<<"${SIRVIO_SBATCH_ARGS:-}"
read -r -a merge_args <<<"${SIRVIO_MERGE_ARGS:-}"

array=$(sbatch --parsable "${sbatch_args[@]}" --array="0-$((shards - 1))" \
  --job-name=sirvio_mc_shard --output="$out/logs/shard-%A_%a.out" \
  --export="ALL,SIRVIO_MC=$mc" \
  "$here/montecarlo.sbatch" shard "$out" "$shards" "$config" "$runs" "$seed" "$@")
array=${array%%;*}
merge=$(sbatch --parsable "${sbatch_args[@]}" --dependency="afterok:$array" \
  --job-name=sirvio_mc_merge --output="$out/logs/merge-%j.out" \
  --export="ALL,SIRVIO_MC=$mc" \
  "$here/montecarlo.sbatch" merge "$out" "$shards" "${merge_args[@]}")
merge=${merge%%;*}
echo "array $array"
echo "merge $merge"
