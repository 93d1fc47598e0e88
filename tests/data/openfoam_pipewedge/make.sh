#!/usr/bin/env bash
# Regenerate the axisymmetric OpenFOAM test case: the tutorial incompressible/simpleFoam/pipeCyclic (a swirling
# pipe flow, 10 m long, radius 0.5 m) meshed as OpenFOAM meshes axisymmetric cases, a 5-degree wedge one cell
# thick (halfAngle 2.5, 50 x 1 x 5 cells, side1/side2 of type wedge, no topoSet/refineHexMesh), with the same
# inlet as openfoam_pipecyclic/make.sh (cylindricalInletVelocity v = (1, 2z, -2y) m/s: omega = -2 rad/s about x;
# OpenFOAM refuses to compile the tutorial's codedFixedValue as root).  simpleFoam converges in ~800 iterations
# (~4 s).  Leaves constant/polyMesh, ONE time directory with U, case.foam, and VTK/ (foamToVTK, XML .vtm).
# (OpenFOAM v1912: apt-get install -y openfoam openfoam-examples)
set -euo pipefail
cd "$(dirname "$0")"
source ../openfoam_case.sh
copy_tutorial
python3 - <<'PY'
import re
from pathlib import Path
p = Path("system/blockMeshDict")
s = p.read_text().replace("halfAngle 45.0;", "halfAngle 2.5;").replace("(50 5 5)", "(50 1 5)")
for side, face in (("side1", "(0 1 5 4)"), ("side2", "(7 6 2 3)")):
    s = re.sub(side + r"\s*\{[^}]*\}", f"{side}\n    {{\n        type wedge;\n        faces ( {face} );\n    }}", s)
p.write_text(s)
PY
python3 ../../../cases/openfoam_tutorials/pipeCyclic_inlet.py 0.orig/U
sed -i 's/^endTime .*/endTime         2000;/; s/^writeInterval .*/writeInterval   2000;/' system/controlDict
blockMesh > log.blockMesh 2>&1
rm -f system/topoSetDict  # no topoSet here
solve_and_export
