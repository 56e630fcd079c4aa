#!/usr/bin/env bash
# One shard of a jkrdem uncertainty study per array task.
# Submit:  sbatch --array=0-$((N-1)) --export=ALL,JKRDEM=...,STUDY=...,OUT=...,NSHARDS=$N uq_array.sbatch
#SBATCH --job-name=jkrdem-uq
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${JKRDEM:=jkrdem}" "${STUDY:?path of the study file}" "${NSHARDS:?number of shards N}"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# Rerunning a task (requeue, timeout) resumes its shard store; nothing is lost or duplicated.
exec "$JKRDEM" run "$STUDY" ${OUT:+--output "$OUT"} --quiet --shard "$SLURM_ARRAY_TASK_ID/$NSHARDS"
