#!/usr/bin/env bash
# Regenerate the periodic OpenFOAM test case: the tutorial incompressible/simpleFoam/pipeCyclic (a 90-degree sector
# of a swirling pipe flow, 10 m long, radius 0.5 m; sides side1/side2 cyclicAMI, rotational about the x axis; the
# cells next to side1 refined by refineHexMesh, so that the two sides are meshed differently), as its Allrun does
# it but serial, with two changes: the inlet's codedFixedValue (which OpenFOAM compiles at run time, and refuses
# to as root) is the same solid-body swirl as cylindricalInletVelocity (v = (1, 2z, -2y) m/s: omega = -2 rad/s
# about x), and endTime 300 (it converges in ~240 iterations).  Leaves constant/polyMesh, ONE time directory
# with U, case.foam, and VTK/ (foamToVTK, XML .vtm).   (OpenFOAM v1912: apt-get install -y openfoam
# openfoam-examples)
set -euo pipefail
cd "$(dirname "$0")"
source ../openfoam_case.sh
copy_tutorial
python3 ../../../cases/openfoam_tutorials/pipeCyclic_inlet.py 0.orig/U
sed -i 's/^endTime .*/endTime         300;/; s/^writeInterval .*/writeInterval   300;/' system/controlDict
blockMesh > log.blockMesh 2>&1
topoSet > log.topoSet 2>&1
refineHexMesh c0 -overwrite > log.refineHexMesh 2>&1
rm -f constant/polyMesh/{cellLevel,pointLevel,level0Edge,refinementHistory}
solve_and_export
