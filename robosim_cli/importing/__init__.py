"""`robosim import`: a URDF -> a frame program that compiles back to an equivalent URDF.

`reading.py` reads the URDF into links and joints (package:// and relative mesh
names resolved as the sources resolve them), `slots.py` turns each into the
slots of one object, exactly (numbers in their shortest round-trip form,
degrees only where they turn back into the same radians), `factoring.py`
moves the slots repeated parts share into frames they name in `a-kind-of`, and
`printing.py` writes the program.
"""

from .program import ImportResult, import_urdf

__all__ = ["ImportResult", "import_urdf"]
