"""The on-disk results contract: what vib writes into run and study folders, as pydantic models.

One model per file, each carrying :data:`SCHEMA_VERSION`; :mod:`vib.record` is the only
module that reads or writes these files, always through these models:

- :class:`RunSummary` -- ``runs/<run>/summary.json`` (written by :func:`vib.record.write_run`
  from :func:`vib.simulation.run_summary`, plus the study's ``run_id``/``label``/
  ``parameters``/``variant``);
- :class:`ParquetMeta` -- the schema metadata of ``timeseries.parquet`` (``vib.units``,
  ``vib.loops``, ``vib.schema``);
- :class:`StudyState` -- a study folder's ``study.json`` (the plan and each run's status);
- :class:`RunError` -- ``runs/<run>/error.json`` of a run that failed in a study.

Every number is SI in the unit its field name ends with (``_J``, ``_W``, ``_s``, ``_kg``,
``_kg_per_h``, ...). The models are strict (a string is not a number, a bool is not an
int), reject unknown fields and are frozen. Fields that older writers did not write have
defaults, so a folder of schema 1 (no ``schema_version``) loads.

Schema versions (one number for every file of the contract):

1. no ``schema_version`` field: values in the units the FMUs declared;
2. every column in SI with its SI unit; ``units``, ``terminated``, ``notes`` and
   ``run.engine`` in summary.json; ``schema_version`` in study.json and error.json.
   ``fuel_breakdown`` and ``weight`` were added within schema 2 (absent in its earlier
   folders).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from vib.literals import SCHEMA_VERSION, Domain, Interpolation

__all__ = [
    "SCHEMA_VERSION",
    "Criteria",
    "Domain",
    "FuelBreakdown",
    "FuelDelta",
    "GroupCriteria",
    "Interpolation",
    "ParquetMeta",
    "ProbeCriteria",
    "ProbeDecl",
    "Provenance",
    "RunError",
    "RunSummary",
    "StudyRun",
    "StudyState",
    "Termination",
    "Weight",
]

# SCHEMA_VERSION (the version of the results contract written by this vib, see the module
# docstring), the power domains of probes and the interpolants of the criteria live in
# vib.literals, which imports nothing: vib.criteria and vib.record use them without pydantic.

#: A parameter value of a study run (``--set component.parameter=value``).
Scalar = bool | int | float | str


def _empty_list() -> list[str]:
    """A new empty list: a list field's default factory. (``default_factory=list`` makes
    pydantic parse ``list``'s text signature with ``inspect.signature``, whose first use
    compiles the tokenizer's regular expressions: 3-7 ms of every ``vib run``.)"""
    return []


class _Model(BaseModel):
    # defer_build: a model's validator is built when it is first used, so a process builds
    # only what it validates (``vib run``: the summary and the Parquet metadata, not the
    # study files); a model validated inside another is built as part of that one
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, defer_build=True)

    def as_json(self) -> dict[str, Any]:
        """The fields that were given, as JSON values (what the file holds)."""
        return self.model_dump(mode="json", exclude_unset=True)


# --- summary.json: criteria ------------------------------------------------------------------


class ProbeDecl(_Model):
    """A probe as the manifest declared it."""

    signal: str = Field(description="recorded column, instance.variable")
    domain: Domain
    window: float = Field(description="window T of the filtered power [s]")
    total: bool = Field(True, description="counts in the total non-propulsive power (absent: schema 1)")


class Criteria(_Model):
    """Power criteria of one signal (seed §4; :class:`vib.criteria.PowerCriteria`)."""

    energy_J: float = Field(description="E(te) [J]")
    average_W: float = Field(description="P_avg [W]")
    peak_W: float = Field(description="P_peak, the maximum filtered power [W]")
    peak_time_s: float = Field(description="time of P_peak [s]")
    window_s: float = Field(description="window T [s]")


class ProbeCriteria(Criteria):
    """Criteria of one probe."""

    domain: Domain


class GroupCriteria(Criteria):
    """Criteria of the summed power of several probes (a domain, or the total)."""

    probes: list[str]


class FuelDelta(_Model):
    """The fuel-flow increase integrated over the run (:func:`vib.criteria.fuel_delta`)."""

    delta_kg: float = Field(description="∫ Δṁ_fuel dt [kg]")
    baseline_kg: float | None = Field(description="∫ ṁ_fuel,baseline dt [kg]; null without a baseline")
    delta_percent: float | None = Field(description="100 · delta_kg / baseline_kg [%]; null without a baseline")


class _FuelTerms(_Model):
    terms_kg: dict[str, float] = Field(description="shaft, bleed, ram_drag, [weight], total [kg]")
    baseline_kg: float
    weight_kg_per_kg: float = Field(description="fuel per kg of carried equipment [kg/kg]")


class PhaseFuel(_FuelTerms):
    """The fuel breakdown of one flight phase."""

    duration_s: float


class EngineFuel(_Model):
    """The fuel breakdown of one engine [kg] (``weight`` only with a declared equipment mass)."""

    shaft: float
    bleed: float
    ram_drag: float
    weight: float | None = None
    total: float
    baseline: float
    weight_kg_per_kg: float


