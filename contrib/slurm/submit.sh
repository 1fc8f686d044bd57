#!/usr/bin/env bash
# Render one frame as N tiles on a Slurm cluster: a job array of N tile jobs
# (render.sbatch) and an assemble job that runs when all of them have succeeded.
#
#   contrib/slurm/submit.sh SCENE OUT.png N [sdlc render options…]
#
#   SDLC   the sdlc binary on the compute nodes (default: `sdlc` on PATH)
#   PARTS  a directory every node can write and the assemble job can read (default: a new
#          directory beside OUT.png)
#
# The scene, OUT.png and PARTS must be on a file system shared by the nodes. Prints the two
# job ids; `squeue` shows them, `sacct -j ID` their result.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 SCENE OUT.png N [sdlc render options...]" >&2
    exit 2
fi
scene=$(cd "$(dirname -- "$1")" && pwd)/$(basename -- "$1")
out=$(cd "$(dirname -- "$2")" && pwd)/$(basename -- "$2")
n=$3
shift 3
case $n in
    '' | *[!0-9]* | 0) echo "$0: N must be a whole number of at least 1, not '$n'" >&2; exit 2 ;;
esac
here=$(cd "$(dirname -- "$0")" && pwd)
parts=${PARTS:-$out.parts}
mkdir -p "$parts"
sdlc=${SDLC:-sdlc}

array=$(sbatch --parsable --array=0-$((n - 1)) --chdir="$parts" \
    --export=ALL,SDLC="$sdlc",SDLC_SCENE="$scene",SDLC_TILES="$n",SDLC_PARTS="$parts",SDLC_OPTIONS="$*" \
    "$here/render.sbatch")
list=""
for ((k = 0; k < n; k++)); do list+=" $(printf '%q' "$parts/part-$k-of-$n.png")"; done
assemble=$(sbatch --parsable --dependency=afterok:"$array" --job-name=sdlc-assemble \
    --chdir="$parts" --output=sdlc-assemble-%j.log \
    --wrap="$(printf '%q' "$sdlc") assemble -o $(printf '%q' "$out")$list")
echo "tiles: job array $array; assemble: job $assemble (after the array succeeds)"
