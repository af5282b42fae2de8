"""SSP 1.0 (System Structure and Parameterization) export and import.

Export (:func:`export_ssp`, ``vib export-ssp``) writes one ``.ssp`` archive:

- ``SystemStructure.ssd``: one flat system; a ``Component`` per FMU instance with its
  connectors (kind, type, unit), the ``Units`` the connectors use, a ``Connection`` per vib
  connection (gain/offset as ``LinearTransformation``; vib's automatic unit conversion is
  SSP's implicit one, ``suppress_unit_conversion`` is ``suppressUnitConversion``), and a
  ``DefaultExperiment`` with the run interval.
- ``resources/parameters.ssv``: every parameter value as ``component.parameter``, bound at
  the system level.
- ``resources/*.fmu``: the components' FMUs; each vib **node** (summing junction) as a
  generated summing FMU ``y = sum k_i * u_i`` (inputs ``u_1..u_n`` in the node's unit, gains
  ``k_i`` as parameters in the SSV); the **profile** as a generated source FMU ``VibProfile``
  whose outputs are the bound channels (and the derivatives inverse models need) in SI.
  Its table is vib's own profile curve (the C2 spline of ``interpolate``/``smooth``
  channels, value and derivatives) sampled at every communication point of the export grid;
  between the points the FMU interpolates linearly and it holds the end values outside.
  A tool stepping on that grid therefore feeds exactly vib's inputs.
  Both kinds are compiled from generated C on the reference-FMU framework (``fmus/common``)
  with :func:`vib.fmu_build.build_fmu`, for FMI 2.0 (which every SSP tool runs).
- ``resources/profile/``: the profile's data file and sidecar, so vib reads the archive back
  with the original profile.
- vib's own information (probes, fuel signals, grid, solver, record, profile bindings, the
  role/map of each component, which generated FMUs stand for nodes and the profile) is kept
  in ``Annotation`` elements of type ``org.vib.architecture`` (JSON text); other tools
  ignore them.

Import (:func:`load_ssp`, ``vib run X.ssp`` / ``vib validate X.ssp``) reads such an archive
(or a bare ``.ssd`` beside its resources) back into an :class:`~vib.manifest.Architecture`:
components, connections with ``LinearTransformation`` and ``suppressUnitConversion``,
parameter bindings from SSV files (or inline), with a parameter's SSV unit converted to the
FMU variable's unit. With vib's annotations the generated node and profile FMUs become vib
nodes and profile bindings again, so the round trip simulates bit for bit as the manifest.
An SSP without them runs with every input that is not connected at its start value and
the step from the FMUs' default experiments. What vib cannot map (nested systems, system
connectors, signal dictionaries, parameter mappings (SSM), mapping transformations,
non-FMU components) is an error naming the element and its line.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

from lxml import etree

from vib.errors import ManifestError, Problem, UnitError, VibError
from vib.fileio import atomic_write
from vib.fmu import read_model_info
from vib.fmu_build import build_fmu, default_build_dir, source_root
from vib.graph import wire
from vib.manifest import (
    Architecture,
    ComponentDecl,
    ConnectionDecl,
    InputBinding,
    NodeDecl,
    NodeInput,
    ProbeDecl,
    check_references,
    load_architecture,
    split_ref,
)
from vib.manifest import Grid as GridDecl
from vib.manifest import Record as RecordDecl
from vib.manifest import Solver as SolverDecl
from vib.profile import load_profile
from vib.simulation import load_components
from vib.stepping import make_grid
from vib.units import conversion, parse_unit

__all__ = ["ANNOTATION_TYPE", "export_ssp", "load_ssp", "ssp_system_data"]

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
VIB_NS = "urn:vib:ssp:1"
ANNOTATION_TYPE = "org.vib.architecture"
"""``type`` of the SSD annotations that carry what SSP has no element for."""

_NSMAP = {"ssd": SSD_NS, "ssc": SSC_NS, "ssv": SSV_NS}
_SSD_NAME = "SystemStructure.ssd"
_SSV_NAME = "resources/parameters.ssv"
_PROFILE_ID = "VibProfile"
_FMU_TYPE = "application/x-fmu-sharedlibrary"
_SSV_TYPE = "application/x-ssp-parameter-set"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def _num(value: float) -> str:
    """Shortest text that parses back to exactly ``value`` (also in C and xs:double)."""
    return repr(float(value))


# ---------------------------------------------------------------------------------------
# generated FMUs (summing nodes, profile source) on the reference-FMU framework


@dataclass(frozen=True, slots=True)
class _UnitDef:
    name: str
    exponents: tuple[int, ...]
    factor: float
    offset: float


def _unit_xml(unit: _UnitDef) -> str:
    attrs = "".join(f' {b}="{e}"' for b, e in zip(_BASE, unit.exponents, strict=True) if e)
    if unit.factor != 1.0:
        attrs += f' factor="{_num(unit.factor)}"'
    if unit.offset != 0.0:
        attrs += f' offset="{_num(unit.offset)}"'
    return f'<Unit name="{_xml_attr(unit.name)}"><BaseUnit{attrs}/></Unit>'


def _xml_attr(text: str) -> str:
    return (text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
            .replace(">", "&gt;"))


def _token(identifier: str, text: str) -> str:
    digest = hashlib.sha256(f"{identifier}\0{text}".encode()).hexdigest()
    return f"{{{digest[:8]}-{digest[8:12]}-{digest[12:16]}-{digest[16:20]}-{digest[20:32]}}}"


def _fmi2_xml(identifier: str, description: str, token: str, variables: Sequence[str],
              units: Sequence[_UnitDef], outputs: Sequence[tuple[int, str]], start: float,
              stop: float, step: float) -> str:
    unit_block = "".join(f"    {_unit_xml(u)}\n" for u in units)
    unknowns = "".join(
        f'      <Unknown index="{i}"' + (f' dependencies="{deps}"' if deps else ' dependencies=""') + "/>\n"
        for i, deps in outputs
    )
    initial = "".join(f'      <Unknown index="{i}"/>\n' for i, _ in outputs)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="{identifier}"
  guid="{token}"
  description="{_xml_attr(description)}"
  generationTool="vib export-ssp (fmus/common)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="{identifier}"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
{unit_block}  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="informational messages (debug logging)"/>
    <Category name="logStatusError" description="errors: refused calls and invalid values"/>
  </LogCategories>

  <DefaultExperiment startTime="{_num(start)}" stopTime="{_num(stop)}" stepSize="{_num(step)}"/>

  <ModelVariables>
{"".join(variables)}  </ModelVariables>

  <ModelStructure>
    <Outputs>
{unknowns}    </Outputs>
    <InitialUnknowns>
{initial}    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
"""


def _scalar(name: str, vr: int, causality: str, variability: str, unit: str, start: float | None,
            description: str) -> str:
    unit_attr = f' unit="{_xml_attr(unit)}"' if unit else ""
    start_attr = f' start="{_num(start)}"' if start is not None else ""
    return (
        f'    <ScalarVariable name="{_xml_attr(name)}" valueReference="{vr}" causality="{causality}" '
        f'variability="{variability}" description="{_xml_attr(description)}">\n'
        f"      <Real{unit_attr}{start_attr}/>\n    </ScalarVariable>\n"
    )


