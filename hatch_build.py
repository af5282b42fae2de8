"""Build hook: compile the native stepping kernel when a wheel is built (``pip install``).

hatchling runs this for ``pip install .``, ``pip wheel .`` and ``pip install -e .``. The
kernel is a plain C library that vib loads with ctypes (it uses no Python C API), so it is
compiled by ``vib/_kernel/build.py`` with the C compiler Python was built with (or ``$CC``)
and the wheel is tagged ``py3-none-<platform>``: one wheel per platform, any Python 3.

* regular wheel: the library is compiled into a temporary folder and added to the wheel as
  ``vib/_kernel/libvib_kernel.so`` (``.dylib``, ``.dll``);
* editable install: the library is compiled next to its source, in the checkout
  (``vib/_kernel/``, ignored by git), where the editable import finds it.

No C compiler is an error that says what to install; ``VIB_NO_KERNEL=1`` builds a pure-Python
wheel without the kernel instead (vib then runs on its Python engine).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface
from packaging.tags import platform_tags

SKIP_ENV = "VIB_NO_KERNEL"


def _builder(root: Path) -> ModuleType:
    """vib/_kernel/build.py, loaded by path (vib itself is not importable while building)."""
    path = root / "vib" / "_kernel" / "build.py"
    spec = importlib.util.spec_from_file_location("_vib_kernel_build", path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _platform_tag() -> str:
    # the first tag of this interpreter's platform that promises no manylinux/musllinux
    # policy (the library links only the C library and libm, but is not audited)
    return next(t for t in platform_tags() if not t.startswith(("manylinux", "musllinux")))


class KernelBuildHook(BuildHookInterface):  # type: ignore[type-arg]
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        if self.target_name != "wheel":
            return
        if os.environ.get(SKIP_ENV, "").strip() not in ("", "0"):
            self.app.display_warning(f"{SKIP_ENV} is set: building vib without the native kernel "
                                     "(it will run on the Python engine)")
            return
        build = _builder(Path(self.root))
        name = build.library_name()
        if version == "editable":
            out = Path(self.root) / "vib" / "_kernel" / name
        else:
            self._tmp = tempfile.mkdtemp(prefix="vib-kernel-wheel-")
            out = Path(self._tmp) / name
        try:
            command = build.compile_library(out)
        except build.KernelBuildError as e:
            msg = (f"vib: cannot build the native stepping kernel: {e}\n"
                   f"(or set {SKIP_ENV}=1 to install vib without it; it then runs on the "
                   "Python engine)")
            raise RuntimeError(msg) from None
        self.app.display_info(f"vib: compiled the native kernel: {' '.join(command)}")
        if version != "editable":
            build_data["force_include"][str(out)] = f"vib/_kernel/{name}"
        build_data["pure_python"] = False
        build_data["tag"] = f"py3-none-{_platform_tag()}"

    def finalize(self, version: str, build_data: dict[str, Any], artifact_path: str) -> None:
        tmp = getattr(self, "_tmp", None)
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
