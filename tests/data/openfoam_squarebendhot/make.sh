#!/usr/bin/env bash
# Regenerate the compressible OpenFOAM test case: the tutorial compressible/rhoSimpleFoam/squareBend (hot air,
# 1000 K at the inlet, 0.5 kg/s through a 50 x 50 mm square duct with a 180-degree bend; perfect gas, Sutherland
# viscosity As = 1.4792e-6 Pa s/K^0.5, Ts = 116 K; k-epsilon) on a mesh 4x coarser in each direction than the
# tutorial's (blocks 5^3, 50 x 5 x 5 and 2 x 8 x 5 x 5: 1 775 hexahedra instead of 112 000), run without its
# function objects until its residualControl stops it.  Leaves constant/polyMesh, constant/thermophysicalProperties,
# ONE time directory with U, T and rho, case.foam, and VTK/ (foamToVTK, XML .vtm, the same three fields).
# (OpenFOAM v1912: apt-get install -y openfoam openfoam-examples)
set -euo pipefail
cd "$(dirname "$0")"
[ -n "${WM_PROJECT_DIR:-}" ] || export WM_PROJECT_DIR=/usr/share/openfoam
SRC=/usr/share/doc/openfoam-examples/examples/compressible/rhoSimpleFoam/squareBend
rm -rf constant system 0 [1-9]* VTK log.* case.foam postProcessing
cp -r "$SRC"/constant "$SRC"/system "$SRC"/0 .
chmod -R u+w constant system 0
find . -name "*.gz" -exec gunzip {} \;
sed -i 's/( 20 20 20)/(5 5 5)/; s/(200 20 20)/(50 5 5)/; s/( 30 20 20)/(8 5 5)/g' system/blockMeshDict
sed -i 's/^endTime .*/endTime         1000;/; s/^writeInterval .*/writeInterval   1000;/' system/controlDict
blockMesh > log.blockMesh 2>&1
rhoSimpleFoam -noFunctionObjects > log.rhoSimpleFoam 2>&1
T=$(foamListTimes -latestTime 2>/dev/null | tail -1)
rm -rf 0 postProcessing constant/triSurface
find "$T" -maxdepth 1 -type f ! -name U ! -name T ! -name rho -delete
foamToVTK -latestTime -fields '(U T rho)' > log.foamToVTK 2>&1
rm -rf "$T/uniform"
touch case.foam
grep -E "SIMPLE solution converged" log.rhoSimpleFoam | tail -1
rm -f log.*
(cd system && rm -f decomposeParDict derivedFields isentropicTotalPressure sampleCellCentres sampling samplingDebug)
echo "time directory: $T"; du -sh .