def _sum_sources(identifier: str, n: int, unit: _UnitDef | None, grid: tuple[float, float, float]
                 ) -> dict[str, str]:
    """config.h, model.c and FMI2.xml of a summing FMU ``y = sum_i k_i * u_i``."""
    token = _token(identifier, f"sum{n}:{unit}")
    uname = unit.name if unit is not None else ""
    config = (
        f"/* {identifier}: generated by vib export-ssp, y = sum of k_i * u_i, i = 1..{n} */\n"
        f"#ifndef VIB_SUM_CONFIG_H\n#define VIB_SUM_CONFIG_H\n\n"
        f"#define MODEL_IDENTIFIER {identifier}\n#define INSTANTIATION_TOKEN \"{token}\"\n"
        f"#define N_IN {n}\n\ntypedef enum {{\n"
        + "".join(f"    vr_u_{i} = {i},\n" for i in range(1, n + 1))
        + "".join(f"    vr_k_{i} = {n + i},\n" for i in range(1, n + 1))
        + f"    vr_y = {2 * n + 1}\n}} ValueReference;\n\n"
        "typedef struct {\n    double u[N_IN];\n    double k[N_IN];\n    double y;\n} ModelData;\n\n"
        "#endif\n"
    )
    model = f"""/* {identifier}: summing junction of a vib node, y = sum_i k_i * u_i (algebraic). */
#include "component.h"

void setStartValues(ModelInstance *comp) {{
    int i;
    for (i = 0; i < N_IN; i++) {{
        M(u)[i] = 0.0;
        M(k)[i] = 1.0;
    }}
    M(y) = 0.0;
}}

Status calculateValues(ModelInstance *comp) {{
    int i;
    double sum = 0.0;
    for (i = 0; i < N_IN; i++) {{
        sum += M(k)[i] * M(u)[i];
    }}
    M(y) = sum;
    return OK;
}}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {{
    if (vr >= vr_u_1 && vr < vr_u_1 + N_IN) {{
        *value = M(u)[vr - vr_u_1];
        return OK;
    }}
    if (vr >= vr_k_1 && vr < vr_k_1 + N_IN) {{
        *value = M(k)[vr - vr_k_1];
        return OK;
    }}
    if (vr == vr_y) {{
        *value = M(y);
        return OK;
    }}
    return refuseUnknown(comp, vr);
}}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {{
    if (vr >= vr_u_1 && vr < vr_u_1 + N_IN) {{
        M(u)[vr - vr_u_1] = value;
        return OK;
    }}
    if (vr >= vr_k_1 && vr < vr_k_1 + N_IN) {{
        if (!isParameterSettable(comp)) {{
            return refuseParameter(comp, vr, "k_i");
        }}
        M(k)[vr - vr_k_1] = value;
        return OK;
    }}
    if (vr == vr_y) {{
        return refuseOutput(comp, vr, "y");
    }}
    return refuseUnknown(comp, vr);
}}

Status doStep(ModelInstance *comp, double t, double h) {{
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}}
"""
    variables = [_scalar(f"u_{i}", i, "input", "continuous", uname, 0.0, f"summand {i}")
                 for i in range(1, n + 1)]
    variables += [_scalar(f"k_{i}", n + i, "parameter", "fixed", "", 1.0, f"gain of summand {i}")
                  for i in range(1, n + 1)]
    variables.append(_scalar("y", 2 * n + 1, "output", "continuous", uname, None, "sum"))
    deps = " ".join(str(i) for i in range(1, n + 1))
    units = [unit] if unit is not None else []
    xml = _fmi2_xml(identifier, f"vib node: y = sum of k_i * u_i, {n} summands", token, variables,
                    units, [(2 * n + 1, deps)], *grid)
    return {"config.h": config, "model.c": model, "FMI2.xml": xml}


def _profile_sources(outputs: Sequence[tuple[str, _UnitDef]], times: Sequence[float],
                     columns: Sequence[Sequence[float]], grid: tuple[float, float, float],
                     digest: str) -> dict[str, str]:
    """config.h, model.c and FMI2.xml of the profile source FMU (table, linear interpolation)."""
    identifier = _PROFILE_ID
    m = len(outputs)
    n = len(times)
    token = _token(identifier, digest)
    config = (
        f"/* {identifier}: generated by vib export-ssp, {m} profile outputs, {n} samples */\n"
        f"#ifndef VIB_PROFILE_CONFIG_H\n#define VIB_PROFILE_CONFIG_H\n\n"
        f"#define MODEL_IDENTIFIER {identifier}\n#define INSTANTIATION_TOKEN \"{token}\"\n"
        f"#define N_OUT {m}\n#define N_SAMPLES {n}\n\ntypedef enum {{\n"
        + ",\n".join(f"    vr_y_{i} = {i}" for i in range(1, m + 1))
        + "\n} ValueReference;\n\n"
        "typedef struct {\n    double y[N_OUT];\n} ModelData;\n\n#endif\n"
    )

    def rows(values: Sequence[float]) -> str:
        return ",\n".join(
            "    " + ", ".join(_num(v) for v in values[i:i + 8]) for i in range(0, len(values), 8)
        )

    table = ",\n".join("  {\n" + rows(col) + "\n  }" for col in columns)
    model = f"""/* {identifier}: the profile channels vib feeds, sampled at the export grid's points.
 * y_j(t) = linear interpolation of TABLE[j] over TIMES; the end values are held outside. */
#include "component.h"

static const double TIMES[N_SAMPLES] = {{
{rows(times)}
}};

static const double TABLE[N_OUT][N_SAMPLES] = {{
{table}
}};

void setStartValues(ModelInstance *comp) {{
    int j;
    for (j = 0; j < N_OUT; j++) {{
        M(y)[j] = TABLE[j][0];
    }}
}}

Status calculateValues(ModelInstance *comp) {{
    double t = comp->time;
    int j;
    long lo = 0;
    long hi = N_SAMPLES - 1;
    double w;
    if (N_SAMPLES == 1 || t <= TIMES[0]) {{
        for (j = 0; j < N_OUT; j++) M(y)[j] = TABLE[j][0];
        return OK;
    }}
    if (t >= TIMES[N_SAMPLES - 1]) {{
        for (j = 0; j < N_OUT; j++) M(y)[j] = TABLE[j][N_SAMPLES - 1];
        return OK;
    }}
    while (hi - lo > 1) {{ /* TIMES[lo] <= t < TIMES[hi] */
        long mid = lo + (hi - lo) / 2;
        if (TIMES[mid] <= t) lo = mid; else hi = mid;
    }}
    w = (t - TIMES[lo]) / (TIMES[hi] - TIMES[lo]);
    for (j = 0; j < N_OUT; j++) {{
        M(y)[j] = TABLE[j][lo] + w * (TABLE[j][hi] - TABLE[j][lo]);
    }}
    return OK;
}}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {{
    if (vr >= vr_y_1 && vr < vr_y_1 + N_OUT) {{
        *value = M(y)[vr - vr_y_1];
        return OK;
    }}
    return refuseUnknown(comp, vr);
}}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {{
    (void)value;
    if (vr >= vr_y_1 && vr < vr_y_1 + N_OUT) {{
        return refuseOutput(comp, vr, "profile output");
    }}
    return refuseUnknown(comp, vr);
}}

Status doStep(ModelInstance *comp, double t, double h) {{
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}}
"""
    variables = [_scalar(name, j, "output", "continuous", unit.name, None, f"profile output {name}")
                 for j, (name, unit) in enumerate(outputs, start=1)]
    units = {u.name: u for _, u in outputs}
    xml = _fmi2_xml(identifier, "vib flight profile: channels sampled at the grid, linear interpolation",
                    token, variables, list(units.values()), [(j, "") for j in range(1, m + 1)], *grid)
    return {"config.h": config, "model.c": model, "FMI2.xml": xml}


