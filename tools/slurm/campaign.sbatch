#!/bin/sh
# A moldseg campaign as a SLURM job array, one shard per array task: the
# array index is the shard number I, 1 to N.
#
#   N=8   # shards: up to the campaign's jobs (cases x seeds)
#   sbatch --array=1-$N tools/slurm/campaign.sbatch CAMPAIGN.ini OUTDIR $N
#   # when the array has finished (squeue -j JOBID lists nothing):
#   moldseg merge OUTDIR/shard_*_of_$N.json --csv table.csv --json table.json
#
# Each task runs `moldseg sweep CAMPAIGN.ini --shard I/N` on the CPUs SLURM
# gives it (--cpus-per-task) and writes OUTDIR/shard_I_of_N.json. A task
# that failed or ran out of --time is run again alone with the same N
# (sbatch --array=5 ... OUTDIR $N); throttles (--array=1-$N%4) are fine.
# merge refuses a set with a shard missing, twice, or from another split,
# campaign, scene, export, sheet, seed or moldseg version. A task stopped by
# its time limit writes no shard: size N so that a shard's jobs fit --time.
# Set MOLDSEG to the program where it is not on the compute nodes' PATH;
# every task must see the campaign, its scenes, exports and sheets at the
# same paths.
#SBATCH --job-name=moldseg-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -eu
usage="usage: sbatch --array=1-N campaign.sbatch CAMPAIGN.ini OUTDIR N"
campaign=${1:?$usage}
out=${2:?$usage}
n=${3:?$usage}
i=${SLURM_ARRAY_TASK_ID:?run it as a job array: $usage}
mkdir -p "$out"
exec "${MOLDSEG:-moldseg}" sweep "$campaign" --shard "$i/$n" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$out/shard_${i}_of_$n.json" --quiet
