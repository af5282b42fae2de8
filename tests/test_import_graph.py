"""The import graph of vib/: acyclic, and every import goes to an earlier stage.

Every ``import vib.x`` / ``from vib.x import`` / ``from vib import x`` is an edge, at module
top or inside a function alike (a lazy import still couples the modules). Each module has a
stage number (DESIGN.md: data flows one way, a stage imports only earlier stages and
``errors``); a new module must be given one here.
"""

from __future__ import annotations

import ast
from pathlib import Path

VIB = Path(__file__).resolve().parents[1] / "vib"

STAGE = {
    "errors": 0, "_forkserver_preload": 0,
    "fileio": 0.1,  # atomic writes and the output-folder checks (raise VibError)
    "literals": 0,  # names shared by the manifest, the contract and the criteria (no imports)
    "_kernel": 0, "_kernel.build": 0,  # the kernel's build (standard library only; also run by pip)
    "contract": 0.5,  # the results contract (pydantic models only), read and written by record
    "units": 1, "yamlio": 1, "archive": 1, "htmlparts": 1, "fmu_build": 1, "criteria": 1, "check_cli": 1, "report_cli": 1,
    "profile_curves": 1.5, "profile_sidecar": 1.5,  # profile stage: treatments; sidecar schema
    "profile_read": 1.6,  # profile stage: locating and reading the files (uses the sidecar)
    "profile_cache": 1.6,  # profile stage: cached fits (uses the treatments)
    "architecture": 1.9,  # the validated architecture without pydantic, as the simulation reads it
    "manifest": 2, "profile": 2,
    "fmu": 3,
    "roles": 4, "model_exchange": 4,
    "graph": 5,
    "record": 6,
    "stepping": 7,
    "master": 8, "kernel": 8,
    "engine": 9,
    "fuel": 10,
    "simulation": 11,
    "ssp": 12,
    "isolation": 13,
    "cluster": 13.5,  # Dask runs: isolation on workers, used by study
    "study": 14, "check": 14,
    "sampling": 1,  # sampling designs and Sobol estimators (numbers only)
    "profile_family": 2.5,  # generated mission families (reads their YAML)
    "uncertainty": 14.5,  # sampled studies and Sobol indices, over study
    "uncertainty_report": 14.6,  # its report section (imported by report.build by name)
    "optimize_search": 1,  # the optimisers (numpy only)
    "optimize_problem": 14.45,  # what vib optimize solves: variables, objectives, constraints
    "optimize": 14.5, "optimize_report": 14.5,  # optimisation over study runs; its report section
    "testing": 15,
    # the report package, along its seams (vib/report/*.py; "report" is its __init__)
    "report.data": 15.1, "report.figures": 15.2, "report.profile_plot": 15.3,
    "report.html": 15.3, "report.steps": 15.4, "report.build": 15.5, "report.cli": 15.6,
    "report": 15.7,
    "cli": 16,
    "__main__": 17,
    "__init__": 18,  # the public API, exported lazily
}  # fmt: skip


#: The one import that goes up a stage, and why (the cycle check ignores it too): reading an
#: architecture file dispatches on its format, and an SSP file (``.ssp``/``.ssd``, as a
#: manifest or as a system fragment) is read by vib.ssp, which builds manifest objects.
ALLOWED_UPWARD = {
    ("manifest", "ssp"): "file-format dispatch of load_architecture and system includes",
    ("architecture", "manifest"): "type annotations only (TYPE_CHECKING): the models an architecture holds",
}


def module_name(path: Path) -> str:
    """``report.data`` for vib/report/data.py, ``report`` for vib/report/__init__.py."""
    parts = path.relative_to(VIB).with_suffix("").parts
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def sources() -> list[Path]:
    """Every Python file of vib/, in packages too."""
    return sorted(VIB.rglob("*.py"))


def imports() -> dict[str, set[str]]:
    mods = {module_name(p) for p in sources()}

    def target(dotted: str) -> str:
        """The module ``vib.<dotted>`` is: the longest known prefix (a name in a module)."""
        parts = dotted.split(".")
        for n in range(len(parts), 0, -1):
            if ".".join(parts[:n]) in mods:
                return ".".join(parts[:n])
        return parts[0]

    edges: dict[str, set[str]] = {}
    for path in sources():
        name = module_name(path)
        out: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module == "vib":
                    out |= {a.name for a in node.names if a.name in mods}
                elif node.module.startswith("vib."):
                    base = node.module.removeprefix("vib.")
                    out |= {target(f"{base}.{a.name}") for a in node.names}
            elif isinstance(node, ast.Import):
                out |= {target(a.name.removeprefix("vib.")) for a in node.names
                        if a.name.startswith("vib.")}
        out.discard(name)
        edges[name] = {d for d in out if (name, d) not in ALLOWED_UPWARD}
    return edges


def test_every_module_has_a_stage() -> None:
    missing = sorted(set(imports()) - set(STAGE))
    assert not missing, f"give these modules a stage in tests/test_import_graph.py: {missing}"


def test_imports_go_to_earlier_stages_only() -> None:
    wrong = sorted(
        f"{src} (stage {STAGE[src]}) imports {dst} (stage {STAGE[dst]})"
        for src, dsts in imports().items() for dst in dsts
        if src in STAGE and dst in STAGE and STAGE[dst] >= STAGE[src]
    )
    assert not wrong, "\n".join(wrong)


def test_the_import_graph_is_acyclic() -> None:
    edges = imports()
    state: dict[str, int] = {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*path, node, nxt]))
            if nxt not in state:
                visit(nxt, [*path, node])
        state[node] = 2

    for module in sorted(edges):
        if module not in state:
            visit(module, [])


def test_the_engines_share_no_private_names() -> None:
    """No ``from vib.x import _private`` between modules (the kernel once reached into four)."""
    crossings = []
    for path in sources():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vib"):
                crossings += [f"{module_name(path)}: from {node.module} import {a.name}"
                              for a in node.names if a.name.startswith("_") and a.name != "__version__"]
    assert not crossings, "\n".join(crossings)
