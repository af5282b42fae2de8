"""Stage 1b, cache: spline fits of profile channels, content-addressed, in the user cache.

Fitting a long or smoothed channel (GCV, the smoothing spline, a windowed fit of 10^7
samples) costs seconds to minutes; the fit depends only on the data file's bytes, the
channel's name, unit, treatment options and the time unit, and on the code that fits. Its key
is the SHA-256 of those (with vib's, numpy's and scipy's versions), so a changed data file,
sidecar option or version gives a new key and a new fit; nothing is ever invalidated in place.

Where: ``$VIB_PROFILE_CACHE`` if set (``off`` disables the cache), else
``$XDG_CACHE_HOME/vib/profiles``, else ``~/.cache/vib/profiles``: one ``<key>.npz`` per channel
(the spline's knots, coefficients and degree, or the windowed fit's coefficients, and the
fit's summary, continuity and residuals as JSON), written atomically (:mod:`vib.fileio`) so
that concurrent runs see a whole entry or none. The user cache rather than the profile's
folder: profile folders are often read-only or shared (a repository checkout), and one place
is one thing to delete. Entries are never pruned by vib; delete the folder at any time. A
cache hit rebuilds the same arrays, so evaluation gives the same bits as the fit itself.

Only spline treatments (``interpolate``, ``smooth``) of at least :data:`MIN_SAMPLES`
samples are cached: below that, fitting is faster than reading a file. A cache that cannot
be read or written is skipped (logged at debug level): the fit is then computed as without it.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import os
import zipfile
from dataclasses import astuple
from pathlib import Path
from typing import Any

import numpy as np

from vib import __version__, profile_curves
from vib.fileio import atomic_write
from vib.profile_curves import Curve, CurveSpec, FitResult

__all__ = ["MIN_SAMPLES", "cache_folder", "cache_key", "load_fit", "store_fit"]

_log = logging.getLogger(__name__)

#: Fewest samples of a channel whose fit is cached.
MIN_SAMPLES = 1000
_FORMAT = 1  # layout of an entry; part of the key


def cache_folder() -> Path | None:
    """The cache folder, or None when ``VIB_PROFILE_CACHE=off``."""
    explicit = os.environ.get("VIB_PROFILE_CACHE")
    if explicit is not None:
        return None if explicit.strip().lower() in ("", "off", "0", "no", "false") else Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME")
    return (Path(base) if base else Path.home() / ".cache") / "vib" / "profiles"


def cache_key(data_sha256: str, channel: str, spec: CurveSpec, unit: tuple[float, float],
              time_unit: tuple[float, float]) -> str:  # fmt: skip
    """SHA-256 of everything a channel's fit depends on."""
    import scipy

    parts = {
        "format": _FORMAT,
        "data": data_sha256,
        "channel": channel,
        "spec": [repr(v) for v in astuple(spec)],
        "unit": [repr(v) for v in unit],  # factor, offset to SI
        "time_unit": [repr(v) for v in time_unit],
        "versions": [__version__, np.__version__, scipy.__version__],
        # the fitting's sizes: which path a series takes and how it is windowed
        "windows": [profile_curves.WHOLE_SERIES_MAX, profile_curves.WINDOW_CORE,
                    profile_curves.GCV_WINDOW, profile_curves.GCV_WINDOWS,
                    sorted(profile_curves.INTERP_OVERLAP.items())],
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


def _cacheable(spec: CurveSpec, n: int) -> bool:
    return spec.treatment in ("interpolate", "smooth") and n >= MIN_SAMPLES


def load_fit(key: str, spec: CurveSpec, times: Any, values: Any) -> FitResult | None:
    """The cached fit for ``key`` on these samples, or None (a miss or an unreadable entry)."""
    folder = cache_folder()
    if folder is None or not _cacheable(spec, times.size):
        return None
    path = folder / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as entry:
            meta = json.loads(str(entry["meta"]))
            coefs = entry["coefs"]  # a new array read from the file, no further copy
            knots = entry["knots"] if "knots" in entry.files else None
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as e:
        _log.debug("profile cache entry %s unreadable (%s); fitting again", path, e)
        return None
    if not _vector(coefs) or (knots is not None and not _vector(knots)):
        _log.debug("profile cache entry %s is not float64 vectors; fitting again", path)
        return None
    coefs.setflags(write=False)
    if knots is not None:
        from scipy.interpolate import BSpline

        spline = BSpline.construct_fast(knots, coefs, int(meta["degree"]), extrapolate=True)
        curve = Curve(spec.treatment, times, values, spline, int(meta["degree"]))
    else:
        if coefs.size != int(meta["n_coefs"]) or times.size != int(meta["n_samples"]):
            return None
        curve = Curve(spec.treatment, times, values, None, int(meta["degree"]), coefs,
                      int(meta["pad"]), int(meta["first"]), int(meta["last"]))  # fmt: skip
    _log.debug("profile cache hit %s", path)
    return FitResult(curve, int(meta["continuity"]), meta["residual_rms"], meta["residual_max"], meta["summary"])


def _vector(array: Any) -> bool:
    return isinstance(array, np.ndarray) and array.dtype == np.float64 and array.ndim == 1


def store_fit(key: str, spec: CurveSpec, fit: FitResult) -> None:
    """Write the fit under ``key`` (atomically); failures are logged and ignored."""
    folder = cache_folder()
    curve = fit.curve
    if folder is None or not _cacheable(spec, curve.times.size):
        return
    meta: dict[str, Any] = {
        "degree": curve.degree, "continuity": fit.continuity, "residual_rms": fit.residual_rms,
        "residual_max": fit.residual_max, "summary": fit.summary, "n_samples": int(curve.times.size),
    }  # fmt: skip
    arrays: dict[str, Any]
    if curve.spline is not None:
        arrays = {"knots": np.asarray(curve.spline.t), "coefs": np.asarray(curve.spline.c)}
        meta["degree"] = int(curve.spline.k)
    else:
        assert curve.coefs is not None
        arrays = {"coefs": curve.coefs}
        meta.update(n_coefs=int(curve.coefs.size), pad=curve.pad, first=curve.first, last=curve.last)
    arrays["meta"] = np.array(json.dumps(meta))

    def write(f: io.BufferedIOBase) -> None:
        np.savez(f, **arrays)

    try:
        atomic_write(folder / f"{key}.npz", write)  # type: ignore[arg-type]
    except OSError as e:
        _log.debug("profile cache %s not writable (%s)", folder, e)
