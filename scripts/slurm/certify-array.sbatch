#!/bin/bash
# One shard of a certification per array task: `sbatch --array=1-N certify-array.sbatch`.
# Every task runs `corral certify --shard K/N` with K = SLURM_ARRAY_TASK_ID and
# N = SLURM_ARRAY_TASK_COUNT into $CORRAL_OUT/shard-K; merge.sbatch combines them.
#
# Set in the environment (sbatch --export passes them on):
#   CORRAL       the corral binary (default: corral on PATH)
#   CORRAL_ARGS  the certify flags every shard shares: --scenario F [--properties P]
#                [--runs n] [--seed S] ...  (the same for every task, or merge refuses)
#   CORRAL_OUT   the directory the shard directories go into
#SBATCH --job-name=corral-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=corral-shard-%A_%a.log
#SBATCH --signal=TERM@60
set -u
: "${CORRAL:=corral}"
: "${CORRAL_OUT:?set CORRAL_OUT}"
: "${CORRAL_ARGS:?set CORRAL_ARGS}"
K=${SLURM_ARRAY_TASK_ID:?not an array task}
N=${SLURM_ARRAY_TASK_COUNT:?not an array task}
DIR="$CORRAL_OUT/shard-$K"
# a task that was pre-empted left an interrupted shard.json (SIGTERM, `--signal` above) or,
# killed outright, its campaign.checkpoint.json: continue it instead of starting again
if { [ -f "$DIR/shard.json" ] && grep -q '"interrupted": true' "$DIR/shard.json"; } ||
    { [ ! -f "$DIR/shard.json" ] && [ -f "$DIR/campaign.checkpoint.json" ]; }; then
    # shellcheck disable=SC2086
    exec "$CORRAL" certify $CORRAL_ARGS --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$K/$N" --resume "$DIR"
fi
# shellcheck disable=SC2086
"$CORRAL" certify $CORRAL_ARGS --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$K/$N" --out "$DIR"
# exit 3 (undecided) is not a failure of the task: the verdict comes from the merge
rc=$?
[ "$rc" = 3 ] && rc=0
exit $rc
