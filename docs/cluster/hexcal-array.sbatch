#!/bin/bash
# A hexcal run of 10^6 trials as a SLURM array of 8 shards, then the merge.
# Submit from the project's root (the binary built with `cargo build --release -p hexcal`):
#   sbatch docs/cluster/hexcal-array.sbatch
# and, when every task has finished:
#   target/release/hexcal merge run/shard-* --out run/merged
#SBATCH --job-name=hexcal
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=run/slurm-%A_%a.log
set -euo pipefail
mkdir -p run
# --shard slurm takes k from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) and n from
# SLURM_ARRAY_TASK_COUNT; {k} names each shard's own directory.
exec target/release/hexcal simulate --trials 1000000 --seed 1 --shard slurm \
  --threads "${SLURM_CPUS_PER_TASK:-2}" --out 'run/shard-{k}'
