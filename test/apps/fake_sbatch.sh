#!/usr/bin/env bash
# A stand-in for Slurm's sbatch, for test/apps/sirvio_mc_test.cc (make test has no Slurm;
# `make slurm-check` runs the real one). It runs the batch script at once, in the foreground,
# as Slurm would: every task of --array=0-N with SLURM_ARRAY_TASK_ID, SLURM_JOB_ID set,
# --output with %A %a %j, --export=ALL,NAME=value; a --dependency=afterok:ID job is not run
# when a task of ID failed. Prints the job id (--parsable's form); appends every call's
# arguments to $FAKE_SBATCH_LOG, whose line count numbers the jobs from 101.
set -euo pipefail

echo "$*" >>"$FAKE_SBATCH_LOG"
id=$(($(wc -l <"$FAKE_SBATCH_LOG") + 100))
tasks=("") output="slurm-%j.out" exports=() skip=0
while [[ $# -gt 0 && $1 == --* ]]; do
  case "$1" in
    --array=*)
      range=${1#--array=}
      tasks=()
      for ((i = ${range%-*}; i <= ${range#*-}; ++i)); do tasks+=("$i"); done
      ;;
    --output=*) output=${1#--output=} ;;
    --export=*) IFS=, read -r -a exports <<<"${1#--export=}" ;;
    --dependency=afterok:*) [[ -e $FAKE_SBATCH_LOG.failed-${1#--dependency=afterok:} ]] && skip=1 ;;
  esac
  shift
done
script=$1
shift
echo "$id"
((skip == 0)) || exit 0
for task in "${tasks[@]}"; do
  log=${output//%A/$id}
  log=${log//%a/$task}
  log=${log//%j/$id}
  (
    for e in "${exports[@]}"; do [[ $e == *=* ]] && export "${e?}"; done
    export SLURM_JOB_ID=$id
    [[ -z $task ]] || export SLURM_ARRAY_TASK_ID=$task
    bash "$script" "$@"
  ) >"$log" 2>&1 || touch "$FAKE_SBATCH_LOG.failed-$id"
done
