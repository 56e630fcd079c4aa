#!/usr/bin/env bash
# Run a small uncertainty study as a 4-task Slurm job array plus a dependent merge job
# on a private single-node Slurm (/work/shared/slurm/local-slurm.sh), then check that
# the merged samples.csv and summary.json are byte-identical to an unsharded run (the
# provenance's created_utc aside).
# Needs root and apt (slurm packages). Not part of `cargo test`.
# Usage: cargo build --release && tests/slurm/run_local.sh [STUDY.toml [SHARDS]]
#   (default tests/slurm/study.toml, 4 shards; tests/slurm/packing_study.toml is the
#   200-deposition packing study of issue 15)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SLURM=${LOCAL_SLURM:-/work/shared/slurm/local-slurm.sh}
JKRDEM=$ROOT/target/release/jkrdem
STUDY_FILE=${1:-$ROOT/tests/slurm/study.toml}
N=${2:-4}
[[ -x $JKRDEM ]] || { echo "build first: cargo build --release" >&2; exit 1; }
WD=$(mktemp -d /tmp/jkrdem-slurm.XXXXXX)
cp "$STUDY_FILE" "$WD/study.toml"
# A study that reads a data file relative to itself: copy the folder it names.
grep -q '^file = "data/' "$WD/study.toml" && cp -r "$(dirname "$STUDY_FILE")/data" "$WD/"
log() { printf '[run_local %s] %s\n' "$(date +%T)" "$*" >&2; }

"$SLURM" up
trap '"$SLURM" down' EXIT
eval "$("$SLURM" env)"

t0=$(date +%s.%N)
export JKRDEM STUDY=$WD/study.toml OUT=$WD/sharded NSHARDS=$N
array=$(sbatch --parsable --array=0-$((N - 1)) --chdir="$WD" -o "$WD/slurm-%A_%a.out" \
    --export=ALL "$ROOT/docs/slurm/uq_array.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --chdir="$WD" -o "$WD/slurm-%j-merge.out" \
    --export=ALL "$ROOT/docs/slurm/uq_merge.sbatch")
merge=${merge%%;*}
log "submitted array $array (tasks 0-$((N - 1))) and merge $merge"
states() { # one line per job (array task): id, state, exit code
    scontrol -o show job "$1" 2>/dev/null | awk '{ t = s = e = "?"
        for (i = 1; i <= NF; i++) {
            if ($i ~ /^(JobId|ArrayTaskId)=/) t = $i; else if ($i ~ /^JobState=/) s = $i; else if ($i ~ /^ExitCode=/) e = $i
        }
        print t, s, e }' | sort
}
# slurmctld forgets a finished job after MinJobAge (300 s by default): record every
# state seen while polling and keep each job's last one.
SEEN=$WD/states.seen
: >"$SEEN"
WAIT=${RUN_LOCAL_WAIT:-1800} # [s]
for ((i = 0; i < WAIT * 5; i++)); do
    { states "$array"; states "$merge"; } >>"$SEEN"
    [[ -z $(squeue -h -j "$array,$merge" -o %i 2>/dev/null) ]] && break
    sleep 0.2
done
((i < WAIT * 5)) || { scancel "$array" "$merge" || true; log "timeout"; exit 1; }
log "jobs finished after $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
{ states "$array"; states "$merge"; } >>"$SEEN"
# (A pending array shows as one line for its range of tasks: not a job, left out.)
st=$(awk '$1 !~ /-/ { last[$1] = $0 } END { for (k in last) print last[k] }' "$SEEN" | sort)
echo "$st"
[[ $(grep -c 'JobState=COMPLETED ExitCode=0:0' <<<"$st") == $((N + 1)) ]] || { log "FAILED: not every job completed"; exit 1; }
cat "$WD"/slurm-*-merge.out

t1=$(date +%s.%N)
"$JKRDEM" run "$WD/study.toml" --output "$WD/single" --quiet
log "unsharded run took $(awk -v a="$t1" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
ls "$WD/sharded"
# Byte for byte, but for the time each was written (the provenance's created_utc).
unstamped() { sed -E 's/"created_utc": ?"[^"]*"/"created_utc":""/g' "$1"; }
for f in summary.json samples.csv; do
    cmp <(unstamped "$WD/single/$f") <(unstamped "$WD/sharded/$f") || { log "FAILED: $f differs"; exit 1; }
done
log "PASSED: merged summary.json and samples.csv equal the unsharded run, created_utc aside ($WD)"
