"""The native kernel's load-time self-check of numpy's 1x1 solve (``vib.kernel._self_check_scalar``).

The check decides whether the kernel solves single-tear Newton steps as ``-r / J`` instead
of calling LAPACK; it solves its 400 random systems in one numpy call on a stack of 1x1
systems, on the premise that numpy's ``solve`` makes the same ``dgesv`` call for each system
of a stack as ``np.linalg.solve(J, -r)`` of the Python engine makes for one system alone.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from vib import kernel


def test_a_stack_of_1x1_solves_is_one_solve_per_system() -> None:
    rng = np.random.default_rng(11)
    jac, r = rng.normal(size=(2, 3000)) * 10.0 ** rng.integers(-8, 9, size=(2, 3000))
    stacked = np.linalg.solve(jac.reshape(-1, 1, 1), (-r).reshape(-1, 1, 1))[:, 0, 0]
    alone = np.array([np.linalg.solve(np.array([[j]]), np.array([-x]))[0] for j, x in zip(jac, r, strict=True)])
    assert stacked.tobytes() == alone.tobytes()


def test_the_scalar_check_passes_here_and_fails_on_a_reciprocal_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    assert kernel._self_check_scalar()
    solve = np.linalg.solve

    def reciprocal(a: Any, b: Any) -> Any:  # b * (1 / a): one rounding more than -r / J
        return np.asarray(b) * (1.0 / np.asarray(a))

    monkeypatch.setattr(np.linalg, "solve", reciprocal)
    assert not kernel._self_check_scalar()
    monkeypatch.setattr(np.linalg, "solve", solve)
    assert kernel._self_check_scalar()