def _build_generated(identifier: str, sources: Mapping[str, str], work: Path) -> Path:
    """Compile a generated FMU (FMI 2), reusing an earlier build of the same sources.

    Builds are cached under ``<build dir>/ssp/<hash of sources, framework and fmpy>/``.
    """
    import fmpy

    digest = hashlib.sha256()
    for name in sorted(sources):
        digest.update(f"{name}\0{sources[name]}\0".encode())
    common = source_root() / "common"
    for f in sorted(common.glob("*.[ch]")):
        digest.update(f.name.encode() + b"\0" + f.read_bytes())
    digest.update(str(fmpy.__version__).encode())
    cache = default_build_dir() / "ssp" / digest.hexdigest()[:20]
    cached = cache / "fmi2" / f"{identifier}.fmu"
    if cached.is_file():
        return cached
    src = work / "src" / identifier
    src.mkdir(parents=True)
    for name, text in sources.items():
        (src / name).write_text(text, encoding="utf-8")
    return build_fmu(src, 2, cache)


# ---------------------------------------------------------------------------------------
# export


def _unit_def(info_unit: Any, name: str) -> _UnitDef | None:
    if not name:
        return None
    if info_unit is None:
        return None
    return _UnitDef(name, tuple(info_unit.exponents), float(info_unit.factor), float(info_unit.offset))


def _annotation(parent: etree._Element, payload: Mapping[str, Any]) -> None:
    anns = etree.SubElement(parent, _q(SSD_NS, "Annotations"))
    ann = etree.SubElement(anns, _q(SSC_NS, "Annotation"), type=ANNOTATION_TYPE)
    data = etree.SubElement(ann, _q(VIB_NS, "Data"), nsmap={"vib": VIB_NS})
    data.text = json.dumps(payload, sort_keys=True)


def _type_element(parent: etree._Element, ns: str, vtype: str, unit: str, value: Any = None) -> None:
    tag = {"real": "Real", "integer": "Integer", "boolean": "Boolean", "string": "String"}[vtype]
    el = etree.SubElement(parent, _q(ns, tag))
    if value is not None:
        if vtype == "real":
            el.set("value", _num(float(value)))
        elif vtype == "integer":
            el.set("value", str(int(value)))
        elif vtype == "boolean":
            el.set("value", "true" if value else "false")
        else:
            el.set("value", str(value))
    if vtype == "real" and unit:
        el.set("unit", unit)


