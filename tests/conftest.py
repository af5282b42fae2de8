"""Shared pytest fixtures. Keep this small; component helpers live in fmu_harness.py."""

from __future__ import annotations

from pathlib import Path

import pytest
from conformance_fmus import ConformanceFMUs
from fmu_harness import LazyFMUs


@pytest.fixture(scope="session", autouse=True)
def _profile_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Profile fits are cached in a session temp dir, not the user's cache (vib.profile_cache)."""
    import os

    os.environ["VIB_PROFILE_CACHE"] = str(tmp_path_factory.mktemp("profile_cache"))


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, int], Path]:
    """Reference FMUs built from ``fmus/`` into a session temp dir: ``{(name, 2 | 3): path}``.

    Every component in ``vib.fmu_build.reference_names()`` can be looked up for FMI 2 and 3;
    each is compiled once per session, on first use (tests never download anything).
    """
    return LazyFMUs(tmp_path_factory.mktemp("reference_fmus"))


@pytest.fixture(scope="session")
def conformance(tmp_path_factory: pytest.TempPathFactory) -> ConformanceFMUs:
    """Conformance-corpus FMUs (``tests/conformance_fmus.py``), built on first use.

    ``conformance("typed", 3)`` is the path of the FMI 3 ``typed()`` preset; keyword
    options go to the preset (``conformance("aliases", 2, alias_causality="local")``).
    Each (preset, fmi, options) is built once per session.
    """
    return ConformanceFMUs(tmp_path_factory)
