"""Mission families for ``vib compare --profile-family FILE`` (:mod:`vib.uncertainty`).

A family names a generator of ``profiles/make_profiles.py`` and the values its parameters
take; each member is generated once into the study folder (``OUT/profiles``), content
addressed by its parameters, and becomes one more profile of the study.
"""

from __future__ import annotations

import hashlib
import importlib.util
import itertools
import json
import sys
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from types import ModuleType
from typing import Any

from vib.errors import StudyError, VibError
from vib.fileio import atomic_write_bytes
from vib.manifest import read_yaml

__all__ = ["FAMILY_PARAMETERS", "family_profiles"]

# ---------------------------------------------------------------------------------------
# Mission families: profiles generated from make_profiles.py parameters


#: What a family member may set, with its admissible range (make_profiles' timeline holds
#: inside it: the climb schedule needs a cruise above FL240, the A320 ceiling is FL398).
FAMILY_PARAMETERS = {
    "stage_nm": (250.0, 3000.0),
    "cruise_min": (5.0, 400.0),
    "cruise_fl": (250.0, 390.0),
    "icing": None,
}
#: make_profiles' short_haul: 500 NM with a 30.1 min cruise at 450 kt TAS (docs/data.md §6.2)
STAGE_NM, CRUISE_MIN, CRUISE_TAS_KT = 500.0, 30.1, 450.0


def _make_profiles_module(path: Path) -> ModuleType:
    if not path.is_file():
        msg = (f"{path}: profiles/make_profiles.py not found; profile families need the vib source tree "
               "(or 'generator:' in the family file)")
        raise StudyError(msg)
    spec = importlib.util.spec_from_file_location("make_profiles", path)
    if spec is None or spec.loader is None:
        msg = f"{path}: cannot be imported as a Python module"
        raise StudyError(msg)
    module = importlib.util.module_from_spec(spec)
    previous = sys.modules.get("make_profiles")
    sys.modules["make_profiles"] = module  # dataclasses look their module up while it executes
    try:
        spec.loader.exec_module(module)
    finally:
        if previous is not None:
            sys.modules["make_profiles"] = previous
        else:
            del sys.modules["make_profiles"]
    return module


def _family_members(path: Path, data: Any) -> tuple[str, str, list[dict[str, Any]], Path]:
    """(family name, base mission, members, generator) of a family file, checked."""
    where = str(path)
    if not isinstance(data, dict):
        msg = f"{where}: expected a mapping with name:, base: and members: or grid:"
        raise StudyError(msg)
    unknown = sorted(set(data) - {"name", "description", "base", "members", "grid", "generator"})
    if unknown:
        msg = f"{where}: unknown key(s) {', '.join(unknown)} (allowed: name, description, base, members, grid, generator)"
        raise StudyError(msg)
    name = str(data.get("name") or path.stem)
    base = str(data.get("base", "short_haul"))
    if base not in ("short_haul", "long_haul"):
        msg = f"{where}: base: {base!r}: expected short_haul or long_haul (the missions of make_profiles.py)"
        raise StudyError(msg)
    members: list[dict[str, Any]] = []
    if isinstance(data.get("members"), list):
        members += [m if isinstance(m, dict) else {"_bad": m} for m in data["members"]]
    if isinstance(data.get("grid"), dict):
        grid = data["grid"]
        axes = [[(k, v) for v in (vs if isinstance(vs, list) else [vs])] for k, vs in grid.items()]
        members += [dict(combo) for combo in itertools.product(*axes)]
    if not members:
        msg = f"{where}: no members: give members: (a list of mappings) or grid: (parameter -> list)"
        raise StudyError(msg)
    problems = []
    for i, m in enumerate(members):
        for key, value in m.items():
            if key not in FAMILY_PARAMETERS:
                problems.append(f"{where}: member {i}: unknown parameter {key!r} (parameters: "
                                f"{', '.join(FAMILY_PARAMETERS)}; a hot or cold day is an FMU parameter: "
                                "--vary pack_1.dT_isa=... on ECSPack/ElectricECS)")
                continue
            bounds = FAMILY_PARAMETERS[key]
            if bounds is None:
                if not isinstance(value, bool):
                    problems.append(f"{where}: member {i}: {key}: expected true or false (got {value!r})")
            elif isinstance(value, bool) or not isinstance(value, int | float) or not bounds[0] <= value <= bounds[1]:
                problems.append(f"{where}: member {i}: {key}: expected a number in [{bounds[0]:g}, {bounds[1]:g}] (got {value!r})")
        if "stage_nm" in m and "cruise_min" in m:
            problems.append(f"{where}: member {i}: give stage_nm or cruise_min, not both")
    if problems:
        raise StudyError("\n".join(problems))
    generator = Path(data["generator"]) if "generator" in data else Path(__file__).resolve().parents[1] / "profiles" / "make_profiles.py"
    if not generator.is_absolute():
        generator = path.parent / generator
    return name, base, members, generator


