#!/bin/sh
# The file workflow on the CT head of ../shared/data, measured in one run:
# vrc build once, vrc composite of three TF files (PNG and EXR), vrc info on
# every file, and the wall time of that composite against three vrc render
# runs of the same images (which must come out byte for byte the same).
#
#   tests/cli/cthead_workflow.sh [BUILD_DIR] [DATA_DIR]     (defaults: build, ../shared/data)
set -e
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
VRC=$(cd "${1:-$root/build}" && pwd)/cli/vrc
HEAD=$(cd "${2:-$root/../shared/data}" && pwd)/cthead_256x256x99_uint8.raw
RAW="--dims 256,256,99 --type u8 --spacing 1,1,2"
TFS=$here/cthead
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$out"
now() { date +%s%N; }

$VRC build "$HEAD" $RAW --air 0.15 --roll 180 -o head.vrcc
t0=$(now)
$VRC composite head.vrcc --tf "$TFS/skin.json" -o skin.png --tf "$TFS/bone.json" -o bone.exr \
    --tf "$TFS/paraview.json" -o paraview.png
t1=$(now)
$VRC render "$HEAD" $RAW --air 0.15 --roll 180 --tf "$TFS/skin.json" -o r-skin.png
$VRC render "$HEAD" $RAW --air 0.15 --roll 180 --tf "$TFS/bone.json" -o r-bone.exr
$VRC render "$HEAD" $RAW --air 0.15 --roll 180 --tf "$TFS/paraview.json" -o r-paraview.png
t2=$(now)
$VRC info "$HEAD" $RAW
for f in head.vrcc "$TFS/skin.json" "$TFS/bone.json" "$TFS/paraview.json"; do $VRC info "$f"; done
cmp skin.png r-skin.png && cmp bone.exr r-bone.exr && cmp paraview.png r-paraview.png &&
    echo "composite == render: the same bytes"
v=$(stat -c %s "$HEAD")
c=$(stat -c %s head.vrcc)
echo "volume file $v bytes, cache file $c bytes: $(awk "BEGIN {printf \"%.2f\", $c / $v}")x the volume"
a=$(( (t1 - t0) / 1000000 ))
b=$(( (t2 - t1) / 1000000 ))
echo "one vrc composite of 3 TFs: $a ms; three vrc render runs: $b ms; ratio $(awk "BEGIN {printf \"%.1f\", $b / $a}")x"
