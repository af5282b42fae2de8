"""Sampling designs and variance-based sensitivity for ``vib compare --sample`` (:mod:`vib.uncertainty`).

Uncertain inputs (``--vary comp.param=DIST``: ``lo:hi`` uniform, ``normal(mu,sigma[,lo,hi])``
truncated normal) are drawn with a seeded design from :mod:`scipy.stats.qmc` (Latin
hypercube, scrambled Sobol' points, or Saltelli's A/B/AB matrices), and
:func:`sobol_indices` estimates first-order (Saltelli et al. 2010) and total (Jansen 1999)
Sobol indices with bootstrap confidence intervals. Numbers only: nothing here knows of
manifests or runs (that is :mod:`vib.uncertainty`). References: docs/uncertainty.md.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from vib.errors import StudyError

__all__ = [
    "BOOTSTRAP",
    "CONFIDENCE",
    "METHODS",
    "Design",
    "Distribution",
    "Method",
    "UncertainInput",
    "check_sample_size",
    "draw",
    "parse_distribution",
    "parse_vary",
    "saltelli_unit",
    "sobol_indices",
]

Array = npt.NDArray[np.float64]
Method = Literal["lhs", "sobol", "saltelli"]
METHODS: tuple[Method, ...] = ("lhs", "sobol", "saltelli")

#: bootstrap resamples of the Sobol indices and their confidence level
BOOTSTRAP = 1000
CONFIDENCE = 0.95

# ---------------------------------------------------------------------------------------
# Uncertain inputs


@dataclass(frozen=True, slots=True)
class Distribution:
    """A marginal distribution: uniform on [lo, hi], or normal (optionally truncated)."""

    kind: Literal["uniform", "normal"]
    lo: float = -math.inf
    hi: float = math.inf
    mean: float = math.nan
    sd: float = math.nan

    def ppf(self, u: Array) -> Array:
        """Values at the quantiles ``u`` in [0, 1) (the inverse CDF)."""
        if self.kind == "uniform":
            return self.lo + u * (self.hi - self.lo)
        from scipy.stats import norm, truncnorm

        # a quantile of exactly 0 (possible in a scrambled Sobol point) maps to the lower
        # bound of a truncated normal, to -inf for a plain one: keep it inside (0, 1)
        q = np.clip(u, 1e-12, 1.0 - 1e-12)
        if math.isinf(self.lo) and math.isinf(self.hi):
            return np.asarray(norm.ppf(q, loc=self.mean, scale=self.sd), dtype=np.float64)
        a, b = (self.lo - self.mean) / self.sd, (self.hi - self.mean) / self.sd
        return np.asarray(truncnorm.ppf(q, a, b, loc=self.mean, scale=self.sd), dtype=np.float64)

    def describe(self) -> str:
        if self.kind == "uniform":
            return f"uniform({self.lo:g}, {self.hi:g})"
        bounds = "" if math.isinf(self.lo) and math.isinf(self.hi) else f", {self.lo:g}, {self.hi:g}"
        return f"normal({self.mean:g}, {self.sd:g}{bounds})"

    def as_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind}
        if self.kind == "normal":
            d |= {"mean": self.mean, "sd": self.sd}
        if math.isfinite(self.lo):
            d["lo"] = self.lo
        if math.isfinite(self.hi):
            d["hi"] = self.hi
        return d


@dataclass(frozen=True, slots=True)
class UncertainInput:
    """One uncertain input: its distribution and the parameters it sets.

    ``targets`` are ``(architecture or None, "component.parameter")``: an unqualified target
    applies to every architecture (and must exist in each), a qualified one only to the
    architecture of that name or manifest stem.
    """

    name: str
    targets: tuple[tuple[str | None, str], ...]
    dist: Distribution


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NORMAL = re.compile(rf"normal\(\s*({_NUMBER})\s*,\s*({_NUMBER})\s*(?:,\s*({_NUMBER})\s*,\s*({_NUMBER})\s*)?\)$")
_UNIFORM = re.compile(rf"({_NUMBER})\s*:\s*({_NUMBER})$")
_TARGET = re.compile(r"(?:([A-Za-z0-9_.\-]+):)?([A-Za-z_][\w/]*\.[^\s,=:]+)$")


def parse_distribution(text: str, where: str) -> Distribution:
    """``lo:hi``, ``normal(mean,sd)`` or ``normal(mean,sd,lo,hi)`` -> a :class:`Distribution`.

    Raises
    ------
    StudyError
        Another spelling, lo >= hi, sd <= 0, a non-finite number.
    """
    text = text.strip()
    expected = "expected lo:hi (uniform), normal(mean,sd) or normal(mean,sd,lo,hi)"
    m = _UNIFORM.match(text)
    if m:
        lo, hi = float(m[1]), float(m[2])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            msg = f"{where}: the bounds must be finite numbers"
            raise StudyError(msg)
        if not lo < hi:
            msg = f"{where}: the lower bound {lo:g} must be below the upper bound {hi:g}"
            raise StudyError(msg)
        return Distribution("uniform", lo, hi)
    m = _NORMAL.match(text)
    if m:
        mean, sd = float(m[1]), float(m[2])
        lo, hi = (float(m[3]), float(m[4])) if m[3] is not None else (-math.inf, math.inf)
        if not all(math.isfinite(v) for v in (mean, sd)) or sd <= 0:
            msg = f"{where}: the standard deviation must be a positive finite number (got {m[2]})"
            raise StudyError(msg)
        if m[3] is not None and not lo < hi:
            msg = f"{where}: the truncation bound {lo:g} must be below {hi:g}"
            raise StudyError(msg)
        if m[3] is not None and not lo <= mean <= hi:
            msg = f"{where}: the mean {mean:g} must lie within the truncation [{lo:g}, {hi:g}]"
            raise StudyError(msg)
        return Distribution("normal", lo, hi, mean, sd)
    msg = f"{where}: cannot read the distribution {text!r}; {expected}"
    raise StudyError(msg)


def parse_vary(items: Sequence[str]) -> list[UncertainInput]:
    """``--vary [NAME=][ARCH:]comp.param[,...]=DIST`` items -> uncertain inputs (in order).

    The input is called NAME when given, else by its keys.

    Raises
    ------
    StudyError
        One line per bad item: no ``=``, a key that is not ``comp.param``, a bad
        distribution, a parameter varied twice, a bad or repeated name.
    """
    problems: list[str] = []
    inputs: list[UncertainInput] = []
    seen: dict[tuple[str | None, str], str] = {}
    for item in items:
        where = f"--vary {item}"
        label = None
        if item.count("=") == 2:
            label, _, rest = item.partition("=")
            if not re.fullmatch(r"[A-Za-z_][\w\-]*", label.strip()):
                problems.append(f"{where}: the input name {label.strip()!r} must be a word (letters, digits, _ and -)")
                continue
            label = label.strip()
            if any(u.name == label for u in inputs):
                problems.append(f"{where}: there is already an input named {label!r}")
                continue
        else:
            rest = item
        key, sep, dist_text = rest.partition("=")
        if not sep or not key.strip() or not dist_text.strip():
            problems.append(f"{where}: expected [NAME=][ARCH:]component.parameter=DIST (DIST: lo:hi, normal(mean,sd) "
                            "or normal(mean,sd,lo,hi))")
            continue
        targets: list[tuple[str | None, str]] = []
        for part in key.split(","):
            m = _TARGET.match(part.strip())
            if m is None:
                problems.append(f"{where}: {part.strip()!r} is not component.parameter (or ARCH:component.parameter)")
                continue
            target = (m[1], m[2])
            if target in seen:
                problems.append(f"{where}: {part.strip()} is already varied by --vary {seen[target]}")
                continue
            seen[target] = item
            targets.append(target)
        try:
            dist = parse_distribution(dist_text, where)
        except StudyError as e:
            problems.append(str(e))
            continue
        if targets and len(targets) == len(key.split(",")):
            inputs.append(UncertainInput(label or key.strip(), tuple(targets), dist))
    if problems:
        raise StudyError("\n".join(problems))
    return inputs


# ---------------------------------------------------------------------------------------
# Sampling designs


@dataclass(frozen=True, slots=True)
class Design:
    """The drawn parameter sets: ``unit`` quantiles in [0, 1) and ``points``, the input values (rows x inputs).

    ``roles`` names each row: ``"sample"`` (Latin hypercube, Sobol) or, for the Saltelli
    design, ``"A"``, ``"B"`` and ``"AB<i>"`` (A with column i taken from B), N rows each.
    """

    method: Method
    seed: int
    n: int
    inputs: tuple[UncertainInput, ...]
    unit: Array
    points: Array
    roles: tuple[str, ...]

    @property
    def distribution_rows(self) -> list[int]:
        """Rows that are independent draws of the inputs (A and B for the Saltelli design)."""
        return [i for i, r in enumerate(self.roles) if r in ("sample", "A", "B")]

    def as_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "seed": self.seed,
            "n": self.n,
            "rows": len(self.roles),
            "inputs": [
                {"name": u.name, "distribution": u.dist.as_dict(), "spelling": u.dist.describe(),
                 "targets": [{"architecture": a, "parameter": p} for a, p in u.targets]}
                for u in self.inputs
            ],
            "samples": [
                {"index": i, "role": r, "values": {u.name: float(self.points[i, j]) for j, u in enumerate(self.inputs)}}
                for i, r in enumerate(self.roles)
            ],
        }


def _is_power_of_two(n: int) -> bool:
    return n >= 1 and n & (n - 1) == 0


def check_sample_size(n: int, method: Method) -> None:
    """Refuse N < 2, and N not a power of 2 for the Sobol-based designs.

    Raises
    ------
    StudyError
        With the nearest valid sizes.
    """
    if n < 2:
        msg = f"--sample {n}: at least 2 samples are needed for a distribution"
        raise StudyError(msg)
    if method in ("sobol", "saltelli") and not _is_power_of_two(n):
        lower = 1 << (n.bit_length() - 1)
        msg = (f"--sample {n}: the {method} design needs a power of 2 (its balance properties hold "
               f"only then); try {lower} or {lower * 2}")
        raise StudyError(msg)


def saltelli_unit(k: int, n: int, seed: int) -> tuple[Array, Array]:
    """Saltelli's two independent N x k quasi-random matrices A and B on [0, 1)^k.

    The first and last k columns of one scrambled Sobol sequence of dimension 2k
    (Saltelli 2010 §3), ``n`` a power of 2.
    """
    from scipy.stats import qmc

    base = qmc.Sobol(2 * k, scramble=True, rng=seed).random_base2(int(n).bit_length() - 1)
    return base[:, :k], base[:, k:]


def draw(inputs: Sequence[UncertainInput], n: int, seed: int, method: Method = "lhs") -> Design:
    """Draw the parameter sets of a study, reproducibly for a given seed.

    ``lhs``: N rows of a scrambled Latin hypercube; ``sobol``: the first N points of a
    scrambled Sobol sequence (N a power of 2); ``saltelli``: A, B and the k matrices
    A_B^(i), N (k + 2) rows.

    Raises
    ------
    StudyError
        No inputs, a bad sample size.
    """
    from scipy.stats import qmc

    if not inputs:
        msg = "--sample needs at least one --vary"
        raise StudyError(msg)
    check_sample_size(n, method)
    k = len(inputs)
    if method == "lhs":
        unit = qmc.LatinHypercube(k, scramble=True, rng=seed).random(n)
        roles = ("sample",) * n
    elif method == "sobol":
        unit = qmc.Sobol(k, scramble=True, rng=seed).random_base2(n.bit_length() - 1)
        roles = ("sample",) * n
    else:
        a, b = saltelli_unit(k, n, seed)
        blocks = [a, b]
        for i in range(k):
            ab = a.copy()
            ab[:, i] = b[:, i]
            blocks.append(ab)
        unit = np.vstack(blocks)
        roles = ("A",) * n + ("B",) * n + tuple(r for i in range(k) for r in (f"AB{i + 1}",) * n)
    values = np.column_stack([u.dist.ppf(unit[:, j]) for j, u in enumerate(inputs)])
    return Design(method, seed, n, tuple(inputs), unit, values, roles)


# ---------------------------------------------------------------------------------------
# Variance-based sensitivity


def sobol_indices(
    f_a: Array, f_b: Array, f_ab: Array, *, bootstrap: int = BOOTSTRAP, confidence: float = CONFIDENCE,
    seed: int = 0,
) -> dict[str, Any]:
    """First-order and total Sobol indices from Saltelli's design, with bootstrap intervals.

    With V = Var[f(A) ∪ f(B)] (population variance of the 2N outputs) and the outputs
    centred on the mean of f(A) ∪ f(B) (Sobol' 2001; it matters for S1 only)::

        S1_i = mean_j( f(B)_j (f(A_B^i)_j - f(A)_j) ) / V          Saltelli 2010, Table 2 (b)
        ST_i = mean_j( (f(A)_j - f(A_B^i)_j)^2 ) / (2 V)           Jansen 1999, Table 2 (f)

    The confidence intervals are percentile intervals of ``bootstrap`` resamples of the
    rows j (the same rows for A, B and every A_B^i), drawn with ``seed``.

    Parameters
    ----------
    f_a, f_b
        Outputs at the rows of A and B, shape (N,).
    f_ab
        Outputs at the rows of A_B^i, shape (k, N).

    Returns
    -------
    dict
        ``n``, ``variance``, ``S1``, ``ST`` (k values each), ``S1_ci``, ``ST_ci``
        ([low, high] each), ``confidence``, ``bootstrap``; the indices are ``None`` when the
        output does not vary (V = 0).
    """
    f_a, f_b, f_ab = np.asarray(f_a, float), np.asarray(f_b, float), np.atleast_2d(np.asarray(f_ab, float))
    n, k = f_a.size, f_ab.shape[0]

    def estimate(a: Array, b: Array, ab: Array) -> tuple[Array, Array, Array]:
        both = np.concatenate([a, b], axis=-1)
        var = np.var(both, axis=-1)
        # centred outputs (Sobol' 2001): S1's numerator is unchanged in expectation, and a
        # large mean (a 65 kg fuel delta varying by 1 kg) no longer inflates its variance
        mean = np.mean(both, axis=-1, keepdims=True)
        a, b, ab = a - mean, b - mean, ab - mean[..., None, :]
        # a resample (or an output) without variance gives NaN: left out of the intervals
        with np.errstate(divide="ignore", invalid="ignore"):
            s1 = np.mean(b[..., None, :] * (ab - a[..., None, :]), axis=-1) / var[..., None]
            st = 0.5 * np.mean((a[..., None, :] - ab) ** 2, axis=-1) / var[..., None]
        return var, s1, st

    var, s1, st = estimate(f_a, f_b, f_ab)
    out: dict[str, Any] = {"n": n, "variance": float(var), "confidence": confidence, "bootstrap": bootstrap}
    scale = float(np.max(np.abs(np.concatenate([f_a, f_b])), initial=0.0))
    if not var > (1e-12 * scale) ** 2:  # constant up to rounding (e.g. a declared mass)
        return out | {"S1": None, "ST": None, "S1_ci": None, "ST_ci": None}
    rng = np.random.default_rng(seed)
    boot_s1, boot_st = [], []
    chunk = max(1, 2_000_000 // max(n * (k + 2), 1))
    ab_t = f_ab.T  # (N, k)
    for start in range(0, bootstrap, chunk):
        idx = rng.integers(0, n, size=(min(chunk, bootstrap - start), n))
        _v, bs1, bst = estimate(f_a[idx], f_b[idx], np.moveaxis(ab_t[idx], -1, -2))
        boot_s1.append(bs1)
        boot_st.append(bst)
    tail = 100.0 * (1.0 - confidence) / 2.0

    def ci(samples: list[Array]) -> list[list[float]]:
        lo, hi = np.nanpercentile(np.concatenate(samples, axis=0), [tail, 100.0 - tail], axis=0)
        return [[float(a), float(b)] for a, b in zip(lo, hi, strict=True)]

    return out | {"S1": [float(v) for v in s1], "ST": [float(v) for v in st], "S1_ci": ci(boot_s1), "ST_ci": ci(boot_st)}