def _safe_stem(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", text) or "x"


def export_ssp(
    manifest: Architecture | str | Path,
    out_path: str | Path,
    profile: str | Path | None = None,
    *,
    force: bool = False,
) -> Path:
    """Write an architecture as an SSP 1.0 archive (see the module docstring for its content).

    Parameters
    ----------
    manifest
        An :class:`Architecture` or the path of its manifest.
    out_path
        The ``.ssp`` file to write.
    profile
        Profile instead of the manifest's (its channels become the ``VibProfile`` FMU).
    force
        Overwrite an existing file.

    Returns
    -------
    pathlib.Path
        ``out_path``.

    Raises
    ------
    ManifestError
        The architecture does not validate, it uses something SSP 1.0 cannot express
        (array-element connections), or ``out_path`` exists and ``force`` is false.
    """
    arch = manifest if isinstance(manifest, Architecture) else load_architecture(manifest)
    out = Path(out_path)
    if out.exists() and not force:
        raise ManifestError([Problem(f"{out} exists; pass --force (force=True) to overwrite it",
                                     path=str(out))])
    profile_path = Path(profile) if profile is not None else arch.profile
    if profile_path is None and arch.inputs:
        raise ManifestError([arch.problem("inputs[0]", "the architecture binds profile channels but names no "
                                          "profile; pass --profile (profile=...)")])
    prof = load_profile(profile_path) if profile_path is not None else None
    infos = load_components(arch)
    wired = wire(arch, infos, prof)
    grid = make_grid(wired, prof)
    grid_tuple = (grid.start, grid.stop, grid.step)

    problems: list[Problem] = []
    for name in arch.nodes:
        if name in arch.components:
            problems.append(arch.problem(f"nodes.{name}", f"node {name!r} has the name of a component; "
                                         "SSP element names must be unique"))
        if name == _PROFILE_ID:
            problems.append(arch.problem(f"nodes.{name}", f"the name {_PROFILE_ID!r} is reserved for the profile FMU"))
    if _PROFILE_ID in arch.components and arch.inputs:
        problems.append(arch.problem(f"components.{_PROFILE_ID}", f"the name {_PROFILE_ID!r} is reserved for the profile FMU"))

    def fmu_var(comp: str, var: str) -> str:
        return arch.components[comp].map.get(var, var)

    def endpoint(ref: str, loc: str) -> tuple[str, str]:
        inst, var = split_ref(ref)
        if not var:
            return inst, "y"
        if "[" in var:
            problems.append(arch.problem(loc, f"{ref}: SSP 1.0 connectors are scalars; array elements cannot be exported"))
        return inst, fmu_var(inst, var)

    units: dict[str, _UnitDef] = {}

    def use_unit(u: _UnitDef | None) -> str:
        if u is None:
            return ""
        known = units.get(u.name)
        if known is not None and known != u:
            # the same name with another definition (vendor units): keep the first, which
            # is what the tools' implicit conversion will see for both
            return u.name
        units[u.name] = u
        return u.name

    root = etree.Element(_q(SSD_NS, "SystemStructureDescription"), nsmap={"ssd": SSD_NS, "ssc": SSC_NS},
                         version="1.0", name=arch.name)
    root.set("generationTool", "vib export-ssp")
    system = etree.SubElement(root, _q(SSD_NS, "System"), name=arch.name)
    if arch.description:
        system.set("description", arch.description)
    bindings = etree.SubElement(system, _q(SSD_NS, "ParameterBindings"))
    etree.SubElement(bindings, _q(SSD_NS, "ParameterBinding"), source=_SSV_NAME)
    elements = etree.SubElement(system, _q(SSD_NS, "Elements"))
    connections = etree.SubElement(system, _q(SSD_NS, "Connections"))

    ssv_root = etree.Element(_q(SSV_NS, "ParameterSet"), nsmap={"ssv": SSV_NS, "ssc": SSC_NS},
                             version="1.0", name=f"{arch.name} parameters")
    ssv_params = etree.SubElement(ssv_root, _q(SSV_NS, "Parameters"))

    inline_sets: dict[str, etree._Element] = {}

    def add_parameter(comp_el: etree._Element, name: str, vtype: str, unit: str, value: Any) -> None:
        """Bind a value twice, identically: in parameters.ssv as 'comp.name' (system level;
        fmpy, OMSimulator) and inline in the component as 'name' (ParameterSet 'parameters';
        libcosim/ecos read component-level bindings only)."""
        comp_name = comp_el.get("name", "")
        p = etree.SubElement(ssv_params, _q(SSV_NS, "Parameter"), name=f"{comp_name}.{name}")
        _type_element(p, SSV_NS, vtype, unit, value)
        params_el = inline_sets.get(comp_name)
        if params_el is None:
            pb = etree.Element(_q(SSD_NS, "ParameterBindings"))
            binding = etree.SubElement(pb, _q(SSD_NS, "ParameterBinding"))
            values = etree.SubElement(binding, _q(SSD_NS, "ParameterValues"))
            pset = etree.SubElement(values, _q(SSV_NS, "ParameterSet"), nsmap={"ssv": SSV_NS},
                                    version="1.0", name="parameters")
            params_el = etree.SubElement(pset, _q(SSV_NS, "Parameters"))
            after = [i for i, c in enumerate(comp_el) if c.tag in (_q(SSD_NS, "Connectors"),
                                                                    _q(SSD_NS, "ElementGeometry"))]
            comp_el.insert(after[-1] + 1 if after else 0, pb)
            inline_sets[comp_name] = params_el
        q = etree.SubElement(params_el, _q(SSV_NS, "Parameter"), name=name)
        _type_element(q, SSV_NS, vtype, unit, value)

    files: dict[str, Path] = {}  # archive name -> file
    by_sha: dict[str, str] = {}

    def add_fmu(path: Path, sha: str) -> str:
        if sha in by_sha:
            return by_sha[sha]
        stem = _safe_stem(path.stem)
        arcname = f"resources/{stem}.fmu"
        i = 2
        while arcname in files:
            arcname = f"resources/{stem}_{i}.fmu"
            i += 1
        files[arcname] = path
        by_sha[sha] = arcname
        return arcname

    # inputs that something drives: only these get an input connector, so that tools which
    # set every input connector each step (fmpy) leave the others at their start values
    driven: set[tuple[str, str]] = set()
    for ref in [c.target for c in arch.connections] + [r for b in arch.inputs for r in (b.to, *b.derivatives)]:
        inst, target_var = split_ref(ref)
        driven.add((inst, fmu_var(inst, target_var)))

    # components
    for name, decl in arch.components.items():
        info = infos[name]
        comp = etree.SubElement(elements, _q(SSD_NS, "Component"), name=name,
                                source=add_fmu(info.path, info.sha256))
        if decl.description:
            comp.set("description", decl.description)
        conns = etree.SubElement(comp, _q(SSD_NS, "Connectors"))
        kinds = {"input": "input", "output": "output", "parameter": "parameter",
                 "calculatedParameter": "calculatedParameter"}
        for var in info.variables.values():
            kind = kinds.get(var.causality)
            if kind is None or var.alias_of is not None or var.shape or var.type == "other":
                continue
            if kind == "input" and (name, var.name) not in driven:
                continue
            c = etree.SubElement(conns, _q(SSD_NS, "Connector"), name=var.name, kind=kind)
            unit = use_unit(_unit_def(var.unit, var.unit_name)) if var.type == "real" else ""
            _type_element(c, SSC_NS, var.type, unit)
        if len(conns) == 0:
            comp.remove(conns)
        _annotation(comp, {
            "kind": "component",
            "fmu": decl.fmu if arch.fmu_paths[name] is None else None,
            "fmi_version": decl.fmi_version,
            "role": decl.role,
            "map": dict(decl.map),
            "unconnected": decl.unconnected if isinstance(decl.unconnected, str) else list(decl.unconnected),
        })
        for pname, value in decl.parameters.items():
            var_name = fmu_var(name, pname)
            pvar = info.variables.get(var_name)
            if pvar is None:
                continue  # wire() reported it already
            vtype = pvar.type if pvar.type in ("real", "integer", "boolean", "string") else "real"
            add_parameter(comp, var_name, vtype, pvar.unit_name if vtype == "real" else "", value)

    # nodes: one summing FMU per (number of summands, unit)
    work = Path(tempfile.mkdtemp(prefix="vib-ssp-"))
    try:
        built: dict[tuple[int, str], Path] = {}
        for name, node in arch.nodes.items():
            slot = wired.node_slots[name]
            unit_name = wired.slot_units[slot]
            unit_def = None
            if unit_name:
                try:
                    u = parse_unit(unit_name)
                    unit_def = _UnitDef(unit_name, tuple(u.exponents), float(u.factor), float(u.offset))
                except UnitError:
                    for ni in node.inputs:
                        inst, vname = split_ref(ni.source)
                        if vname and inst in infos:
                            vi = infos[inst].variables.get(fmu_var(inst, vname))
                            if vi is not None and vi.unit_name == unit_name:
                                unit_def = _unit_def(vi.unit, unit_name)
                                break
            n = max(len(node.inputs), 1)
            key = (n, unit_name)
            if key not in built:
                ident = f"VibSum{n}_{_safe_stem(unit_name) if unit_name else '1'}"
                taken = {p.stem for p in built.values()}
                if ident in taken:
                    ident += "_" + hashlib.sha256(unit_name.encode()).hexdigest()[:6]
                built[key] = _build_generated(ident, _sum_sources(ident, n, unit_def, grid_tuple), work)
            fmu_path = built[key]
            comp = etree.SubElement(elements, _q(SSD_NS, "Component"), name=name,
                                    source=add_fmu(fmu_path, hashlib.sha256(fmu_path.read_bytes()).hexdigest()))
            comp.set("description", node.description or f"vib node ({node.domain})")
            conns = etree.SubElement(comp, _q(SSD_NS, "Connectors"))
            uname = use_unit(unit_def)
            for i in range(1, n + 1):
                c = etree.SubElement(conns, _q(SSD_NS, "Connector"), name=f"u_{i}", kind="input")
                _type_element(c, SSC_NS, "real", uname)
            for i in range(1, n + 1):
                c = etree.SubElement(conns, _q(SSD_NS, "Connector"), name=f"k_{i}", kind="parameter")
                _type_element(c, SSC_NS, "real", "")
            c = etree.SubElement(conns, _q(SSD_NS, "Connector"), name="y", kind="output")
            _type_element(c, SSC_NS, "real", uname)
            _annotation(comp, {"kind": "node", "domain": node.domain, "unit": node.unit,
                               "description": node.description, "summands": len(node.inputs)})
            for i in range(1, n + 1):
                gain = node.inputs[i - 1].gain if i <= len(node.inputs) else 0.0
                add_parameter(comp, f"k_{i}", "real", "", gain)

        # profile source FMU
        profile_outputs: dict[tuple[str, int], str] = {}
        if arch.inputs and prof is not None:
            outs: list[tuple[str, _UnitDef]] = []
            cols: list[list[float]] = []
            times = grid.times()
            for b in arch.inputs:
                ch = prof.channel(b.channel)
                for order in range(len(b.derivatives) + 1):
                    if (b.channel, order) in profile_outputs:
                        continue
                    oname = b.channel + ("" if order == 0 else f"_d{order}")
                    exps = list(ch.si_unit.exponents)
                    exps[2] -= order
                    si = ch.si_unit.name or "1"
                    uname = si if order == 0 else f"({si})/s{order if order > 1 else ''}"
                    outs.append((oname, _UnitDef(uname, tuple(exps), 1.0, 0.0)))
                    cols.append([float(v) for v in prof.evaluate(b.channel, times, order)])
                    profile_outputs[(b.channel, order)] = oname
            digest = hashlib.sha256(json.dumps([outs.__repr__(), cols]).encode()).hexdigest()
            fmu_path = _build_generated(
                _PROFILE_ID, _profile_sources(outs, [float(t) for t in times], cols, grid_tuple, digest), work
            )
            comp = etree.SubElement(elements, _q(SSD_NS, "Component"), name=_PROFILE_ID,
                                    source=add_fmu(fmu_path, hashlib.sha256(fmu_path.read_bytes()).hexdigest()))
            comp.set("description", f"flight profile {prof.name}: C2 curve sampled at the {grid.step} s grid, "
                     "linear interpolation between the points")
            conns = etree.SubElement(comp, _q(SSD_NS, "Connectors"))
            for oname, udef in outs:
                c = etree.SubElement(conns, _q(SSD_NS, "Connector"), name=oname, kind="output")
                _type_element(c, SSC_NS, "real", use_unit(udef))
            _annotation(comp, {"kind": "profile",
                               "outputs": {o: [ch, k] for (ch, k), o in profile_outputs.items()}})

        # connections
        def connect(start: tuple[str, str], end: tuple[str, str], gain: float = 1.0, offset: float = 0.0,
                    suppress: bool = False, extra: Mapping[str, Any] | None = None) -> None:
            c = etree.SubElement(connections, _q(SSD_NS, "Connection"), startElement=start[0],
                                 startConnector=start[1], endElement=end[0], endConnector=end[1])
            if suppress:
                c.set("suppressUnitConversion", "true")
            if gain != 1.0 or offset != 0.0:
                lt = etree.SubElement(c, _q(SSC_NS, "LinearTransformation"))
                if gain != 1.0:
                    lt.set("factor", _num(gain))
                if offset != 0.0:
                    lt.set("offset", _num(offset))
            if extra:
                _annotation(c, extra)

        for i, conn in enumerate(arch.connections):
            loc = f"connections[{i}]"
            connect(endpoint(conn.source, loc), endpoint(conn.target, loc), conn.gain, conn.offset,
                    conn.suppress_unit_conversion, {"rounding": True} if conn.rounding else None)
        for name, node in arch.nodes.items():
            for i, ni in enumerate(node.inputs, start=1):
                connect(endpoint(ni.source, f"nodes.{name}.inputs[{i - 1}]"), (name, f"u_{i}"))
        if profile_outputs:
            for i, b in enumerate(arch.inputs):
                for order, target in enumerate((b.to, *b.derivatives)):
                    connect((_PROFILE_ID, profile_outputs[(b.channel, order)]),
                            endpoint(target, f"inputs[{i}]"), b.gain, b.offset)
        if len(connections) == 0:
            system.remove(connections)
        if problems:
            raise ManifestError(problems)

        if units:
            units_el = etree.SubElement(root, _q(SSD_NS, "Units"))
            for udef in units.values():
                ue = etree.SubElement(units_el, _q(SSC_NS, "Unit"), name=udef.name)
                bu = etree.SubElement(ue, _q(SSC_NS, "BaseUnit"))
                for base_name, e in zip(_BASE, udef.exponents, strict=True):
                    if e:
                        bu.set(base_name, str(e))
                if udef.factor != 1.0:
                    bu.set("factor", _num(udef.factor))
                if udef.offset != 0.0:
                    bu.set("offset", _num(udef.offset))
        etree.SubElement(root, _q(SSD_NS, "DefaultExperiment"), startTime=_num(grid.start),
                         stopTime=_num(grid.stop))
        profile_entry = None
        if prof is not None:
            profile_entry = f"resources/profile/{prof.path.name}"
            files[profile_entry] = prof.path
            if prof.sidecar is not None:
                files[f"resources/profile/{prof.sidecar.name}"] = prof.sidecar
        _annotation(root, {
            "kind": "architecture",
            "vib_annotation_version": 1,
            "name": arch.name,
            "description": arch.description,
            "profile": profile_entry,
            "grid": arch.grid.model_dump(),
            "solver": arch.solver.model_dump(),
            "record": arch.record.model_dump(),
            "inputs": [b.model_dump() for b in arch.inputs],
            "probes": {k: v.model_dump() for k, v in arch.probes.items()},
            "fuel": list(arch.fuel),
            "baseline_fuel": list(arch.baseline_fuel),
        })
        entries: dict[str, bytes] = {
            _SSD_NAME: etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True),
            _SSV_NAME: etree.tostring(ssv_root, xml_declaration=True, encoding="UTF-8", pretty_print=True),
        }
        for arcname, path in files.items():
            entries[arcname] = path.read_bytes()
        _write_zip(out, entries)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


