"""Names shared by the manifest, the results contract and the criteria, importing nothing.

:mod:`vib.contract` (the results files' pydantic models) and :mod:`vib.manifest` use these
in their models; :mod:`vib.criteria`, :mod:`vib.record` and :mod:`vib.architecture` use them
without importing pydantic (``vib run``'s isolated child simulates and writes its Parquet
files without it: :mod:`vib.architecture`).
"""

from __future__ import annotations

from typing import Literal

__all__ = ["SCHEMA_VERSION", "Domain", "Interpolation"]

#: Version of the results contract written by this vib (see :mod:`vib.contract`).
SCHEMA_VERSION = 2

#: The power domains of probes and nodes.
Domain = Literal["electric", "mechanical", "hydraulic", "pneumatic"]
#: The interpolants of the criteria (:mod:`vib.criteria`).
Interpolation = Literal["linear", "cubic"]
