"""Rewrite the inlet of OpenFOAM's pipeCyclic tutorial (0.orig/U) without codedFixedValue.

The tutorial's inlet is a codedFixedValue, v = (1, 2z, -2y) m/s, which OpenFOAM compiles at run time and refuses
to compile as root. The same solid-body swirl (omega = -2 rad/s about x, 1 m/s axial) is OpenFOAM's built-in
cylindricalInletVelocity.  Used by make_flows.sh and tests/data/openfoam_pipecyclic/make.sh.

    python3 pipeCyclic_inlet.py 0.orig/U
"""

import sys
from pathlib import Path

INLET = """    inlet
    {
        type            cylindricalInletVelocity;   // the tutorial's codedFixedValue v = (1, 2z, -2y)
        origin          (0 0 0);
        axis            (1 0 0);
        axialVelocity   constant 1;
        radialVelocity  constant 0;
        rpm             constant -19.0985931710274; // omega = -2 rad/s about x
        value           $internalField;
    }

"""

path = Path(sys.argv[1])
text = path.read_text()
path.write_text(text.replace(text[text.index("    inlet\n"):text.index("    outlet\n")], INLET))