def _write_zip(target: Path, entries: Mapping[str, bytes]) -> None:
    def write(stream: BinaryIO) -> None:
        with zipfile.ZipFile(stream, "w") as zf:
            for arcname in sorted(entries):
                info = zipfile.ZipInfo(arcname, date_time=_ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, entries[arcname])

    atomic_write(target, write)  # a shared archive is readable: open()'s permissions


# ---------------------------------------------------------------------------------------
# import


@dataclass
class _Reader:
    """Collects the problems of one SSD with their lines."""

    path: Path
    problems: list[Problem] = field(default_factory=list)

    def error(self, el: etree._Element | None, message: str, loc: str | None = None) -> None:
        line = el.sourceline if el is not None else None
        self.problems.append(Problem(message, path=str(self.path), line=line, loc=loc))


def _local(el: etree._Element) -> str:
    return str(etree.QName(el).localname)


def _vib_payload(el: etree._Element, reader: _Reader) -> dict[str, Any] | None:
    for ann in el.findall("ssd:Annotations/ssc:Annotation", _NSMAP):
        if ann.get("type") != ANNOTATION_TYPE:
            continue
        data = ann.find(f"{{{VIB_NS}}}Data")
        if data is None or not data.text:
            reader.error(ann, f"annotation {ANNOTATION_TYPE} without its vib:Data content")
            return None
        try:
            payload = json.loads(data.text)
        except json.JSONDecodeError as e:
            reader.error(data, f"annotation {ANNOTATION_TYPE}: invalid JSON: {e}")
            return None
        if not isinstance(payload, dict):
            reader.error(data, f"annotation {ANNOTATION_TYPE}: expected a JSON object")
            return None
        return payload
    return None


