#!/usr/bin/env bash
# Render one frame as N tiles with GNU parallel, on local cores or on other machines, then
# put the tiles together with `sdlc assemble`.
#
#   contrib/parallel/render.sh SCENE OUT.png N [sdlc render options…]
#
#   SDLC           the sdlc binary (default: `sdlc` on PATH; the same path on remote machines)
#   PARALLEL_OPTS  options for GNU parallel, e.g. `-j 2` (two local jobs at a time) or
#                  `--sshlogin 8/node1,8/node2` (8 jobs on each of two machines reached by ssh;
#                  the scene is copied there and each tile copied back, by rsync, which
#                  both ends need)
#
# Every sdlc render option (--width, --spp, --adaptive, --seed, camera overrides…) is passed
# to every tile; `sdlc assemble` checks that the tiles agree (same scene and options, every
# pixel once) before writing OUT.png. A scene that reads mesh or pixmap files needs them on
# the remote machines too (lower it to IR first with `sdlc lower`: meshes are inlined there).
set -euo pipefail

if [ $# -lt 3 ]; then
    echo "usage: $0 SCENE OUT.png N [sdlc render options...]" >&2
    exit 2
fi
scene=$1 out=$2 n=$3
shift 3
sdlc=${SDLC:-sdlc}
case $n in
    '' | *[!0-9]* | 0) echo "$0: N must be a whole number of at least 1, not '$n'" >&2; exit 2 ;;
esac

work=$(mktemp -d "${TMPDIR:-/tmp}/sdlc-tiles.XXXXXX")
trap 'rm -rf "$work"' EXIT
out_abs=$(cd "$(dirname -- "$out")" && pwd)/$(basename -- "$out")
scene_dir=$(cd "$(dirname -- "$scene")" && pwd)
name=$(basename -- "$scene")

case " ${PARALLEL_OPTS:-} " in
    *" --sshlogin "* | *" -S "* | *" --slf "* | *" --sshloginfile "*)
        # Remote: GNU parallel copies the scene to each machine's work directory and each
        # tile back, so the command line names both relative to it.
        cp -- "$scene" "$work/"
        cd "$work"
        set -- --basefile "$name" --return "part-{}-of-$n.png" --cleanup \
            -q "$sdlc" -q render "$name" -o "part-{}-of-$n.png" --tile "{}/$n" "$@"
        ;;
    *)
        # Local: render in the scene's own directory, so its mesh and pixmap files resolve.
        cd "$scene_dir"
        set -- -q "$sdlc" -q render "$name" -o "$work/part-{}-of-$n.png" --tile "{}/$n" "$@"
        ;;
esac
# shellcheck disable=SC2086 # PARALLEL_OPTS is a list of options
seq 0 $((n - 1)) | parallel --will-cite --halt now,fail=1 ${PARALLEL_OPTS:-} "$@"

parts=()
for ((k = 0; k < n; k++)); do parts+=("$work/part-$k-of-$n.png"); done
"$sdlc" assemble -o "$out_abs" "${parts[@]}"
