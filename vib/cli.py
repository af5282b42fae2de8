"""Command-line interface: ``vib <subcommand>``.

For a :class:`~vib.errors.VibError` the CLI prints its message and exits 2, without a
traceback; any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from vib import __version__
from vib.errors import VibError

_log = logging.getLogger("vib")

Handler = Callable[[argparse.Namespace], int]


def _cmd_build_fmus(args: argparse.Namespace) -> int:
    from vib import fmu_build

    built = fmu_build.build_fmus(
        names=args.names or None,
        fmi_versions=tuple(args.fmi_version) if args.fmi_version else (2, 3),
        out_dir=args.out,
    )
    for path in built:
        print(path)
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from vib import fmu

    print(fmu.describe_fmu(args.fmu), end="")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vib",
        description="Virtual Iron Bird: co-simulate aircraft equipment FMUs and assess "
        "their non-propulsive power and fuel cost.",
    )
    parser.add_argument("--version", action="version", version=f"vib {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("build-fmus", help="compile the reference FMUs (FMI 2.0 and 3.0)")
    p.add_argument("names", nargs="*", help="components to build (default: all)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: build/fmus)")
    p.add_argument(
        "--fmi-version", type=int, choices=(2, 3), action="append", help="only this FMI version"
    )
    p.set_defaults(handler=_cmd_build_fmus)

    p = sub.add_parser("inspect", help="print the variables and capabilities of an FMU")
    p.add_argument("fmu", type=Path, help="path to an .fmu file")
    p.set_defaults(handler=_cmd_inspect)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the vib command line; return the process exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    level = logging.DEBUG if args.verbose else logging.INFO
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    handler: Handler = args.handler
    try:
        return handler(args)
    except VibError as e:
        print(f"vib {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
