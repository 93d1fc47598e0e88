#!/usr/bin/env bash
# Regenerate the snapped-mesh OpenFOAM test case: the tutorial lagrangian/MPPICFoam/cyclone's mesh made coarser
# (background box 20 x 20 x 38 instead of 33 x 33 x 63; snappyHexMesh as in its Allrun: 6 768 cells, hexahedra,
# prisms and polyhedra) with a steady single-phase simpleFoam flow of 300 iterations
# (cases/openfoam_tutorials/cyclone_flow.sh). Leaves constant/polyMesh, ONE time directory with U, case.foam and
# system/controlDict. Nine snapped hexahedra at the vortex finder's lip have faces so warped that the
# smallest-index fan puts a tet on the wrong side of the cell centre (tracking/tet_split.py).
# (OpenFOAM v1912: apt-get install -y openfoam openfoam-examples)
set -euo pipefail
cd "$(dirname "$0")"
HERE=$(pwd)
[ -n "${WM_PROJECT_DIR:-}" ] || export WM_PROJECT_DIR=/usr/share/openfoam
SRC=${OPENFOAM_TUTORIALS:-/usr/share/doc/openfoam-examples/examples}/lagrangian/MPPICFoam/cyclone
rm -rf constant system 0 [1-9]* VTK log.* case.foam
cp -r "$SRC"/constant "$SRC"/system "$SRC"/0 .
chmod -R u+w constant system 0
find . -name "*.gz" -exec gunzip {} \;
bash "$HERE/../../../cases/openfoam_tutorials/cyclone_flow.sh" 20 20 38 300
simpleFoam > log.simpleFoam 2>&1
T=$(foamListTimes -latestTime 2>/dev/null | tail -1)
rm -rf 0 "$T/uniform"
find "$T" -maxdepth 1 -type f ! -name U -delete
touch case.foam
rm -f log.*
(cd system && find . -type f ! -name controlDict -delete)
echo "time directory: $T"; du -sh .
