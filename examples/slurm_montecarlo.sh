#!/bin/bash
# Run `zupt montecarlo` as a Slurm job array of 16 shards, then merge them:
#   sbatch examples/slurm_montecarlo.sh
#   # when all tasks are done:
#   zupt merge mc_shard_* --out mc_merged
# The merged summary.* and trials.csv are byte for byte those of one unsharded run.
#SBATCH --job-name=zupt-mc
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
set -euo pipefail
N=16
I=${SLURM_ARRAY_TASK_ID}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
zupt montecarlo --trials 200 --seed 1 --shard "${I}/${N}" --out "mc_shard_${I}"
