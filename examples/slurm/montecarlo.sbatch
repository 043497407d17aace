#!/usr/bin/env bash
# One Monte Carlo study as a Slurm job array: array task K flies shard K of the array's
# size (helictl montecarlo --shard K/N) into study.shards/shard-K; a job that depends on the
# array merges the shards into study/, byte for byte what one job flying every run writes.
#
#   array=$(sbatch --parsable examples/slurm/montecarlo.sbatch)
#   sbatch --dependency=afterok:$array --wrap "helictl merge study.shards/shard-* --out study"
#
# A task that was cut short (time limit, preemption) left a partial shard; finish it with
#   helictl montecarlo --resume study.shards/shard-K
# Settings come from the environment (sbatch --export=ALL,RUNS=1000000,...).
#SBATCH --job-name=helictl-montecarlo
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=helictl-montecarlo-%A_%a.log
set -euo pipefail

SCENARIO=${SCENARIO:-scenarios/montecarlo-paper.toml}
RUNS=${RUNS:-100000}
SEED=${SEED:-1}
OUT=${OUT:-study}
HELICTL=${HELICTL:-helictl}
K=${SLURM_ARRAY_TASK_ID:?run this as an array job (sbatch), or set SLURM_ARRAY_TASK_ID}
N=${SLURM_ARRAY_TASK_COUNT:?run this as an array job (sbatch), or set SLURM_ARRAY_TASK_COUNT}
THREADS=${SLURM_CPUS_PER_TASK:-1}

mkdir -p "$OUT.shards"
exec "$HELICTL" montecarlo "$SCENARIO" --runs "$RUNS" --seed "$SEED" \
  --shard "$K/$N" --threads "$THREADS" --out "$OUT.shards/shard-$K"
