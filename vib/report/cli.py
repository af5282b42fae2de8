"""``vib report``: its argument parser and handler (the CLI builds the parser on demand)."""

from __future__ import annotations

import argparse
from pathlib import Path

from vib.report.build import write_report


def _run_names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        msg = f"expected run names separated by commas (got {text!r})"
        raise argparse.ArgumentTypeError(msg)
    return names


def add_report_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``report`` subcommand (handler :func:`report_command`) to a CLI."""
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
    p.set_defaults(handler=report_command)


def report_command(args: argparse.Namespace) -> int:
    """Run ``vib report DIR [--out REPORT_DIR] [--force] [--pair INVERSE DIRECT] [--runs ...]``.

    Prints the path of the report page and returns 0; errors are raised as
    :class:`~vib.errors.ReportError` (or another :class:`~vib.errors.VibError`) for the CLI.
    """
    runs = [n for group in (getattr(args, "runs", None) or []) for n in group] or None
    page = write_report(args.dir, args.out, force=args.force, pair=args.pair,
                        step_study=args.step_study, runs=runs)
    print(page)  # the command's output
    return 0
