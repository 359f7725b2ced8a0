#!/bin/sh
# register on a flat, featureless patch (methods.md §2.4, "Flat terrain"): drive-rover on
# data/rovers/srr-flat.yaml with data/plans/flat-3.yaml into a temp dir, stereo2range and
# register --dataset, then every row of registration.csv must be flagged degenerate (x, y and
# yaw are free on a plane). The hazcam config registers each map onto the two before it
# (pairs_back 2): the rows must be 0->1, 0->2, 1->2, 1->3, 2->3, in that order, and the same
# file again with --jobs 1 (the default registers pairs on every core at once); a garbled map
# part-way through is exit 2 with nothing written. Needs
# register's default mode with the degeneracy test (issue 5).
#   register_flat.sh BIN SOURCE_DIR [DIR]      (DIR: keep the dataset there)
set -u
bin=$1 src=$2
if [ $# -ge 3 ]; then
  d=$3
else
  d=$(mktemp -d "${TMPDIR:-/tmp}/register_flat.XXXXXX") || exit 10
  trap 'rm -rf "$d"' EXIT
fi
"$bin/drive-rover" -q --rover "$src/data/rovers/srr-flat.yaml" --plan "$src/data/plans/flat-3.yaml" \
  --out "$d/ds" --force || exit 11
"$bin/stereo2range" -q --dataset "$d/ds" || exit 12
# Exit 1 (some pairs did not converge) still writes every row; the flag is what is tested.
"$bin/register" -q --config "$src/data/configs/register-hazcam.yaml" --dataset "$d/ds"
rc=$?
[ "$rc" -le 1 ] || exit 13
csv=$d/ds/registration.csv
[ -s "$csv" ] || { echo "register_flat: no registration.csv" >&2; exit 14; }
# Column 13 is degenerate (design.md); '#' lines and the header skipped.
awk -F, '
  /^#/ { next }
  !header { header = 1; if ($13 != "degenerate") { print "column 13 is " $13; bad = 1 }; next }
  { rows++; if ($13 != 1) { print "row " $1 " -> " $2 ": degenerate " $13; bad = 1 }
    # ... and the covariance large along the free directions: y (cov11, column 20) and yaw
    # (cov55, column 34) variances over 1 m^2 / 1 rad^2; z (cov22, column 25) under 1e-3 of
    # the y variance (the weak variance leaks into z through the coupling, far below it).
    if (!($20 > 1 && $34 > 1 && $25 < 1e-3 * $20)) { print "row " $1 " -> " $2 ": var y " $20 " yaw " $34 " z " $25; bad = 1 } }
  END { if (rows == 0) { print "no rows"; bad = 1 }; exit bad }' "$csv" >&2 || exit 15
pairs=$(awk -F, '/^#/ { next } !h { h = 1; next } { printf "%s%s->%s", sep, $1, $2; sep = " " }' "$csv")
[ "$pairs" = "0->1 0->2 1->2 1->3 2->3" ] || { echo "register_flat: rows $pairs" >&2; exit 16; }
"$bin/register" -q --config "$src/data/configs/register-hazcam.yaml" --dataset "$d/ds" --jobs 1 \
  -o "$d/one_job.csv"
[ "$?" -eq "$rc" ] || { echo "register_flat: --jobs 1 exit code differs" >&2; exit 17; }
cmp -s "$csv" "$d/one_job.csv" || { echo "register_flat: --jobs 1 wrote other rows" >&2; exit 18; }
# A bad map part-way through, two pairs at once: exit 2 naming it, and no registration.csv.
cp -r "$d/ds" "$d/bad" && rm -f "$d/bad/registration.csv" && echo garbage > "$d/bad/maps/000002.pcd"
"$bin/register" -q --config "$src/data/configs/register-hazcam.yaml" --dataset "$d/bad" --jobs 2 \
  2> "$d/bad.err"
rc_bad=$?
[ "$rc_bad" -eq 2 ] || { echo "register_flat: bad map exit $rc_bad" >&2; exit 19; }
grep -q "000002.pcd" "$d/bad.err" || { echo "register_flat: bad map not named" >&2; exit 20; }
[ ! -e "$d/bad/registration.csv" ] || { echo "register_flat: rows written despite a bad map" >&2; exit 21; }
echo "register_flat: every row of $(($(grep -vc '^#' "$csv") - 1)) degenerate, with large y and yaw variances; the same rows with --jobs 1"
