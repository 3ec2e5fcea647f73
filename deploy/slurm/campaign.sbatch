#!/usr/bin/env bash
# A roost campaign as a Slurm array job: each array task runs one shard (runs i with
# i mod N = task id), N = the array's size; `roost campaign merge` joins the shards afterwards
# into bytes equal to a local run. Submit from the Roost data directory (the repository, or
# share/roost of an install), with the campaign file and an output directory on a filesystem
# every node sees:
#
#   sbatch --array=0-3 --chdir="$PWD" \
#     --export=ALL,ROOST=$PWD/build/roost,CAMPAIGN=config/campaigns/default.yaml,OUT=/shared/campaign \
#     deploy/slurm/campaign.sbatch
#   roost campaign merge --runs 1000 --out /shared/campaign/merged /shared/campaign/shard-*
#
# Failed runs are outcomes, not job failures: the task succeeds whenever the campaign ran.
#SBATCH --job-name=roost-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=roost-campaign-%A_%a.out
set -euo pipefail
: "${ROOST:=roost}"
: "${CAMPAIGN:?CAMPAIGN: the campaign file}"
: "${OUT:?OUT: the campaign directory (shared)}"
shards="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?not an array job; set SHARDS}}"
status=0
"$ROOST" campaign "$CAMPAIGN" --shards "$shards" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}" || status=$?
# 1: the shard ran and found failures (in its outcomes.jsonl); anything else is an error.
[ "$status" -eq 0 ] || [ "$status" -eq 1 ]
