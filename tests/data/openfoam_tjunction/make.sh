#!/usr/bin/env bash
# Regenerate the branching-duct OpenFOAM test case: the tutorial compressible/rhoPimpleFoam/RAS/TJunction (a
# T-junction of square ducts, 20 mm x 20 mm: an inlet leg along x, two outlet legs along +y and -y; 3 875
# hexahedra from blockMesh; k-epsilon), run to t = 0.1 s instead of 1 s. Leaves constant/polyMesh, ONE time
# directory with U, case.foam and system/controlDict: a duct with one inlet and two outlets, whose walls have
# no single distance along them (coupling/pictures/duct_path.py).
# (OpenFOAM v1912: apt-get install -y openfoam openfoam-examples)
set -euo pipefail
cd "$(dirname "$0")"
[ -n "${WM_PROJECT_DIR:-}" ] || export WM_PROJECT_DIR=/usr/share/openfoam
SRC=/usr/share/doc/openfoam-examples/examples/compressible/rhoPimpleFoam/RAS/TJunction
rm -rf constant system 0 0.* [1-9]* VTK log.* case.foam
cp -r "$SRC"/constant "$SRC"/system "$SRC"/0 .
chmod -R u+w constant system 0
find . -name "*.gz" -exec gunzip {} \;
sed -i 's/^endTime .*/endTime         0.1;/; s/^writeInterval .*/writeInterval   0.1;/' system/controlDict
blockMesh > log.blockMesh 2>&1
rhoPimpleFoam > log.rhoPimpleFoam 2>&1
T=$(foamListTimes -latestTime 2>/dev/null | tail -1)
rm -rf 0 "$T/uniform"
find "$T" -maxdepth 1 -type f ! -name U -delete
touch case.foam
rm -f log.* constant/fvOptions
(cd system && find . -type f ! -name controlDict -delete)
echo "time directory: $T"; du -sh .
