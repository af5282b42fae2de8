"""vib, the Virtual Iron Bird: FMI co-simulation of aircraft equipment power architectures.

Inverse component FMUs are driven by prescribed load profiles and compute the power they
draw; vib wires them into one co-simulation, solves the algebraic loops their direct
feedthrough creates, and assesses the result with the power criteria of the seed paper.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
