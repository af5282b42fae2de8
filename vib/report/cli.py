"""``vib report``: its handler, and its parser (from :mod:`vib.report_cli`) for other CLIs."""

from __future__ import annotations

import argparse

from vib import report_cli
from vib.report.build import write_report


def add_report_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``report`` subcommand (handler :func:`report_command`) to a CLI.

    The parser itself is :func:`vib.report_cli.add_report_parser` (light: ``vib report
    --help`` imports none of this package).
    """
    report_cli.add_report_parser(subparsers, report_command)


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
