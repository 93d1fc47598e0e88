#!/usr/bin/env bash
# Turn a copy of the tutorial lagrangian/MPPICFoam/cyclone into a steady single-phase simpleFoam case, in the
# current folder:  cyclone_flow.sh NX NY NZ END_TIME
#
# Mesh as the tutorial's Allrun makes it: blockMesh (its background box, NX x NY x NZ cells; the tutorial has
# 33 x 33 x 63) and snappyHexMesh -overwrite on resources/geometry/cyclone.stl (hexahedra, prisms and polyhedra;
# the snapped cells at the vortex finder's lip are warped: tracking/tet_split.py). The MPPIC set-up (air phase,
# parcels, LES) is replaced by air alone: nu 1.568e-5 m2/s (the tutorial's), realizableKE, inlet (-10, 0, 0) m/s
# (the tutorial's) with k 0.375 m2/s2 (5 % intensity) and epsilon 14.855 m2/s3, outlet p = 0, no-slip walls with
# wall functions; pitzDaily's schemes and solvers, one non-orthogonal corrector, relaxation 0.7. The caller runs
# simpleFoam (it stops at END_TIME: the swirl's residuals level off near 1e-2 for p, 5e-3 for U).
# Used by make_flows.sh (cyclone) and tests/data/openfoam_cyclone/make.sh.
set -euo pipefail
NX=$1 NY=$2 NZ=$3 END=$4
ROOT=${OPENFOAM_TUTORIALS:-/usr/share/doc/openfoam-examples/examples}
cp "$ROOT/resources/geometry/cyclone.stl.gz" constant/triSurface/
sed -i "s/(33 33 63)/($NX $NY $NZ)/" system/blockMeshDict
blockMesh > log.blockMesh 2>&1
snappyHexMesh -overwrite > log.snappyHexMesh 2>&1
checkMesh > log.checkMesh 2>&1
rm -rf 0 constant/kinematicCloudProperties constant/turbulenceProperties.air constant/g constant/triSurface
rm -f constant/polyMesh/{cellLevel,pointLevel,surfaceIndex,level0Edge} system/snappyHexMeshDict system/decomposeParDict
mkdir -p 0
for f in fvSchemes fvSolution; do
    src=$ROOT/incompressible/simpleFoam/pitzDaily/system/$f
    if [ -f "$src.gz" ]; then gunzip -c "$src.gz" > system/$f; else cp "$src" system/$f; fi
done
sed -i 's/nNonOrthogonalCorrectors 0;/nNonOrthogonalCorrectors 1;/; s/^\(\s*U\s*\) 0.9;/\1 0.7;/; s/^\(\s*".\*"\s*\) 0.9;/\1 0.7;/' \
    system/fvSolution
header() { printf 'FoamFile\n{\n    version 2.0;\n    format ascii;\n    class %s;\n    object %s;\n}\n' "$1" "$2"; }
{ header dictionary controlDict; cat <<EOF
application simpleFoam;
startFrom latestTime;
startTime 0;
stopAt endTime;
endTime $END;
deltaT 1;
writeControl timeStep;
writeInterval $END;
purgeWrite 0;
writeFormat ascii;
writePrecision 8;
writeCompression off;
timeFormat general;
timePrecision 6;
runTimeModifiable true;
EOF
} > system/controlDict
{ header dictionary transportProperties; printf 'transportModel Newtonian;\nnu 1.568e-05;\n'; } > constant/transportProperties
{ header dictionary turbulenceProperties; printf 'simulationType RAS;\nRAS { RASModel realizableKE; turbulence on; printCoeffs on; }\n'; } \
    > constant/turbulenceProperties
field() {  # class name dimensions value inlet outlet walls
    { header "$1" "$2"; printf 'dimensions %s;\ninternalField uniform %s;\nboundaryField\n{\n    inlet { %s }\n    outlet { %s }\n    walls { %s }\n}\n' \
        "$3" "$4" "$5" "$6" "$7"; } > "0/$2"
}
field volVectorField U "[0 1 -1 0 0 0 0]" "(0 0 0)" "type fixedValue; value uniform (-10 0 0);" \
    "type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0);" "type noSlip;"
field volScalarField p "[0 2 -2 0 0 0 0]" 0 "type zeroGradient;" "type fixedValue; value uniform 0;" "type zeroGradient;"
field volScalarField k "[0 2 -2 0 0 0 0]" 0.375 "type fixedValue; value uniform 0.375;" \
    "type inletOutlet; inletValue uniform 0.375; value uniform 0.375;" "type kqRWallFunction; value uniform 0.375;"
field volScalarField epsilon "[0 2 -3 0 0 0 0]" 14.855 "type fixedValue; value uniform 14.855;" \
    "type inletOutlet; inletValue uniform 14.855; value uniform 14.855;" "type epsilonWallFunction; value uniform 14.855;"
field volScalarField nut "[0 2 -1 0 0 0 0]" 0 "type calculated; value uniform 0;" "type calculated; value uniform 0;" \
    "type nutkWallFunction; value uniform 0;"
