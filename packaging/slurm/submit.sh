#!/usr/bin/env bash
# Submits a Parallax sweep plan to Slurm: one array job over the plan's tasks (throttled to --throttle at a time,
# several tasks per array index where the plan has more tasks than the cluster's MaxArraySize allows) and a merge job
# that runs only once every index has succeeded (--dependency=afterok, cancelled if an index fails).
#
#   packaging/slurm/submit.sh PLAN [--throttle K] [--tasks-per-index K] [--max-array N] [--wait] [-- SBATCH_ARGS...]
#
# The plan folder must be on a filesystem every node sees; parallax-cli is $PARALLAX_CLI or found on PATH on the
# nodes. Logs go to PLAN/logs/. --wait blocks until the merge has finished and exits with its status.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
usage() { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 1 ] || usage
plan="$1"; shift
throttle=20 per_index="" max_array=1000 wait_flag=() extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --throttle) throttle="${2:?}"; shift 2 ;;
    --tasks-per-index) per_index="${2:?}"; shift 2 ;;
    --max-array) max_array="${2:?}"; shift 2 ;;
    --wait) wait_flag=(--wait); shift ;;
    --) shift; extra=("$@"); break ;;
    *) echo "submit.sh: unknown option $1" >&2; usage ;;
  esac
done
positive() { [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: $1 must be a positive whole number, not '$2'" >&2; exit 2; }; }
positive --throttle "$throttle"
positive --max-array "$max_array"
[ -z "$per_index" ] || positive --tasks-per-index "$per_index"
command -v sbatch >/dev/null || { echo "submit.sh: sbatch not found (is this a Slurm login node?)" >&2; exit 1; }
# An absolute path: the jobs start in other folders, on other nodes.
cli="$(command -v "${PARALLAX_CLI:-parallax-cli}")" || { echo "submit.sh: ${PARALLAX_CLI:-parallax-cli} not found (set PARALLAX_CLI)" >&2; exit 1; }
cli="$(realpath "$cli")"
plan="$(realpath "$plan")"
tasks="$("$cli" sweep status "$plan" --count)" || exit 1
# Arrays are capped (MaxArraySize, 1001 by default): pack tasks so the indices fit.
[ -n "$per_index" ] || per_index=$(( (tasks + max_array - 1) / max_array ))
indices=$(( (tasks + per_index - 1) / per_index ))
mkdir -p "$plan/logs"
# Exported from here rather than listed in --export (which splits at commas, and a path may hold one).
export PARALLAX_CLI="$cli" PARALLAX_TASKS_PER_INDEX="$per_index"
array_job="$(sbatch --parsable --array="0-$((indices - 1))%${throttle}" --output="$plan/logs/task-%A_%a.out" \
  --export=ALL ${extra[@]+"${extra[@]}"} "$here/sweep-array.sbatch" "$plan")"
array_job="${array_job%%;*}"
echo "submit.sh: array job $array_job: $tasks tasks as $indices indices x $per_index, $throttle at a time"
merge_out="$plan/logs/merge-%j.out"
if [ ${#wait_flag[@]} -gt 0 ]; then
  echo "submit.sh: merge job queued after $array_job; waiting for it"
  sbatch --wait --dependency="afterok:${array_job}" --kill-on-invalid-dep=yes --output="$merge_out" \
    --export=ALL ${extra[@]+"${extra[@]}"} "$here/sweep-merge.sbatch" "$plan"
else
  merge_job="$(sbatch --parsable --dependency="afterok:${array_job}" --kill-on-invalid-dep=yes --output="$merge_out" \
    --export=ALL ${extra[@]+"${extra[@]}"} "$here/sweep-merge.sbatch" "$plan")"
  echo "submit.sh: merge job ${merge_job%%;*} runs after $array_job succeeds; then see $plan/report.md"
fi
