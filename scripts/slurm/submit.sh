#!/bin/bash
# Submit a sharded certification to SLURM: an N-task job array, then the merge, which
# runs only when every task ended well.
#   scripts/slurm/submit.sh N OUT -- CERTIFY_FLAGS...
# e.g. scripts/slurm/submit.sh 16 runs/paper-2000 -- --scenario scenarios/paper.toml --runs 2000
# CORRAL (default: corral on PATH) names the binary; extra sbatch flags (partition,
# account, time) go in SBATCH_ARGS. Prints the two job ids.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
N=$1; OUT=$2; shift 2
[ "${1:-}" = "--" ] && shift
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
export CORRAL="${CORRAL:-corral}" CORRAL_OUT="$OUT" CORRAL_ARGS="$*" CORRAL_SHARDS="$N"
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_ARGS:-} --chdir="$OUT" --array="1-$N" --export=ALL "$here/certify-array.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --chdir="$OUT" --dependency="afterok:$array" --export=ALL "$here/merge.sbatch")
echo "array $array merge ${merge%%;*}"
