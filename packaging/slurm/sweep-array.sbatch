#!/usr/bin/env bash
# One index of a Parallax sweep array: tasks I*K .. I*K+K-1 of the plan, I = $SLURM_ARRAY_TASK_ID,
# K = $PARALLAX_TASKS_PER_INDEX (default 1). A task already finished is skipped, so a requeued or resubmitted
# array only runs what is left. Submit it with submit.sh (which also queues the merge), or by hand:
#   sbatch --array=0-99%20 packaging/slurm/sweep-array.sbatch /shared/plans/p1
#SBATCH --job-name=parallax-sweep
#SBATCH --cpus-per-task=2
#SBATCH --requeue
set -euo pipefail
plan="${1:?usage: sbatch --array=0-N%K sweep-array.sbatch PLAN}"
exec "${PARALLAX_CLI:-parallax-cli}" sweep task "$plan" --tasks-per-index "${PARALLAX_TASKS_PER_INDEX:-1}"
