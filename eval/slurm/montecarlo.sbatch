#!/usr/bin/env bash
# sirvio_mc on Slurm (docs/eval.md "Running on Slurm"); eval/slurm/submit.sh submits it twice:
#
#   sbatch --array=0-$((SHARDS-1)) montecarlo.sbatch shard OUT SHARDS CONFIG RUNS SEED [args]
#       task i runs `sirvio_mc --shard i/SHARDS --out OUT/shard-i` (one shard per task)
#   sbatch --dependency=afterok:<array job> montecarlo.sbatch merge OUT SHARDS [args]
#       runs `sirvio_mc merge OUT/merged OUT/shard-0 ... OUT/shard-(SHARDS-1)` and its report
#
# The binary is $SIRVIO_MC (submit.sh passes its absolute path). Nothing is overwritten: a
# shard folder of the same Monte Carlo is resumed (finished runs kept, a half-written run
# redone), one of another config or seed is refused, and an existing OUT/merged is refused.
# Resources per task: one core unless the sbatch command line says otherwise (pass
# --threads T to sirvio_mc together with sbatch's --cpus-per-task T).
#SBATCH --job-name=sirvio_mc
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

role=${1:?role shard|merge}
out=${2:?OUT}
shards=${3:?SHARDS}
shift 3
mc=${SIRVIO_MC:?SIRVIO_MC must name the sirvio_mc binary}

echo "sirvio_mc on $(hostname): job ${SLURM_JOB_ID:-?} role $role, started $(date -u +%FT%TZ)"
case "$role" in
  shard)
    config=${1:?CONFIG} runs=${2:?RUNS} seed=${3:?SEED}
    shift 3
    i=${SLURM_ARRAY_TASK_ID:?the shard role runs as a job array task}
    TIMEFORMAT="shard $i: %R s wall, %U s user, %S s sys"
    time "$mc" --config "$config" --runs "$runs" --seed "$seed" --shard "$i/$shards" \
      --out "$out/shard-$i" "$@"
    ;;
  merge)
    dirs=()
    for ((i = 0; i < shards; ++i)); do dirs+=("$out/shard-$i"); done
    TIMEFORMAT="merge: %R s wall, %U s user, %S s sys"
    time "$mc" merge "$out/merged" "${dirs[@]}" "$@"
    ;;
  *)
    echo "montecarlo.sbatch: unknown role '$role' (shard or merge)" >&2
    exit 2
    ;;
esac
echo "finished $(date -u +%FT%TZ)"