def _ssp_cache() -> Path:
    override = os.environ.get("VIB_SSP_CACHE")
    if override:
        return Path(override).expanduser().resolve()
    return Path(tempfile.gettempdir()) / f"vib-ssp-{os.getuid() if hasattr(os, 'getuid') else 'user'}"


def _extract(archive: Path) -> Path:
    """Extract an .ssp once into the cache (keyed by its SHA-256) and return the folder."""
    try:
        data = archive.read_bytes()
    except FileNotFoundError:
        raise ManifestError([Problem("file not found", path=str(archive))]) from None
    except OSError as e:
        raise ManifestError([Problem(f"cannot read file: {e}", path=str(archive))]) from e
    digest = hashlib.sha256(data).hexdigest()[:24]
    dest = _ssp_cache() / digest
    if (dest / _SSD_NAME).is_file():
        return dest
    try:
        zf = zipfile.ZipFile(archive)
    except zipfile.BadZipFile:
        raise ManifestError([Problem("not an SSP archive (not a zip file)", path=str(archive))]) from None
    with zf:
        names = zf.namelist()
        for name in names:
            parts = Path(name).parts
            if name.startswith(("/", "\\")) or ".." in parts or (parts and ":" in parts[0]):
                raise ManifestError([Problem(f"unsafe entry {name!r} in the archive", path=str(archive))])
        if _SSD_NAME not in names:
            raise ManifestError([Problem(f"the archive has no {_SSD_NAME}", path=str(archive))])
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{digest}.", dir=dest.parent))
        try:
            zf.extractall(tmp)
            try:
                tmp.rename(dest)
            except OSError:
                if not (dest / _SSD_NAME).is_file():
                    raise
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    return dest


def _parse_xml(path: Path, display: Path) -> etree._Element:
    try:
        parser = etree.XMLParser(resolve_entities=False, no_network=True)
        return etree.parse(str(path), parser).getroot()
    except OSError as e:
        raise ManifestError([Problem(f"cannot read file: {e}", path=str(display))]) from e
    except etree.XMLSyntaxError as e:
        raise ManifestError([Problem(f"invalid XML: {e.msg}", path=str(display), line=e.lineno)]) from e


_SSV_TYPES = {"Real", "Integer", "Boolean", "String"}


def _read_parameter_set(root: etree._Element, reader: _Reader, prefix: str,
                        out: dict[str, tuple[Any, str, etree._Element]]) -> None:
    if root.tag != _q(SSV_NS, "ParameterSet"):
        reader.error(root, f"expected an ssv:ParameterSet (SSP 1.0), got {root.tag}")
        return
    for p in root.findall("ssv:Parameters/ssv:Parameter", _NSMAP):
        name = p.get("name", "")
        typed = [c for c in p if isinstance(c.tag, str) and c.tag.startswith(f"{{{SSV_NS}}}")]
        if len(typed) != 1 or _local(typed[0]) not in _SSV_TYPES:
            got = _local(typed[0]) if typed else "no type"
            reader.error(p, f"parameter {name!r}: vib maps Real, Integer, Boolean and String "
                         f"parameters (got {got})")
            continue
        t = typed[0]
        text = t.get("value", "")
        kind = _local(t)
        value: Any
        try:
            if kind == "Real":
                value = float(text)
            elif kind == "Integer":
                value = int(text)
            elif kind == "Boolean":
                value = {"true": True, "1": True, "false": False, "0": False}[text]
            else:
                value = text
        except (ValueError, KeyError):
            reader.error(t, f"parameter {name!r}: invalid {kind} value {text!r}")
            continue
        out[prefix + name] = (value, t.get("unit", "") if kind == "Real" else "", t)


def _read_bindings(el: etree._Element, reader: _Reader, base: Path, display_base: Path, scope: str,
                   out: dict[str, tuple[Any, str, etree._Element]]) -> None:
    """Parameter bindings of the system (scope '') or of a component (scope 'name.')."""
    for b in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", _NSMAP):
        if b.find("ssd:ParameterMapping", _NSMAP) is not None:
            reader.error(b.find("ssd:ParameterMapping", _NSMAP),
                         "ParameterMapping (SSM) is not supported by vib: give the values in the "
                         "parameter set under the connectors' names")
            continue
        btype = b.get("type", _SSV_TYPE)
        if btype != _SSV_TYPE:
            reader.error(b, f"ParameterBinding type {btype!r} is not supported (expected {_SSV_TYPE})")
            continue
        if b.get("sourceBase", "SSD") != "SSD":
            reader.error(b, "ParameterBinding sourceBase='component' is not supported")
            continue
        prefix = scope + b.get("prefix", "")
        inline = b.find("ssd:ParameterValues", _NSMAP)
        source = b.get("source")
        if inline is not None:
            sets = [c for c in inline if isinstance(c.tag, str)]
            for s in sets:
                _read_parameter_set(s, reader, prefix, out)
            continue
        if source is None:
            reader.error(b, "ParameterBinding without a source or inline ParameterValues")
            continue
        if "#" in source or "://" in source:
            reader.error(b, f"ParameterBinding source {source!r}: only relative file paths are supported")
            continue
        ssv = (base / source).resolve()
        if not ssv.is_relative_to(base.resolve()) or not ssv.is_file():
            reader.error(b, f"parameter set {source!r} not found in the SSP")
            continue
        sub = _Reader(display_base / source)
        _read_parameter_set(_parse_xml(ssv, display_base / source), sub, prefix, out)
        reader.problems += sub.problems


