"""The ``vib report`` command line: its parser, without importing the report package.

:mod:`vib.report` draws with matplotlib and reads runs through numpy and pyarrow; ``vib
report --help`` (and a usage error) needs none of them, so the parser lives here and the
caller gives the handler: :func:`vib.report.add_report_parser` gives
:func:`vib.report.report_command`, the CLI a wrapper that imports :mod:`vib.report` when
the command runs (as :mod:`vib.check_cli` does for ``vib check``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

TYPE_CHECKING = False
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any


def _run_names(text: str) -> list[str]:
    """argparse type of ``--runs``: names separated by commas (a refused value otherwise)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        msg = f"expected run names separated by commas (got {text!r})"
        raise argparse.ArgumentTypeError(msg)
    return names


def add_report_parser(subparsers: Any, handler: Callable[[argparse.Namespace], int]) -> None:
    """Add the ``report`` subcommand to the CLI's subparsers, run by ``handler``."""
    p = subparsers.add_parser(
        "report", help="write an HTML report with figures for a study or a run folder"
    )
    p.add_argument("dir", type=Path, help="study folder (study.json) or run folder (summary.json)")
    p.add_argument("--out", type=Path, default=None, help="report folder (default: DIR/report)")
    p.add_argument("--force", action="store_true", help="replace an existing report")
    p.add_argument(
        "--pair", nargs=2, metavar=("INVERSE", "DIRECT"), default=None,
        help="compare these runs as inverse and direct model (run folder name or path, run-id "
        "prefix, label or architecture; default: every X / X_direct pair of architectures)",
    )
    p.add_argument(
        "--runs", type=_run_names, action="append", metavar="RUN[,RUN...]", default=None,
        help="also draw the figures of these runs (folder name, run-id prefix, label or "
        "architecture; repeatable), or 'all'; by default a study of more than 6 runs draws "
        "them for the best, the worst and the first (baseline) run only",
    )
    p.add_argument(
        "--step-study", action="store_true",
        help="re-run each direct/inverse pair at 10, 2 and 1 ms on its first 10 s and show "
        "the energy difference against the grid step",
    )
    p.set_defaults(handler=handler)
