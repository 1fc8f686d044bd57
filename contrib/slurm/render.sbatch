#!/usr/bin/env bash
# One tile of a frame, as a task of a Slurm job array: task K renders tile K of N.
# Submitted by contrib/slurm/submit.sh, which also queues the assemble job after the array.
#SBATCH --job-name=sdlc-tile
#SBATCH --cpus-per-task=1
#SBATCH --output=sdlc-tile-%A-%a.log
set -euo pipefail
k=${SLURM_ARRAY_TASK_ID:?"run this as a job array (sbatch --array=0-N)"}
: "${SDLC_SCENE:?}" "${SDLC_TILES:?}" "${SDLC_PARTS:?}"
# The options are one string, split on spaces (as given to submit.sh).
read -r -a options <<< "${SDLC_OPTIONS:-}"
exec "${SDLC:-sdlc}" -q render "$SDLC_SCENE" \
    -o "$SDLC_PARTS/part-$k-of-$SDLC_TILES.png" --tile "$k/$SDLC_TILES" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" "${options[@]}"