def load_ssp(path: str | Path) -> Architecture:
    """Read an SSP 1.0 archive (``.ssp``) or a system structure file (``.ssd``).

    Returns
    -------
    Architecture
        FMU paths point into the archive's extraction folder (a cache keyed by the
        archive's SHA-256); error locations point at the SSD's lines.

    Raises
    ------
    ManifestError
        Every problem found, each ``file:line: message`` naming the SSD element.
    """
    path = Path(path)
    if path.suffix.lower() == ".ssp":
        base = _extract(path)
        ssd_path = base / _SSD_NAME
        display = Path(f"{path}!{_SSD_NAME}")
        display_base = Path(f"{path}!")
    else:
        if not path.is_file():
            raise ManifestError([Problem("file not found", path=str(path))])
        ssd_path = path
        base = path.parent
        display = path
        display_base = path.parent
    reader = _Reader(display)
    root = _parse_xml(ssd_path, display)
    if root.tag != _q(SSD_NS, "SystemStructureDescription"):
        raise ManifestError([Problem(f"expected an SSP 1.0 SystemStructureDescription (namespace {SSD_NS}), "
                                     f"got {root.tag}", path=str(display), line=root.sourceline)])
    system = root.find("ssd:System", _NSMAP)
    if system is None:
        raise ManifestError([Problem("no System element", path=str(display), line=root.sourceline)])
    meta = _vib_payload(root, reader) or {}
    sources: dict[str, tuple[str, int]] = {}

    for tag in ("SignalDictionaries",):
        for el in system.findall(f"ssd:{tag}", _NSMAP):
            reader.error(el, "signal dictionaries are not supported by vib")
    if system.find("ssd:Connectors", _NSMAP) is not None:
        reader.error(system.find("ssd:Connectors", _NSMAP),
                     "connectors on the system are not supported by vib: connect the components directly")

    params: dict[str, tuple[Any, str, etree._Element]] = {}
    _read_bindings(system, reader, base, display_base, "", params)

    components: dict[str, ComponentDecl] = {}
    fmu_paths: dict[str, Path | None] = {}
    node_elems: dict[str, tuple[dict[str, Any], etree._Element]] = {}
    profile_elem: tuple[str, dict[str, Any], etree._Element] | None = None
    elements = system.find("ssd:Elements", _NSMAP)
    for el in (elements if elements is not None else []):
        if not isinstance(el.tag, str):
            continue
        kind = _local(el)
        name = el.get("name", "")
        if kind == "System":
            reader.error(el, f"nested system {name!r} is not supported by vib: flatten it into the top-level system")
            continue
        if kind != "Component":
            reader.error(el, f"element {kind} {name!r} is not supported by vib")
            continue
        if not name or any(c in name for c in ". ") or "->" in name or name.startswith("/") or name.endswith("/"):
            # '/' separates the prefixes of flattened systems ('left/gen')
            reader.error(el, f"component name {name!r}: vib names may not contain '.', ' ' or '->'")
            continue
        if name in components or name in node_elems:
            reader.error(el, f"duplicate element name {name!r}")
            continue
        ctype = el.get("type", _FMU_TYPE)
        if ctype != _FMU_TYPE:
            reader.error(el, f"component {name!r} of type {ctype!r}: vib runs FMUs only ({_FMU_TYPE})")
            continue
        source = el.get("source", "")
        if "://" in source or source.startswith("/"):
            reader.error(el, f"component {name!r}: source {source!r} must be a path inside the SSP")
            continue
        fmu = (base / source).resolve()
        inside = fmu.is_relative_to(base.resolve()) or path.suffix.lower() == ".ssd"
        if not inside or not fmu.is_file():
            reader.error(el, f"component {name!r}: FMU {source!r} not found in the SSP")
            continue
        _read_bindings(el, reader, base, display_base, f"{name}.", params)
        payload = _vib_payload(el, reader) or {"kind": "component"}
        sources[f"components.{name}"] = (str(display), el.sourceline or 0)
        if payload.get("kind") == "node":
            node_elems[name] = (payload, el)
            sources[f"nodes.{name}"] = (str(display), el.sourceline or 0)
            continue
        if payload.get("kind") == "profile":
            profile_elem = (name, payload, el)
            continue
        unconnected = payload.get("unconnected", "allow")
        components[name] = ComponentDecl(
            fmu=str(fmu), fmi_version=payload.get("fmi_version"), role=payload.get("role"),
            unconnected=tuple(unconnected) if isinstance(unconnected, list) else unconnected,
            map=payload.get("map") or {}, description=el.get("description", ""),
        )
        fmu_paths[name] = fmu

    def public(comp: str, connector: str) -> str:
        inverse = {v: k for k, v in components[comp].map.items()} if comp in components else {}
        return inverse.get(connector, connector)

    # parameters: 'comp.connector' -> component parameters (nodes: k_i gains)
    comp_params: dict[str, dict[str, Any]] = {n: {} for n in components}
    node_gains: dict[str, dict[int, float]] = {n: {} for n in node_elems}
    infos_cache: dict[str, Any] = {}
    for key, (value, unit, el) in params.items():
        comp, var = split_ref(key)
        if comp in node_elems and re.fullmatch(r"k_\d+", var):
            node_gains[comp][int(var[2:])] = float(value)
            continue
        if comp not in components:
            reader.error(el, f"parameter {key!r}: no component {comp!r} in the system")
            continue
        if unit:
            value = _convert_parameter(components, fmu_paths, comp, var, value, unit, el, reader, infos_cache)
        comp_params[comp][public(comp, var)] = value
        sources[f"components.{comp}.parameters.{public(comp, var)}"] = (str(display), el.sourceline or 0)
    for name, decl in list(components.items()):
        components[name] = decl.model_copy(update={"parameters": comp_params[name]})

    # connections
    conns: list[ConnectionDecl] = []
    node_in: dict[str, dict[int, NodeInput]] = {n: {} for n in node_elems}
    profile_links: list[tuple[str, str, float, float, etree._Element]] = []
    cons = system.find("ssd:Connections", _NSMAP)
    for c in (cons if cons is not None else []):
        if not isinstance(c.tag, str):
            continue
        se, sc, ee, ec = (c.get("startElement"), c.get("startConnector", ""), c.get("endElement"),
                          c.get("endConnector", ""))
        if se is None or ee is None:
            reader.error(c, f"connection {se or '(system)'}.{sc} -> {ee or '(system)'}.{ec}: connections to "
                         "system connectors are not supported by vib")
            continue
        factor, offset = 1.0, 0.0
        bad = False
        for t in c:
            if not isinstance(t.tag, str):
                continue
            lname = _local(t)
            if lname == "LinearTransformation":
                try:
                    factor = float(t.get("factor", "1.0"))
                    offset = float(t.get("offset", "0.0"))
                except ValueError:
                    reader.error(t, "LinearTransformation: factor and offset must be numbers")
                    bad = True
            elif lname in ("BooleanMappingTransformation", "IntegerMappingTransformation",
                           "EnumerationMappingTransformation"):
                reader.error(t, f"{lname} (MapEntry tables) is not supported by vib; only LinearTransformation")
                bad = True
        if bad:
            continue
        suppress = c.get("suppressUnitConversion", "false") in ("true", "1")
        extra = _vib_payload(c, reader) or {}
        known = {*components, *node_elems, *([profile_elem[0]] if profile_elem else [])}
        missing = [e for e in (se, ee) if e not in known]
        if missing:
            reader.error(c, f"connection {se}.{sc} -> {ee}.{ec}: no element {missing[0]!r} in the system")
            continue
        if profile_elem is not None and se == profile_elem[0]:
            profile_links.append((sc, f"{ee}.{public(ee, ec)}", factor, offset, c))
            continue
        source = se if se in node_elems else f"{se}.{public(se, sc)}"
        if ee in node_elems:
            m = re.fullmatch(r"u_(\d+)", ec)
            if m is None or offset != 0.0 or suppress:
                reader.error(c, f"connection into node {ee!r}: only u_i inputs with a factor are supported")
                continue
            index = int(m.group(1))
            gain = node_gains[ee].get(index, 1.0) * factor
            node_in[ee][index] = NodeInput(source=source, gain=gain)
            sources[f"nodes.{ee}.inputs[{index - 1}]"] = (str(display), c.sourceline or 0)
            continue
        sources[f"connections[{len(conns)}]"] = (str(display), c.sourceline or 0)
        conns.append(ConnectionDecl(source=source, target=f"{ee}.{public(ee, ec)}", gain=factor, offset=offset,
                                    suppress_unit_conversion=suppress, rounding=bool(extra.get("rounding", False))))

    nodes: dict[str, NodeDecl] = {}
    for name, (payload, el) in node_elems.items():
        count = int(payload.get("summands", len(node_in[name])))
        summands = []
        for i in range(1, count + 1):
            if i not in node_in[name]:
                reader.error(el, f"node {name!r}: input u_{i} is not connected")
                continue
            summands.append(node_in[name][i])
        try:
            nodes[name] = NodeDecl(domain=payload.get("domain"), inputs=tuple(summands), unit=payload.get("unit"),
                                   description=payload.get("description", ""))
        except ValueError as e:
            reader.error(el, f"node {name!r}: invalid vib annotation: {e}")

    # vib's own information
    inputs: list[InputBinding] = []
    profile_file: Path | None = None
    try:
        for i, b in enumerate(meta.get("inputs", [])):
            inputs.append(InputBinding.model_validate(b))
            where = profile_elem[2] if profile_elem is not None else root
            sources[f"inputs[{i}]"] = (str(display), where.sourceline or 1)
        probes = {k: ProbeDecl.model_validate(v) for k, v in meta.get("probes", {}).items()}
        solver = SolverDecl.model_validate(meta.get("solver", {}))
        record = RecordDecl.model_validate(meta.get("record", {}))
    except ValueError as e:
        raise ManifestError([*reader.problems, Problem(f"invalid vib annotation: {e}", path=str(display))]) from e
    if profile_elem is not None:
        outputs = profile_elem[1].get("outputs", {})
        for sc, target, factor, offset, c in profile_links:
            ch = outputs.get(sc)
            b_match = [b for b in inputs if ch and b.channel == ch[0] and target in (b.to, *b.derivatives)]
            if ch is None or not b_match or b_match[0].gain != factor or b_match[0].offset != offset:
                reader.error(c, f"connection {profile_elem[0]}.{sc} -> {target} does not match the profile "
                             "bindings of the vib annotation (edit the bindings there)")
    if meta.get("profile"):
        profile_file = (base / str(meta["profile"])).resolve()
    if inputs and profile_file is None:
        reader.error(root, "the vib annotation binds profile channels but names no profile")

    start = stop = None
    exp = root.find("ssd:DefaultExperiment", _NSMAP)
    if exp is not None:
        start = float(exp.get("startTime")) if exp.get("startTime") is not None else None
        stop = float(exp.get("stopTime")) if exp.get("stopTime") is not None else None
    if "grid" in meta:
        grid = GridDecl.model_validate(meta["grid"])
    else:
        steps = []
        for name, p in fmu_paths.items():
            if p is None:
                continue
            try:
                info = read_model_info(p)
            except VibError as e:
                reader.error(None, f"component {name}: {e}")
                continue
            if info.default_step:
                steps.append(info.default_step)
        if not steps:
            reader.error(exp if exp is not None else root, "no communication step: no FMU declares a "
                         "DefaultExperiment stepSize; pass --step")
            grid = GridDecl(start=start, stop=stop, step=1.0)
        else:
            grid = GridDecl(start=start, stop=stop, step=min(steps))
    if reader.problems:
        raise ManifestError(reader.problems)
    arch = Architecture(
        name=str(meta.get("name") or root.get("name") or path.stem),
        description=str(meta.get("description") or system.get("description") or ""),
        path=path,
        profile=profile_file,
        grid=grid,
        solver=solver,
        record=record,
        components=components,
        fmu_paths=fmu_paths,
        nodes=nodes,
        connections=tuple(conns),
        inputs=tuple(inputs),
        probes=probes,
        fuel=tuple(meta.get("fuel", ())),
        baseline_fuel=tuple(meta.get("baseline_fuel", ())),
        files=(path,),
        sources=sources,
    )
    problems = check_references(arch, set())
    if problems:
        raise ManifestError(problems)
    return arch


