"""``python -m vib`` runs the command line."""

import sys

from vib.cli import console

sys.exit(console())
