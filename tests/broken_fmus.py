"""Deliberately broken FMUs, built inside the test suite.

:func:`build_faulty` writes a small electric-load model (``electric_load`` role: inputs
``P_demand`` [W], ``V_bus`` [V]; outputs ``P_el = P_demand`` [W], ``I_bus = P_el / V_bus``
[A]) on the reference-FMU framework into a temporary source folder and compiles it with
:func:`vib.fmu_build.build_fmu`. Its parameter ``fault`` selects a misbehaviour that starts
at the first communication point t >= ``fault_time`` (both parameters can also be set from
a manifest; :func:`build_faulty` bakes their defaults in, for ``vib check``):

====  ==========  ============================================================================
code  name        what happens in doStep(t >= fault_time) / get
====  ==========  ============================================================================
0     none        a well-behaved load
1     segfault    writes through a null pointer (SIGSEGV)
2     hang        spins forever (a doStep that never returns)
3     error       logs "fault injected: ..." and returns Error
4     nan         P_el and I_bus become NaN
5     abort       calls abort() (SIGABRT)
6     leak        allocates and touches 16 MiB per step, returns Error when malloc fails
7     gate        waits (10 ms naps) until the file named by ``$FAULTY_GATE`` holds a number
                  >= t (a test steps a run through simulated time; no variable: no wait)
8     load        the shared library segfaults in a constructor, when it is loaded
                  (compiled in only when 8 is the default)
====  ==========  ============================================================================

The archive helpers (:func:`rewrite_fmu`, :func:`forge_declared_size`) make hostile variants
of any FMU: missing binary, path-traversal and absolute entries, symlinks, zip bombs,
malformed XML, a wrong FMI version; :func:`undeclare_feedthrough` makes the Faulty FMU's
model description hide that ``I_bus`` depends on ``V_bus``.
"""

from __future__ import annotations

import stat
import struct
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path

from vib.fmu_build import build_fmu

FAULTS = {
    "none": 0, "segfault": 1, "hang": 2, "error": 3, "nan": 4, "abort": 5, "leak": 6,
    "gate": 7, "load": 8,
}  # fmt: skip

_CONFIG = """\
#ifndef FAULTY_CONFIG_H
#define FAULTY_CONFIG_H
#define MODEL_IDENTIFIER Faulty
#define INSTANTIATION_TOKEN "{5d0f3c2e-7a41-4b8e-9c6d-1f2e3a4b5c6d}"
typedef enum {
    vr_P_demand = 1, vr_V_bus = 2, vr_P_el = 3, vr_I_bus = 4, vr_fault = 5, vr_fault_time = 6
} ValueReference;
typedef struct {
    double P_demand; double V_bus; double P_el; double I_bus; double fault; double fault_time;
    double leaked;
} ModelData;
#define FAULT_DEFAULT %(fault)d
#define FAULT_TIME_DEFAULT %(fault_time).17g
#endif
"""

_MODEL = r"""
#define _POSIX_C_SOURCE 200809L /* nanosleep, for the gate */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "component.h"

static volatile int *volatile nowhere = NULL;
static volatile unsigned long spin = 0;

#if FAULT_DEFAULT == 8
__attribute__((constructor)) static void crashWhenLoaded(void) { *nowhere = 8; }
#endif

void setStartValues(ModelInstance *comp) {
    M(P_demand) = 10000.0;
    M(V_bus) = 270.0;
    M(fault) = FAULT_DEFAULT;
    M(fault_time) = FAULT_TIME_DEFAULT;
    M(leaked) = 0.0;
    M(P_el) = 0.0;
    M(I_bus) = 0.0;
}

/* fault 7: the number in the file $FAULTY_GATE (-inf while unreadable; +inf when unset) */
static double gate(void) {
    const char *path = getenv("FAULTY_GATE");
    double value = -HUGE_VAL;
    FILE *f;
    if (path == NULL) return HUGE_VAL;
    f = fopen(path, "r");
    if (f == NULL) return value;
    if (fscanf(f, "%lf", &value) != 1) value = -HUGE_VAL;
    fclose(f);
    return value;
}

static int active(ModelInstance *comp, int code) {
    return (int)M(fault) == code && comp->time >= M(fault_time) - 1e-12;
}

Status calculateValues(ModelInstance *comp) {
    M(P_el) = M(P_demand);
    M(I_bus) = M(P_el) / M(V_bus);
    if (active(comp, 4)) {
        M(P_el) = NAN;
        M(I_bus) = NAN;
    }
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_P_demand: *value = M(P_demand); return OK;
        case vr_V_bus: *value = M(V_bus); return OK;
        case vr_P_el: *value = M(P_el); return OK;
        case vr_I_bus: *value = M(I_bus); return OK;
        case vr_fault: *value = M(fault); return OK;
        case vr_fault_time: *value = M(fault_time); return OK;
    }
    return refuseUnknown(comp, vr);
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_P_demand: M(P_demand) = value; return OK;
        case vr_V_bus: M(V_bus) = value; return OK;
        case vr_P_el: return refuseOutput(comp, vr, "P_el");
        case vr_I_bus: return refuseOutput(comp, vr, "I_bus");
        case vr_fault:
            if (!isParameterSettable(comp)) return refuseParameter(comp, vr, "fault");
            M(fault) = value;
            return OK;
        case vr_fault_time:
            if (!isParameterSettable(comp)) return refuseParameter(comp, vr, "fault_time");
            M(fault_time) = value;
            return OK;
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    (void)h;
    if ((int)M(fault) == 0 || t < M(fault_time) - 1e-12) return OK;
    switch ((int)M(fault)) {
        case 1: *nowhere = 42; return OK;
        case 2: for (;;) { spin++; }
        case 3: logError(comp, "fault injected: doStep refuses t=%g s", t); return Error;
        case 5: abort();
        case 7: {
            struct timespec nap = {0, 10000000L};
            while (gate() < t) nanosleep(&nap, NULL);
            return OK;
        }
        case 6: {
            size_t n = (size_t)16 << 20;
            char *block = malloc(n);
            if (block == NULL) {
                logError(comp, "fault injected: out of memory after %g MiB", M(leaked));
                return Error;
            }
            memset(block, 1, n);
            M(leaked) += 16.0;
            return OK; /* never freed: a leak */
        }
        default: return OK;
    }
}
"""