def _convert_parameter(components: Mapping[str, ComponentDecl], fmu_paths: Mapping[str, Path | None], comp: str,
                       var: str, value: Any, unit: str, el: etree._Element, reader: _Reader,
                       cache: dict[str, Any]) -> Any:
    """An SSV Real value given in ``unit``, converted to the FMU variable's unit."""
    path = fmu_paths.get(comp)
    if path is None:
        return value
    try:
        info = cache.get(comp) or read_model_info(path)
    except VibError:
        return value  # load_components reports the FMU
    cache[comp] = info
    fmu_name = components[comp].map.get(var, var)
    v = info.variables.get(fmu_name)
    if v is None or not v.unit_name or v.unit_name == unit:
        return value
    try:
        src = parse_unit(unit)
        if v.unit is None:
            return value
        a, b = conversion(src, v.unit)
    except UnitError as e:
        reader.error(el, f"parameter {comp}.{var}: cannot convert from {unit!r} to the FMU's {v.unit_name!r}: {e}")
        return value
    result = a * float(value) + b
    return result if math.isfinite(result) else value


def ssp_system_data(path: str | Path) -> dict[str, Any]:
    """An SSP as the content of a vib system fragment (``systems: {x: {file: X.ssp}}``).

    The SSP's components, nodes, connections, parameters, profile bindings, probes and fuel
    signals come in under the system's prefix; its grid and profile are the including
    manifest's. Every input and output of a component is a port named ``component.variable``
    (so ``x.gen.V_bus`` in the manifest), every node a port under its own name.

    Raises
    ------
    ManifestError
        As :func:`load_ssp`.
    """
    arch = load_ssp(path)
    ports: dict[str, str] = {name: name for name in arch.nodes}
    for name, decl in arch.components.items():
        fmu = arch.fmu_paths[name]
        if fmu is None:
            continue
        try:
            info = read_model_info(fmu)
        except VibError:
            continue  # load_components reports the FMU
        inverse = {v: k for k, v in decl.map.items()}
        for var in info.variables.values():
            if var.causality in ("input", "output") and var.alias_of is None:
                ref = f"{name}.{inverse.get(var.name, var.name)}"
                ports[ref] = ref
    return {
        "system": arch.name,
        "description": arch.description,
        "components": {
            name: {**decl.model_dump(exclude={"fmu"}), "fmu": str(arch.fmu_paths[name] or decl.fmu),
                   "unconnected": decl.unconnected if isinstance(decl.unconnected, str) else list(decl.unconnected)}
            for name, decl in arch.components.items()
        },
        "nodes": {name: node.model_dump(by_alias=True) for name, node in arch.nodes.items()},
        "connections": [c.model_dump(by_alias=True) for c in arch.connections],
        "inputs": [b.model_dump() for b in arch.inputs],
        "probes": {k: v.model_dump() for k, v in arch.probes.items()},
        "fuel": list(arch.fuel),
        "baseline_fuel": list(arch.baseline_fuel),
        "ports": ports,
    }
