#!/usr/bin/env bash
# Regenerate the pictures shown in README.md and docs/scenes.md (run from anywhere; needs OpenFOAM v1912,
# `apt-get install openfoam openfoam-examples`, for the three tutorial flows; ~5 min, most of it squareBend's solver).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d)
here=docs/pictures
bouncestick run cases/cylinder_crossflow/scene.toml --output "$out/cylinder" --quiet
cp "$out/cylinder/deposition.png" $here/cylinder_deposition.png
cp "$out/cylinder/deposition_profile.png" $here/cylinder_profile.png
cp "$out/cylinder/capture_efficiency.png" $here/cylinder_capture_efficiency.png
[ -d cases/openfoam_tutorials/run/pitzDaily ] || cases/openfoam_tutorials/make_flows.sh pitzDaily
bouncestick run cases/openfoam_tutorials/pitzDaily_vtk.toml --output "$out/pitzDaily" --quiet
cp "$out/pitzDaily/deposition.png" $here/pitzDaily_deposition.png
cp "$out/pitzDaily/deposition_profile.png" $here/pitzDaily_profile.png
[ -d cases/openfoam_tutorials/run/squareBend ] || cases/openfoam_tutorials/make_flows.sh squareBend
bouncestick run cases/openfoam_tutorials/squareBend_case.toml --output "$out/squareBend" --quiet
cp "$out/squareBend/deposition.png" $here/squareBend_deposition.png
cp "$out/squareBend/deposition_profile.png" $here/squareBend_profile.png
bouncestick show "$out/squareBend" --field impacts --screenshot $here/squareBend_impacts.png
[ -d cases/openfoam_tutorials/run/pipeCyclic ] || cases/openfoam_tutorials/make_flows.sh pipeCyclic
bouncestick run cases/openfoam_tutorials/pipeCyclic_case.toml --output "$out/pipeCyclic" --quiet
cp "$out/pipeCyclic/deposition.png" $here/pipeCyclic_deposition.png
cp "$out/pipeCyclic/deposition_profile.png" $here/pipeCyclic_profile.png
python $here/injection.py   # injection.png: injected clouds on the tutorial inlets (docs/scenes.md, Injection)
rm -rf "$out"
ls -l $here/*.png
