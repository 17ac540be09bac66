#!/bin/bash
# Merge the N shard directories of certify-array.sbatch into $CORRAL_OUT/report:
# `sbatch --dependency=afterok:ARRAY_JOB_ID --export=ALL,CORRAL_SHARDS=N merge.sbatch`.
# Its exit status is certify's: 0 every claim holds, 1 one is falsified, 3 undecided.
#SBATCH --job-name=corral-merge
#SBATCH --cpus-per-task=2
#SBATCH --output=corral-merge-%j.log
set -u
: "${CORRAL:=corral}"
: "${CORRAL_OUT:?set CORRAL_OUT}"
: "${CORRAL_SHARDS:?set CORRAL_SHARDS (N)}"
dirs=()
for k in $(seq 1 "$CORRAL_SHARDS"); do dirs+=("$CORRAL_OUT/shard-$k"); done
"$CORRAL" merge --out "$CORRAL_OUT/report" "${dirs[@]}"
rc=$?
echo "$rc" > "$CORRAL_OUT/report.exit"
# a falsified or undecided verdict is the result, not a failed job
[ "$rc" = 1 ] || [ "$rc" = 3 ] && rc=0
exit $rc
