#!/usr/bin/env bash
# Compute OpenFOAM v1912 tutorial flows for bouncestick scenes (Debian: apt-get install -y openfoam).
#
#   cases/openfoam_tutorials/make_flows.sh [pitzDaily|squareBend|airFoil2D|pipeCyclic|squareBendHot|cyclone|
#                                           aerofoilNACA0012|TJunction|SRFmixer|all]           (default: all)
#   cases/openfoam_tutorials/make_flows.sh motorBike      # not in 'all': ~15 min
#   cases/openfoam_tutorials/make_flows.sh mixerVessel2D  # not in 'all': its mesh needs m4 (apt-get install -y m4)
#   cases/openfoam_tutorials/make_flows.sh angledDuct     # not in 'all': its mesh needs m4 too
#   cases/openfoam_tutorials/make_flows.sh mixerVesselAMI2D  # not in 'all': its mesh needs m4 too
#
# For each case: copy incompressible/simpleFoam/<name> (squareBendHot: compressible/rhoSimpleFoam/squareBend)
# from the installed tutorials into run/<name>/, blockMesh (airFoil2D ships its mesh: none) + simpleFoam
# (squareBendHot: rhoSimpleFoam) (what the tutorials' Allrun does),
# keep only the latest time directory, foamToVTK -latestTime (default XML output: VTK/<name>_<T>.vtm
# + VTK/<name>_<T>/internal.vtu + VTK/<name>_<T>/boundary/<patch>.vtp), touch case.foam.
# Logs (log.blockMesh, log.simpleFoam or log.rhoSimpleFoam, log.foamToVTK) and a summary (make_flows.txt) stay in run/<name>/.
#
# Settings changed from the tutorials (to finish in a few minutes on 2 cores):
#   pitzDaily : none (endTime 2000, stops on residualControl p 1e-2, U/k/epsilon 1e-3 after ~280 iterations)
#   squareBend: endTime 500 -> ${SQUAREBEND_END_TIME:-300}, writeInterval -> endTime (112 000 cells, ~0.6 s/iteration)
#   airFoil2D : writeInterval 50 -> endTime 500 (stops on residualControl after ~310 iterations, ~10 s)
#   pipeCyclic: serial (the tutorial decomposes), endTime 1000 -> 300 (converges in ~240 iterations, ~3 s);
#               blockMesh + topoSet + refineHexMesh c0 as its Allrun; the inlet's codedFixedValue (compiled by
#               OpenFOAM at run time, which it refuses to do as root) is the same solid-body swirl written as
#               cylindricalInletVelocity (v = (1, 2z, -2y) m/s: omega = -2 rad/s about x)
#   squareBendHot: rhoSimpleFoam -noFunctionObjects (the tutorial's sampling and derived fields each iteration
#               tripled its time; nothing here reads them); stops on residualControl after ~156 iterations (~1 min)
#   cyclone   : lagrangian/MPPICFoam/cyclone's mesh (blockMesh + snappyHexMesh, as its Allrun) with a steady
#               single-phase simpleFoam flow instead of MPPICFoam (cyclone_flow.sh), 1500 iterations (~2.5 min)
#   aerofoilNACA0012: compressible/rhoSimpleFoam/aerofoilNACA0012 as its Allrun (blockMesh, transformPoints, extrudeMesh;
#               16 000 hexahedra one cell thick in y), rhoSimpleFoam -noFunctionObjects: 250 m/s (Mach 0.72), stops on
#               residualControl after ~670 iterations (~35 s)
#   mixerVessel2D: as its Allrun (m4 of its blockMeshDict.m4, blockMesh; 3 072 hexahedra one cell thick in z),
#               simpleFoam with its MRF rotor to endTime 500 (~2 s)
#   mixerVesselAMI2D: incompressible/pimpleFoam/laminar/mixerVesselAMI2D as its Allrun (m4, blockMesh, topoSet for
#               the rotor's cellZone; 3 072 hexahedra one cell thick in z) but serial, pimpleFoam with its rotor
#               turned by the moving mesh (6.2832 rad/s) to endTime 5 -> 1 s, one turn (~40 s): a rotor and a
#               stator meshed apart, joined by a cyclicAMI, frozen at its last time
#   SRFmixer  : incompressible/SRFSimpleFoam/mixer as it is (blockMesh; 33 600 hexahedra: a 90-degree sector of an
#               annulus with cyclic sides), SRFSimpleFoam in its frame turning at 1000 rpm, endTime 1000 -> 500 (~40 s)
#   angledDuct: compressible/rhoSimpleFoam/angledDuctExplicitFixedCoeff as its Allrun (m4 of its blockMeshDict.m4,
#               blockMesh; 22 000 hexahedra), rhoSimpleFoam: stops on residualControl after ~660 iterations (~35 s)
#   TJunction : incompressible/pimpleFoam/RAS/TJunction as it is (blockMesh; 3 875 hexahedra), pimpleFoam to its
#               endTime 1.5 s (~11 s): a transient run whose inlet total pressure ramps from 10 to 40 m2/s2 over
#               the first second, frozen at its last time
#   motorBike : as its Allrun (surfaceFeatureExtract, blockMesh, snappyHexMesh with layers, potentialFoam -writephi
#               for the initial field, simpleFoam k-omega SST to endTime 500), but serial: 353 525 cells, ~4 min of
#               meshing and ~11 min of simpleFoam (MOTORBIKE_END_TIME to change it)
# Environment: OPENFOAM_TUTORIALS (tutorial root), SQUAREBEND_END_TIME, PITZDAILY_END_TIME, MOTORBIKE_END_TIME.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=${OPENFOAM_TUTORIALS:-/usr/share/doc/openfoam-examples/examples}
TUT=$ROOT/incompressible/simpleFoam
if [ -z "${WM_PROJECT_DIR:-}" ]; then
    for rc in /usr/share/openfoam/etc/bashrc /usr/lib/openfoam/openfoam1912/etc/bashrc; do
        [ -f "$rc" ] && { set +eu; source "$rc" >/dev/null 2>&1; set -eu; break; }
    done
