#!/bin/sh
# register --aligned (issue 5): the moving map moved into the fixed frame by the result. bun045
# onto bun000 from the reference pose, with the aligned map written as PLY; registering that map
# onto bun000 again from the identity must give the identity (it is already where the result
# put it): translation under 20 um, rotation under 2e-5 rad. Prints "aligned ok" and the first
# line of the aligned map.
#   register_aligned.sh BIN SHARED_DATA_DIR WORK_DIR
set -eu
bin=$1 data=$2 w=$3
# The reference T_bun000_bun045 (4x4 text) as a transform YAML.
awk '{ for (i = 1; i <= 4; i++) v = v (v == "" ? "" : ", ") $i }
     END { print "T_fixed_moving: [" v "]" }' "$data/bunny/T_bun000_bun045.txt" > "$w/init.yaml"
"$bin/register" -q --fixed "$data/bunny/bun000.ply" --moving "$data/bunny/bun045.ply" \
  --init "$w/init.yaml" -o "$w/T.yaml" --aligned "$w/aligned.ply"
head -n 1 "$w/aligned.ply"
"$bin/register" -q --fixed "$data/bunny/bun000.ply" --moving "$w/aligned.ply" -o "$w/again.yaml"
awk -F'[][,]' '/^T_fixed_moving:/ {
    t = sqrt($5 * $5 + $9 * $9 + $13 * $13)
    c = ($2 + $7 + $12 - 1) / 2
    a = c >= 1 ? 0 : atan2(sqrt(1 - c * c), c)
    if (t < 2e-5 && a < 2e-5) print "aligned ok"
    else print "registered again: translation " t " m, rotation " a " rad"
  }' "$w/again.yaml"
