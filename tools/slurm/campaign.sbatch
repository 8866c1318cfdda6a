#!/bin/sh
# A moldseg campaign as a SLURM job array, one shard per array task:
#
#   N=8   # shards: up to the campaign's jobs (cases x seeds)
#   sbatch --array=0-$((N - 1)) tools/slurm/campaign.sbatch CAMPAIGN.ini OUTDIR
#   # when the array has finished:
#   moldseg merge OUTDIR/shard_*.json --csv table.csv --json table.json
#
# Each task runs `moldseg sweep CAMPAIGN.ini --shard I/N` (I = 1..N from the
# array index) on the cores SLURM gives it and writes OUTDIR/shard_I.json.
# merge refuses a set with a shard missing (a failed task), twice, or from
# another campaign, scene, export, seed or moldseg version. Set MOLDSEG to
# the program if it is not on the PATH of the compute nodes. Every task must
# see the campaign, its scenes, exports and sheets at the same paths.
#SBATCH --job-name=moldseg-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -eu
campaign=${1:?usage: sbatch --array=0-N-1 campaign.sbatch CAMPAIGN.ini OUTDIR}
out=${2:?usage: sbatch --array=0-N-1 campaign.sbatch CAMPAIGN.ini OUTDIR}
n=${SLURM_ARRAY_TASK_COUNT:?run it as a job array: sbatch --array=0-N-1}
i=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0} + 1))
mkdir -p "$out"
exec "${MOLDSEG:-moldseg}" sweep "$campaign" --shard "$i/$n" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$out/shard_$i.json" --quiet