fi
[ -n "${WM_PROJECT_DIR:-}" ] || export WM_PROJECT_DIR=/usr/share/openfoam
command -v simpleFoam >/dev/null || { echo "simpleFoam not found (apt-get install -y openfoam)" >&2; exit 1; }

now() { date +%s.%N; }
dt() { python3 -c "print(f'{$2 - $1:.1f}')"; }

prepare_pipeCyclic() {
    topoSet > log.topoSet 2>&1
    refineHexMesh c0 -overwrite > log.refineHexMesh 2>&1
    python3 "$HERE/pipeCyclic_inlet.py" 0.orig/U
    rm -rf 0 && cp -r 0.orig 0
}

run_case() {  # name endTime write_all [mesh] [tutorial folder] [solver and its options]
    local name=$1 end_time=$2 write_all=$3 mesh=${4:-blockMesh} src=${5:-$TUT/$1} solver=${6:-simpleFoam}
    local dst=$HERE/run/$name log=log.${solver%% *}
    [ -d "$src" ] || { echo "tutorial not found: $src" >&2; exit 1; }
    echo "== $name"
    rm -rf "$dst"; mkdir -p "$HERE/run"
    cp -r "$src" "$dst"
    find "$dst" -name '*.gz' -exec gunzip {} +          # Debian ships some dictionaries gzip-compressed
    chmod -R u+w "$dst"
    cd "$dst"
    if [ -n "$end_time" ]; then
        foamDictionary -entry endTime -set "$end_time" system/controlDict >/dev/null
        [ "$write_all" = yes ] || foamDictionary -entry writeInterval -set "$end_time" system/controlDict >/dev/null
    fi
    local t0 t1 t2 t3
    t0=$(now)
    if [ "$mesh" = blockMesh ]; then blockMesh > log.blockMesh 2>&1
    elif [ "$mesh" = cyclone ]; then bash "$HERE/cyclone_flow.sh" 33 33 63 1500  # + snappyHexMesh, checkMesh
    elif [ "$mesh" = motorBike ]; then
        cp "$ROOT/resources/geometry/motorBike.obj.gz" constant/triSurface/
        surfaceFeatureExtract > log.surfaceFeatureExtract 2>&1
        blockMesh > log.blockMesh 2>&1
        snappyHexMesh -overwrite > log.snappyHexMesh 2>&1
        checkMesh > log.checkMesh 2>&1 || true  # (it fails the mesh on 14 highly skewed faces only)
        rm -rf 0 && cp -r 0.orig 0
        potentialFoam -writephi > log.potentialFoam 2>&1  # the initial field, as its Allrun
    elif [ "$mesh" = m4 ]; then  # mixerVessel2D, angledDuct, as their Allrun: the blockMeshDict is an m4 template
        command -v m4 >/dev/null || { echo "m4 not found (apt-get install -y m4): $name's mesh needs it" >&2; exit 1; }
        m4 system/blockMeshDict.m4 > system/blockMeshDict
        blockMesh > log.blockMesh 2>&1
        checkMesh > log.checkMesh 2>&1
    elif [ "$mesh" = extrudeMesh ]; then  # aerofoilNACA0012, as its Allrun: a 2-D C-mesh extruded one cell in y
        blockMesh > log.blockMesh 2>&1
        transformPoints -scale "(1 0 1)" > log.transformPoints 2>&1
        extrudeMesh > log.extrudeMesh 2>&1
        checkMesh > log.checkMesh 2>&1
    else checkMesh > log.checkMesh 2>&1; fi
    [ "$name" = pipeCyclic ] && prepare_pipeCyclic
    [ "$name" = mixerVesselAMI2D ] && topoSet > log.topoSet 2>&1  # the rotor's cellZone, which the mesh motion turns
    t1=$(now)
    $solver > "$log" 2>&1
    t2=$(now)
    local T
    T=$(foamListTimes -latestTime -withZero 2>/dev/null | tail -1)  # (-withZero: potentialFoam writes into 0)
    for d in $(foamListTimes -withZero 2>/dev/null); do
        [ "$d" = "$T" ] || rm -rf "$d"
    done
    foamToVTK -latestTime > log.foamToVTK 2>&1
    touch case.foam
    t3=$(now)
    local ncells
    if [ "$mesh" = blockMesh ]; then ncells=$(sed -n 's/^ *nCells: *//p' log.blockMesh | tail -1)
    else ncells=$(sed -n 's/^ *cells: *//p' log.checkMesh | head -1); fi
    {
        echo "case: $name (tutorial ${src#"$ROOT"/}, $solver, OpenFOAM v1912)"
        echo "cells: $ncells"
        echo "endTime: $(foamDictionary -entry endTime -value system/controlDict)  kept time: $T"
        grep -E "SIMPLE solution converged" "$log" || echo "stopped at endTime (no residualControl convergence)"
        echo "initial residuals of the last iteration (Time = $T):"
        # the last iteration's block: from the last "Time = " line to the end
        awk '/^Time = /{buf=""} {buf=buf $0 "\n"} END{printf "%s", buf}' "$log" \
            | sed -n 's/.*Solving for \([A-Za-z]*\), Initial residual = \([^,]*\), Final residual = \([^,]*\), No Iterations \(.*\)/    \1 initial \2 final \3 (iterations \4)/p'
        grep -E "time step continuity errors" "$log" | tail -1 | sed 's/^/    /'
        echo "foamToVTK wrote:"
        sed -n 's/^ *\(Internal\|Boundary\) *: */    /p' log.foamToVTK
        echo "wall time: $mesh $(dt "$t0" "$t1") s, ${solver%% *} $(dt "$t1" "$t2") s, foamToVTK $(dt "$t2" "$t3") s, total $(dt "$t0" "$t3") s"
    } | tee make_flows.txt
    cd "$HERE"
}

