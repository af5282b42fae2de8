"""ProfileError carries its problems as vib.errors.Problem, like ManifestError."""

from __future__ import annotations

from pathlib import Path

import pytest

from vib.errors import Problem, ProfileError
from vib.profile import load_profile


def test_one_problem_is_its_own_message(tmp_path: Path) -> None:
    (tmp_path / "p.csv").write_text("time,x\n0,1\n1,abc\n2,3\n")
    (tmp_path / "p.yaml").write_text("channels:\n  x: {unit: 1, treatment: linear}\n")
    with pytest.raises(ProfileError) as info:
        load_profile(tmp_path / "p")
    (problem,) = info.value.problems
    assert problem == Problem("non-numeric value 'abc'", path=str(tmp_path / "p.csv"), loc="row 3: column 'x'")
    assert str(problem) == str(info.value)


def test_every_problem_of_a_stage_is_listed(tmp_path: Path) -> None:
    (tmp_path / "p.csv").write_text("time,x,y\n0,1,1\n1,2,2\n")
    (tmp_path / "p.yaml").write_text(
        "channels:\n  x: {unit: 1, treatment: spline}\n  y: {unit: 1, treatment: hold, degree: 3}\n"
    )
    with pytest.raises(ProfileError) as info:
        load_profile(tmp_path / "p")
    problems = info.value.problems
    assert len(problems) == 2
    assert [p.path for p in problems] == [f"{tmp_path / 'p.yaml'}:2", f"{tmp_path / 'p.yaml'}:3"]
    assert problems[0].message.startswith("channels.x.treatment: Input should be")
    assert "does not apply to treatment 'hold'" in problems[1].message
    assert str(info.value).splitlines() == ["2 problems:", *(f"  {p}" for p in problems)]
