"""The public API in vib/__init__.py: lazy, complete, and the documented names work."""

from __future__ import annotations

import subprocess
import sys

import pytest

import vib


def test_import_does_no_work() -> None:
    # importing vib must not import fmpy, numpy's heavy users or matplotlib
    code = "import sys, vib; print(sorted(m for m in ('fmpy', 'matplotlib', 'scipy', 'pandas') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("name", sorted(set(vib.__all__) - {"__version__"}))
def test_every_exported_name_resolves(name: str) -> None:
    assert getattr(vib, name) is not None


def test_unknown_name() -> None:
    with pytest.raises(AttributeError, match="module 'vib' has no attribute 'nope'"):
        vib.nope  # noqa: B018
