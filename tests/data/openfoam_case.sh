# Sourced by the make.sh of the OpenFOAM test cases here (OpenFOAM v1912: apt-get install -y openfoam
# openfoam-examples).  copy_tutorial: a fresh copy of the tutorial incompressible/simpleFoam/pipeCyclic's
# constant, system and 0.orig into the case folder.  solve_and_export, once the mesh and 0.orig are ready: run
# simpleFoam from 0.orig, keep ONE time directory with U only, export it with foamToVTK (XML .vtm, U only), touch
# case.foam, and remove the logs and the dictionaries the tests do not read.
set -euo pipefail
[ -n "${WM_PROJECT_DIR:-}" ] || export WM_PROJECT_DIR=/usr/share/openfoam
SRC=/usr/share/doc/openfoam-examples/examples/incompressible/simpleFoam/pipeCyclic

copy_tutorial() {
    rm -rf constant system 0 0.orig [1-9]* VTK log.* case.foam postProcessing
    cp -r "$SRC"/constant "$SRC"/system "$SRC"/0.orig .
    chmod -R u+w constant system 0.orig
}

solve_and_export() {
    cp -r 0.orig 0
    simpleFoam > log.simpleFoam 2>&1
    T=$(foamListTimes -latestTime 2>/dev/null | tail -1)
    rm -rf 0 postProcessing
    find "$T" -maxdepth 1 -type f ! -name U -delete
    foamToVTK -latestTime -fields '(U)' > log.foamToVTK 2>&1
    rm -rf "$T/uniform" 0.orig
    touch case.foam
    grep -E "SIMPLE solution converged" log.simpleFoam | tail -1
    rm -f log.*
    rm -f system/decomposeParDict system/momentum system/coordinateTransform system/timeInfo
    echo "time directory: $T"; du -sh .
}