_FMI2 = """\
<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Faulty"
  guid="{5d0f3c2e-7a41-4b8e-9c6d-1f2e3a4b5c6d}" generationTool="vib tests/broken_fmus.py"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Faulty" needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="P_demand" valueReference="1" causality="input" variability="continuous">
      <Real unit="W" start="10000"/></ScalarVariable>
    <ScalarVariable name="V_bus" valueReference="2" causality="input" variability="continuous">
      <Real unit="V" start="270"/></ScalarVariable>
    <ScalarVariable name="P_el" valueReference="3" causality="output" variability="continuous">
      <Real unit="W"/></ScalarVariable>
    <ScalarVariable name="I_bus" valueReference="4" causality="output" variability="continuous">
      <Real unit="A"/></ScalarVariable>
    <ScalarVariable name="fault" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="%(fault)d"/></ScalarVariable>
    <ScalarVariable name="fault_time" valueReference="6" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="%(fault_time).17g"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1"/>
      <Unknown index="4" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""

_FMI3 = """\
<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Faulty"
  instantiationToken="{5d0f3c2e-7a41-4b8e-9c6d-1f2e3a4b5c6d}" generationTool="vib tests/broken_fmus.py"
  variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Faulty" needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="P_demand" valueReference="1" causality="input" variability="continuous" unit="W" start="10000"/>
    <Float64 name="V_bus" valueReference="2" causality="input" variability="continuous" unit="V" start="270"/>
    <Float64 name="P_el" valueReference="3" causality="output" variability="continuous" unit="W"/>
    <Float64 name="I_bus" valueReference="4" causality="output" variability="continuous" unit="A"/>
    <Float64 name="fault" valueReference="5" causality="parameter" variability="fixed" unit="1" start="%(fault)d"/>
    <Float64 name="fault_time" valueReference="6" causality="parameter" variability="fixed" unit="s" start="%(fault_time).17g"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1"/>
    <Output valueReference="4" dependencies="1 2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