class FuelBreakdown(_FuelTerms):
    """Itemised fuel of a run (:func:`vib.fuel.fuel_breakdown`, docs/data.md §9)."""

    engines: dict[str, EngineFuel]
    offtake_kg: float = Field(description="shaft + bleed + ram drag [kg] (= fuel.delta_kg)")
    fuel_power_W: float = Field(description="non-propulsive power as fuel power Δṁ_fuel · LHV, mission average [W]")
    fuel_flow_kg_per_h: float = Field(description="the same as a fuel flow [kg/h]")
    delta_percent: float | None = Field(description="100 · terms_kg.total / baseline_kg [%]")
    equipment_mass_kg: float | None
    phases: dict[str, PhaseFuel] | None = Field(None, description="absent when the profile has no phases")


class ComponentMass(_Model):
    kg: float
    source: str


class Weight(_Model):
    """The weight criterion (:func:`vib.fuel.weight_criterion`)."""

    equipment_kg: float
    by_component: dict[str, ComponentMass]
    by_system: dict[str, float]
    unmassed: list[str]
    fuel_kg: float | None = Field(description="fuel the carriage costs [kg]; null without a breakdown")
    fuel_kg_per_kg: float | None


# --- summary.json: the run -------------------------------------------------------------------


class LoopStats(_Model):
    max_iterations: int
    mean_iterations: float
    max_residual: float


class NodeStats(_Model):
    max_residual: float


class RunStats(_Model):
    steps: int
    recorded_points: int
    wall_time_s: float
    engine: dict[str, Any] = Field(default_factory=dict, description='{"name": "native" | "python", ...}')


class Termination(_Model):
    """An FMU asked to end the run: the result ends at ``time``."""

    time: float = Field(description="last consistent communication point [s]")
    fmu_time: float = Field(description="the FMU's own time when it asked [s]")
    instance: str
    reason: str | None


class FMUProvenance(_Model):
    file: str
    sha256: str
    fmi_version: str


class FileProvenance(_Model):
    file: str
    sha256: str


class GridProvenance(_Model):
    start: float
    stop: float
    step: float
    n_steps: int


class Provenance(_Model):
    """What identifies a run: inputs by content hash, and the versions that ran it."""

    vib_version: str
    fmpy_version: str
    numpy_version: str
    python: str
    platform: str
    manifest: str
    manifest_digest: str
    manifest_files: dict[str, str] = Field(description="file -> SHA-256")
    fmus: dict[str, FMUProvenance]
    profile: FileProvenance | None
    grid: GridProvenance
    engine: dict[str, Any] | None = Field(None, description="the engine that ran (as run.engine)")


class RunSummary(_Model):
    """``summary.json`` of a run folder.

    The criteria part (``interpolation`` ... ``fuel``) is documented field by field in
    :mod:`vib.criteria`; ``total`` counts the probes with ``total: true``.
    """

    schema_version: int = Field(1, description="absent in schema 1")
    architecture: str
    description: str
    probes: dict[str, ProbeDecl]
    fuel_signals: list[str]
    baseline_fuel_signals: list[str]
    interpolation: Interpolation
    start_s: float
    stop_s: float
    criteria: dict[str, ProbeCriteria]
    domains: dict[str, GroupCriteria]
    total: GroupCriteria | None
    fuel: FuelDelta | None
    fuel_breakdown: FuelBreakdown | None = None
    weight: Weight | None = None
    loops: dict[str, LoopStats]
    nodes: dict[str, NodeStats]
    run: RunStats
    units: dict[str, str] = Field(default_factory=dict, description="column -> SI unit")
    terminated: Termination | None = None
    notes: list[str] = Field(default_factory=_empty_list)
    provenance: Provenance
    # a study's run (vib.study.execute_run): its content address and where it came from
    run_id: str | None = None
    label: str | None = None
    parameters: dict[str, Scalar] = Field(default_factory=dict)
    variant: dict[str, str] = Field(default_factory=dict)


# --- timeseries.parquet ----------------------------------------------------------------------


class ParquetMeta(_Model):
    """The vib entries of ``timeseries.parquet``'s schema metadata (each a JSON text)."""

    schema_version: int = Field(1, description="b'vib.schema'; absent in schema 1")
    vib_version: str | None = Field(None, description="b'vib.version': the vib that wrote it (absent in early folders)")
    units: dict[str, str] = Field(default_factory=dict, description="b'vib.units': column -> unit")
    loops: list[str] = Field(default_factory=_empty_list, description="b'vib.loops': algebraic loop names")


# --- study folders ---------------------------------------------------------------------------


class StudySpec(_Model):
    """What a study run was made from (:class:`vib.study.RunSpec`)."""

    manifest: str
    profile: str | None = None
    parameters: tuple[tuple[str, Scalar], ...] = ()
    substitutions: tuple[tuple[str, str], ...] = ()
    label: str = ""
    variant: tuple[tuple[str, str], ...] = ()


class StudyRun(_Model):
    """One run of ``study.json``."""

    run_id: str
    folder: str = Field(description="run folder, relative to the study folder")
    architecture: str
    profile: str
    spec: StudySpec
    status: Literal["pending", "ok", "skipped", "failed"]
    error: str | None = None


class StudyState(_Model):
    """``study.json``: the plan of a study and each run's status."""

    schema_version: int = Field(1, description="absent in schema 1")
    vib_version: str
    runs: list[StudyRun]


class RunError(_Model):
    """``error.json`` of a run that failed in a study."""

    schema_version: int = Field(1, description="absent in schema 1")
    vib_version: str | None = Field(None, description="the vib that wrote it (absent in schema 1)")
    run_id: str
    error: str | None