what=${1:-all}
start=$(now)
case "$what" in
    pitzDaily)  run_case pitzDaily "${PITZDAILY_END_TIME:-}" yes ;;
    squareBend) run_case squareBend "${SQUAREBEND_END_TIME:-300}" no ;;
    airFoil2D)  run_case airFoil2D 500 no checkMesh ;;
    pipeCyclic) run_case pipeCyclic 300 no ;;
    squareBendHot) run_case squareBendHot "" no blockMesh "$ROOT/compressible/rhoSimpleFoam/squareBend" \
                   "rhoSimpleFoam -noFunctionObjects" ;;
    cyclone)    run_case cyclone "" no cyclone "$ROOT/lagrangian/MPPICFoam/cyclone" ;;
    motorBike)  run_case motorBike "${MOTORBIKE_END_TIME:-500}" no motorBike "$TUT/motorBike" ;;
    mixerVessel2D) run_case mixerVessel2D "" no m4 ;;
    angledDuct) run_case angledDuct "" no m4 "$ROOT/compressible/rhoSimpleFoam/angledDuctExplicitFixedCoeff" rhoSimpleFoam ;;
    TJunction)  run_case TJunction "" no blockMesh "$ROOT/incompressible/pimpleFoam/RAS/TJunction" pimpleFoam ;;
    SRFmixer)   run_case SRFmixer 500 no blockMesh "$ROOT/incompressible/SRFSimpleFoam/mixer" SRFSimpleFoam ;;
    mixerVesselAMI2D) run_case mixerVesselAMI2D 1 no m4 "$ROOT/incompressible/pimpleFoam/laminar/mixerVesselAMI2D" \
                   pimpleFoam ;;
    aerofoilNACA0012) run_case aerofoilNACA0012 "" no extrudeMesh "$ROOT/compressible/rhoSimpleFoam/aerofoilNACA0012" \
                   "rhoSimpleFoam -noFunctionObjects" ;;
    all)        run_case pitzDaily "${PITZDAILY_END_TIME:-}" yes
                run_case squareBend "${SQUAREBEND_END_TIME:-300}" no
                run_case airFoil2D 500 no checkMesh
                run_case pipeCyclic 300 no
                run_case squareBendHot "" no blockMesh "$ROOT/compressible/rhoSimpleFoam/squareBend" \
                    "rhoSimpleFoam -noFunctionObjects"
                run_case cyclone "" no cyclone "$ROOT/lagrangian/MPPICFoam/cyclone"
                run_case aerofoilNACA0012 "" no extrudeMesh "$ROOT/compressible/rhoSimpleFoam/aerofoilNACA0012" \
                    "rhoSimpleFoam -noFunctionObjects"
                run_case TJunction "" no blockMesh "$ROOT/incompressible/pimpleFoam/RAS/TJunction" pimpleFoam
                run_case SRFmixer 500 no blockMesh "$ROOT/incompressible/SRFSimpleFoam/mixer" SRFSimpleFoam ;;
    *) echo "usage: $0 [pitzDaily|squareBend|airFoil2D|pipeCyclic|squareBendHot|cyclone|aerofoilNACA0012|motorBike|mixerVessel2D|mixerVesselAMI2D|angledDuct|TJunction|SRFmixer|all]" >&2
       exit 2 ;;
esac
echo "total wall time: $(dt "$start" "$(now)") s"
