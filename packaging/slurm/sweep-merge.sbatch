#!/usr/bin/env bash
# Merges a Parallax sweep once its array has finished (submit.sh queues it with --dependency=afterok:ARRAY):
# PLAN/trials.csv, PLAN/best.yaml, PLAN/report.md, as `parallax-cli tune` writes them.
#SBATCH --job-name=parallax-sweep-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
plan="${1:?usage: sbatch sweep-merge.sbatch PLAN}"
exec "${PARALLAX_CLI:-parallax-cli}" sweep merge "$plan"
