"""The ``vib check`` command line: its parser and defaults, without importing the checker.

:mod:`vib.check` reads FMUs through fmpy and numpy; ``vib check --help`` (and a usage error)
needs neither, so the parser lives here, and the caller gives the handler:
:func:`vib.check.add_check_parser` gives :func:`vib.check.check_command`, the CLI a wrapper
that imports :mod:`vib.check` when the command runs.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

TYPE_CHECKING = False
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any

#: Default wall-clock limit per isolated smoke child [s].
DEFAULT_TIMEOUT = 60.0
#: Default tolerance of ``--against-fmpy``: |vib - fmpy| <= tol * max(1, |fmpy|) at every
#: point (absolute below 1, relative above, in the unit vib records the output in).
DEFAULT_TOLERANCE = 1e-12
#: Steps of the comparison when neither ``--step`` nor the default experiment gives one.
DEFAULT_COMPARISON_STEPS = 500
#: The role contracts of :data:`vib.roles.ROLES`, listed by ``vib check --help`` (importing
#: vib.roles for the list would cost more than the rest of the help; a test keeps them equal).
ROLE_NAMES = ("engine", "generator", "gearbox", "electric_load", "actuator", "actuator_direct",
              "hydraulic_pump", "hydraulic_load", "bleed_load", "ecs_electric")  # fmt: skip


def _positive_seconds(text: str) -> float:
    """argparse type: a finite number of seconds > 0 (a usage error otherwise)."""
    try:
        value = float(text)
    except ValueError:
        msg = f"expected a number of seconds, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    if not (value > 0 and math.isfinite(value)):
        msg = f"must be a finite number of seconds > 0, got {text}"
        raise argparse.ArgumentTypeError(msg)
    return value


def add_check_parser(subparsers: Any, handler: Callable[[argparse.Namespace], int]) -> None:
    """Add the ``check`` subcommand to the CLI's subparsers, run by ``handler``."""
    p = subparsers.add_parser(
        "check",
        help="check a (supplier) FMU: archive, model description, binary, role contract, smoke run",
        description="Check an FMU and print a conformance report. Exit code 0: conformant, "
        "1: not conformant, 2: unusable input, 64: wrong command line.",
        epilog="roles: " + ", ".join(ROLE_NAMES),
    )
    p.add_argument("fmu", type=Path, help="path to an .fmu file")
    p.add_argument("--role", default=None, help="role contract to check against (see the list below)")
    p.add_argument(
        "--map", action="append", default=[], metavar="ROLE_VAR=FMU_VAR",
        help="the FMU's name for a role variable (repeatable), e.g. --map V_bus=Vdc",
    )
    p.add_argument(
        "--nominal", action="append", default=[], metavar="NAME=VALUE",
        help="override a nominal value of the role in SI (repeatable), e.g. --nominal V_nom=540",
    )
    p.add_argument(
        "--parameter", action="append", default=[], metavar="NAME=VALUE",
        help="start value of an FMU parameter for the smoke run (repeatable)",
    )
    p.add_argument(
        "--against-fmpy", action="store_true",
        help="also simulate the FMU alone with vib and with fmpy.simulate_fmu and compare every output",
    )
    p.add_argument("--start", type=float, default=None, help="--against-fmpy: start time [s] (default: the FMU's default experiment, else 0)")
    p.add_argument("--stop", type=float, default=None, help="--against-fmpy: stop time [s] (default: the FMU's default experiment, else start + 1)")
    p.add_argument(
        "--step", type=float, default=None,
        help=f"--against-fmpy: communication step [s] (default: the default experiment's stepSize, else {DEFAULT_COMPARISON_STEPS} steps)",
    )
    p.add_argument(
        "--tolerance", type=float, default=DEFAULT_TOLERANCE,
        help=f"--against-fmpy: pass when |vib - fmpy| <= TOL * max(1, |fmpy|) at every point (default {DEFAULT_TOLERANCE:g})",
    )
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--timeout", type=_positive_seconds, default=DEFAULT_TIMEOUT,
        help=f"wall-clock limit per isolated process (binary probe, smoke run, --against-fmpy) [s] "
        f"(default {DEFAULT_TIMEOUT:g})",
    )
    p.set_defaults(handler=handler)
