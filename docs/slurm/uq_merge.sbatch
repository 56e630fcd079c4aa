#!/usr/bin/env bash
# Merge the shards of a jkrdem uncertainty study once every array task has succeeded.
# Submit:  sbatch --dependency=afterok:$ARRAY_JOB_ID --export=ALL,JKRDEM=...,STUDY=...,OUT=... uq_merge.sbatch
#SBATCH --job-name=jkrdem-uq-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j-merge.out
set -euo pipefail
: "${JKRDEM:=jkrdem}" "${STUDY:?path of the study file}"
exec "$JKRDEM" merge "$STUDY" ${OUT:+--output "$OUT"}
