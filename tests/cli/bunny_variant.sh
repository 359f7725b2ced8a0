#!/bin/sh
# Writes a variant of the Stanford bunny scan bun000.ply (ASCII PLY) for register's CLI tests:
#   bunny_variant.sh BUN000 twice|far|one_place OUT.ply
#   twice: every point twice; far: one extra point at 1e20 m; one_place: 40000 copies of a point.
set -eu
bun=$1 kind=$2 out=$3
header() {
  sed -n 1,2p "$bun"  # ply, format (the obj_info grid would not match the new counts)
  echo "element vertex $1"
  printf 'property float x\nproperty float y\nproperty float z\nend_header\n'
}
verts() { sed -n 25,40280p "$bun"; }
case "$kind" in
  twice) { header 80512 && verts && verts; } > "$out" ;;
  far) { header 40257 && verts && echo '1e20 -1e20 1e20'; } > "$out" ;;
  one_place) { header 40000 && yes '0.01 0.1 0.05' | head -n 40000; } > "$out" ;;
  *) echo "bunny_variant.sh: unknown kind $kind" >&2; exit 2 ;;
esac
