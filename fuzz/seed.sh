#!/bin/sh
# Fills fuzz/corpus/<target>/ (ignored by git) with the shared test models and a few small
# hand-made inputs, so that fuzzing starts from real files. The shared data is found beside
# the repository, as the tests find it, or at $TABBY_SHARED_DATA.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
data=${TABBY_SHARED_DATA:-$here/../../shared/data}
[ -d "$data/paper" ] || { echo "no shared data at $data (set TABBY_SHARED_DATA)" >&2; exit 1; }
corpus=$here/corpus
mkdir -p "$corpus/stl" "$corpus/obj" "$corpus/threemf"

cp "$data"/paper/*.stl "$corpus/stl/"
cp "$data"/paper/*.obj "$corpus/obj/"
cp "$data"/3mf-samples/core/*.3mf "$data"/3mf-samples/mustpass/*.3mf "$corpus/threemf/" 2>/dev/null || true

# Small inputs reach the interesting paths in fewer executions than the big models.
cat > "$corpus/stl/two-solids.stl" <<'STL'
solid first
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1e0 0 0
  vertex 0 1.5E-1 -0
 endloop
endfacet
endsolid first
SOLID second
FACET NORMAL 0 0 0
OUTER LOOP
VERTEX 1 1 1
VERTEX 2 1 1
VERTEX 1 2 1
ENDLOOP
ENDFACET
ENDSOLID
STL
# A binary file of the first two triangles of the cup, its header beginning with "solid".
python3 - "$data/paper/cup-1.stl" "$corpus/stl/two-binary.stl" <<'PY'
import struct, sys
src = open(sys.argv[1], "rb").read()
header = b"solid but binary".ljust(80, b"\0")
open(sys.argv[2], "wb").write(header + struct.pack("<I", 2) + src[84:184])
PY
cat > "$corpus/obj/small.obj" <<'OBJ'
# comment
mtllib m.mtl
v 0 0 0
v 1 0 0 1
v 1 1 0 0.5 0.5 0.5
v 0 1 0
vt 0 0
vn 0 0 1
o first
f 1 2/1 3//1 4/1/1
g inner
s 1
f -4 -3 \
  -2
o second
usemtl red
f 1 3 4
OBJ
echo "seeded $(ls "$corpus/stl" | wc -l) STL, $(ls "$corpus/obj" | wc -l) OBJ, $(ls "$corpus/threemf" | wc -l) 3MF inputs"

# The model parts of the 3MF samples, for the threemf_model target.
mkdir -p "$corpus/threemf_model"
for f in "$data"/3mf-samples/core/*.3mf "$data"/3mf-samples/mustpass/*.3mf; do
  unzip -p "$f" 3D/3dmodel.model > "$corpus/threemf_model/$(basename "$f" .3mf).model" 2>/dev/null || true
done