"""


def build_faulty(work: Path, fmi: int, fault: str = "none", fault_time: float = 0.05) -> Path:
    """Compile the Faulty FMU with ``fault`` as its default misbehaviour.

    Parameters
    ----------
    work
        A folder for the sources and the built FMU (e.g. a pytest temporary folder).
    fmi
        2 or 3.
    fault
        One of :data:`FAULTS`.
    fault_time
        Time [s] from which the fault is active.

    Returns
    -------
    pathlib.Path
        ``work/<fault>-<fault_time>/fmi<fmi>/Faulty.fmu``.
    """
    code = FAULTS[fault]
    values = {"fault": code, "fault_time": fault_time}
    root = work / f"{fault}-{fault_time:g}"
    src = root / "src" / "Faulty"
    src.mkdir(parents=True, exist_ok=True)
    (src / "config.h").write_text(_CONFIG % values)
    (src / "model.c").write_text(_MODEL)
    (src / "FMI2.xml").write_text(_FMI2 % values)
    (src / "FMI3.xml").write_text(_FMI3 % values)
    # the framework comes from vib.fmu_build.source_root() / "common" (no sibling common/)
    return build_fmu(src, fmi, root)


class FaultyFMUs:
    """Session cache: ``faulty(fmi, fault, fault_time)`` builds each variant once."""

    def __init__(self, work: Path) -> None:
        self.work = work
        self._built: dict[tuple[int, str, float], Path] = {}

    def __call__(self, fmi: int, fault: str = "none", fault_time: float = 0.05) -> Path:
        key = (fmi, fault, fault_time)
        if key not in self._built:
            self._built[key] = build_faulty(self.work, fmi, fault, fault_time)
        return self._built[key]


# ---------------------------------------------------------------------------------------
# Hostile archives and lying model descriptions

Entry = tuple[zipfile.ZipInfo, bytes]


def rewrite_fmu(
    src: Path,
    dest: Path,
    *,
    keep: Callable[[str], bool] = lambda name: True,
    replace: Mapping[str, bytes] | None = None,
    add: Mapping[str, bytes] | None = None,
    edit_xml: Callable[[str], str] | None = None,
    extra: list[Entry] | None = None,
) -> Path:
    """Copy an FMU archive entry by entry, changing it on the way.

    Parameters
    ----------
    keep
        Entries for which it returns False are dropped.
    replace
        New contents for existing entries.
    add
        New entries (written as given, even with unsafe names).
    edit_xml
        Applied to the text of ``modelDescription.xml``.
    extra
        Raw ``(ZipInfo, data)`` entries, e.g. a symlink.
    """
    replace = dict(replace or {})
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            if not keep(info.filename):
                continue
            data = replace.get(info.filename, zin.read(info))
            if info.filename == "modelDescription.xml" and edit_xml is not None:
                data = edit_xml(data.decode()).encode()
            zout.writestr(info, data)
        for name, data in (add or {}).items():
            zout.writestr(zipfile.ZipInfo(name), data)
        for info, data in extra or []:
            zout.writestr(info, data)
    return dest


def undeclare_feedthrough(faulty_fmu: Path, dest: Path) -> Path:
    """A copy of a Faulty FMU whose ModelStructure says I_bus depends on P_demand only.

    The binary still computes ``I_bus = P_el / V_bus``: an undeclared direct feedthrough.
    """

    def edit(xml: str) -> str:
        for old in ('<Unknown index="4" dependencies="1 2"/>', '<Output valueReference="4" dependencies="1 2"/>'):
            xml = xml.replace(old, old.replace('"1 2"', '"1"'))
        return xml

    return rewrite_fmu(faulty_fmu, dest, edit_xml=edit)


def symlink_entry(name: str, target: str) -> Entry:
    """A zip entry that unzip tools would create as a symbolic link ``name -> target``."""
    info = zipfile.ZipInfo(name)
    info.create_system = 3  # Unix
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info, target.encode()


def forge_declared_size(path: Path, name: str, size: int) -> None:
    """Overwrite the uncompressed size that the zip headers declare for one entry.

    Patches both the local file header and the central directory record (the data and its
    CRC stay as they are), to make a header that lies about the size.
    """
    data = bytearray(path.read_bytes())
    encoded = name.encode()
    patched = 0
    pos = 0
    while True:
        pos = data.find(b"PK\x03\x04", pos)
        if pos < 0:
            break
        name_len = struct.unpack_from("<H", data, pos + 26)[0]
        if data[pos + 30 : pos + 30 + name_len] == encoded:
            struct.pack_into("<I", data, pos + 22, size)
            patched += 1
        pos += 4
    pos = 0
    while True:
        pos = data.find(b"PK\x01\x02", pos)
        if pos < 0:
            break
        name_len = struct.unpack_from("<H", data, pos + 28)[0]
        if data[pos + 46 : pos + 46 + name_len] == encoded:
            struct.pack_into("<I", data, pos + 24, size)
            patched += 1
        pos += 4
    assert patched == 2, f"entry {name!r} not found in both headers of {path}"
    path.write_bytes(bytes(data))


_SHARED: dict[int, FaultyFMUs] = {}


def shared_faulty(tmp_path_factory: object) -> FaultyFMUs:
    """One :class:`FaultyFMUs` per test session (keyed by the session's path factory)."""
    key = id(tmp_path_factory)
    if key not in _SHARED:
        mktemp = getattr(tmp_path_factory, "mktemp")
        _SHARED[key] = FaultyFMUs(Path(mktemp("faulty_fmus")))
    return _SHARED[key]