def _member_slug(member: Mapping[str, Any]) -> str:
    parts = []
    for key in sorted(member):
        v = member[key]
        parts.append(f"{key.split('_')[0]}{'on' if v is True else 'off' if v is False else format(v, 'g')}")
    return "_".join(parts) or "nominal"


def family_profiles(family: str | Path, out_dir: str | Path) -> list[Path]:
    """Generate (or reuse) the profiles of a family file into ``out_dir/profiles/``.

    Each member is a :class:`make_profiles.Mission` derived from the base mission: a cruise
    of ``cruise_min`` minutes (or the one of ``stage_nm``: 30.1 min + (stage_nm - 500 NM) /
    450 kt), first cruise level ``cruise_fl``, ice protection periods on or off (``icing``).
    The folder of a member is named by the SHA-256 of make_profiles.py's bytes, the base and
    the member's parameters, and holds ``family.json`` with that key once complete: a rerun
    reuses it. Returns the sidecars, in member order.

    Raises
    ------
    StudyError
        A bad family file or member, a missing make_profiles.py, a generator failure.
    """
    path = Path(family)
    try:
        data, _lines = read_yaml(path)
    except VibError as e:
        msg = f"--profile-family: {e}"
        raise StudyError(msg) from None
    name, base, members, generator = _family_members(path, data)
    source = generator.read_bytes() if generator.is_file() else b""
    module: ModuleType | None = None
    sidecars = []
    for member in members:
        key = {"generator_sha256": hashlib.sha256(source).hexdigest(), "base": base,
               "parameters": {k: member[k] for k in sorted(member)}}
        digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()
        mission_name = f"{name}_{_member_slug(member)}"
        folder = Path(out_dir) / "profiles" / f"{mission_name}-{digest[:12]}"
        sidecar = folder / f"{mission_name}.yaml"
        marker = folder / "family.json"
        try:
            done = json.loads(marker.read_text(encoding="utf-8")).get("key") == key and sidecar.is_file()
        except (OSError, ValueError):
            done = False
        if not done:
            if module is None:
                module = _make_profiles_module(generator)
            _generate_member(module, base, mission_name, member, folder)
            atomic_write_bytes(marker, (json.dumps({"key": key, "digest": digest}, indent=2) + "\n").encode())
        sidecars.append(sidecar)
    return sidecars


def _generate_member(module: ModuleType, base: str, mission_name: str, member: Mapping[str, Any], folder: Path) -> None:
    mission = module.SHORT_HAUL if base == "short_haul" else module.LONG_HAUL
    durations = list(mission.durations_min)
    cruise = durations[4]
    if "stage_nm" in member:
        cruise = CRUISE_MIN + (float(member["stage_nm"]) - STAGE_NM) / CRUISE_TAS_KT * 60.0
    elif "cruise_min" in member:
        cruise = float(member["cruise_min"])
    if cruise < 5.0:
        msg = f"profile family member {dict(member)}: a cruise of {cruise:.1f} min is shorter than 5 min"
        raise StudyError(msg)
    scale = min(1.0, cruise / durations[4])  # events inside cruise shrink with a shorter cruise
    durations[4] = round(cruise, 1)
    levels = list(mission.cruise_levels)
    if "cruise_fl" in member:
        levels[0] = (0.0, float(member["cruise_fl"]) * 100.0)
    levels = [levels[0]] + [(t, fl) for t, fl in levels[1:] if t < cruise - 10.0 and fl > levels[0][1]]
    text = ", ".join(f"{k}={member[k]}" for k in sorted(member)) or "nominal"
    derived = replace(
        mission,
        name=mission_name,
        durations_min=tuple(durations),
        cruise_levels=tuple(levels),
        turbulence=tuple((a * scale, d * scale) for a, d in mission.turbulence),
        galley_cruise=tuple((a * scale, kw) for a, kw in mission.galley_cruise),
        description=f"{mission.description} Profile family member ({text}) of {base}.",
        data_file=f"{mission_name}.parquet",
        seed=module.SEEDS[base],
        icing=bool(member.get("icing", True)),
    )
    folder.mkdir(parents=True, exist_ok=True)
    try:
        module.make_mission(derived, folder)
    except (ValueError, ImportError) as e:
        msg = f"profile family member {mission_name}: make_profiles.py failed: {e}"
        raise StudyError(msg) from e
