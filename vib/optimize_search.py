"""The optimisers of ``vib optimize`` (:mod:`vib.optimize`): numpy only, no vib imports.

Deterministic given their :class:`numpy.random.Generator`: every draw happens while
proposing, so a rerun proposes the same designs. ``evaluate(X, generation)`` returns the
objectives ``F`` (one row per design) and the total constraint violations ``CV`` of a batch
``X`` of designs; the optimisers never call it on one design at a time, so a batch is one
set of parallel study runs. Differential evolution (Storn & Price 1997, best/1/bin with
dither, Deb's 2000 feasibility rules) with a compass-search polish for one objective;
NSGA-II (Deb et al. 2002: constrained domination, SBX, polynomial mutation) for several.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

__all__ = ["differential_evolution", "dominates", "nsga2", "polish"]

Array = npt.NDArray[np.float64]


class Coordinate(Protocol):
    """What the polish needs of a design variable (:class:`vib.optimize_problem.Variable`)."""

    @property
    def kind(self) -> str: ...
    @property
    def low(self) -> float: ...
    @property
    def high(self) -> float: ...
    def decode(self, gene: float) -> Any: ...

# ---------------------------------------------------------------------------------------
# The optimisers (deterministic given the Generator; every draw happens while proposing)


def _latin_hypercube(n: int, low: Array, high: Array, rng: np.random.Generator) -> Array:
    """``n`` points, one in each of ``n`` equal strata per dimension (McKay et al. 1979)."""
    d = len(low)
    u = (np.argsort(rng.random((d, n)), axis=1).T + rng.random((n, d))) / n
    return low + u * (high - low)


def _better(f_a: float, cv_a: float, f_b: float, cv_b: float) -> bool:
    """Deb's feasibility rules: feasible beats infeasible, then lower objective, then lower violation."""
    if cv_a == 0.0 and cv_b == 0.0:
        return f_a <= f_b
    if cv_a == 0.0 or cv_b == 0.0:
        return cv_a == 0.0
    return cv_a <= cv_b


def differential_evolution(evaluate: Callable[[Array, int], tuple[Array, Array]], low: Array, high: Array,
                            population: int, generations: int, rng: np.random.Generator,
                            tol: float, decode: Callable[[Array], Any]) -> tuple[str, Array, float, float, int]:
    """DE/best/1/bin (Storn & Price 1997) with dither F ~ U(0.5, 1) per generation and CR 0.7
    (scipy's defaults), Deb's feasibility rules for selection, out-of-bounds trial coordinates
    redrawn uniformly (as scipy does).

    Returns why it stopped, the best member (genome, objective, violation) and the last
    generation's number."""
    d = len(low)
    pop = _latin_hypercube(population, low, high, rng)
    F, CV = evaluate(pop, 0)
    f = F[:, 0]

    def best_member() -> int:
        best = 0
        for i in range(1, population):
            if _better(f[i], CV[i], f[best], CV[best]) and not (f[i] == f[best] and CV[i] == CV[best]):
                best = i
        return best

    for g in range(1, generations):
        feasible = CV == 0.0
        if (feasible.all() and np.isfinite(f).all() and float(np.std(f)) <= tol * abs(float(np.mean(f)))) or \
                len({json.dumps(decode(x), sort_keys=True) for x in pop}) == 1:
            b = best_member()
            return "converged", pop[b].copy(), float(f[b]), float(CV[b]), g - 1
        best = best_member()
        scale = rng.uniform(0.5, 1.0)
        trials = np.empty_like(pop)
        for i in range(population):
            r1, r2 = rng.choice([j for j in range(population) if j not in (i, best)], 2, replace=False)
            mutant = pop[best] + scale * (pop[r1] - pop[r2])
            cross = rng.random(d) < 0.7
            cross[rng.integers(d)] = True
            trial = np.where(cross, mutant, pop[i])
            outside = (trial < low) | (trial > high)
            trial[outside] = low[outside] + rng.random(int(outside.sum())) * (high - low)[outside]
            trials[i] = trial
        Ft, CVt = evaluate(trials, g)
        for i in range(population):
            if _better(Ft[i, 0], CVt[i], f[i], CV[i]):
                pop[i], f[i], CV[i] = trials[i], Ft[i, 0], CVt[i]
    b = best_member()
    return "generations", pop[b].copy(), float(f[b]), float(CV[b]), generations - 1


def polish(evaluate: Callable[[Array, int], tuple[Array, Array]], x: Array, f: float, cv: float,
            variables: Sequence[Coordinate], first_generation: int, tol_x: float, iterations: int) -> str:
    """Refine the best design by a compass (pattern) search (Kolda, Lewis & Torczon 2003, §3).

    Each iteration polls, as one batch, ``x ± step`` along every real coordinate, and moves
    to the best poll by Deb's rules; when none improves, a second batch polls ``x ± 1`` along
    every integer coordinate (slots are left as they are); when that fails too, the real
    steps halve. It starts at a tenth of each
    range and stops once every step is below ``tol_x`` times its range (or after
    ``iterations`` batches). This does the job of scipy's final polish (L-BFGS-B there),
    without gradients, in parallel batches, and lands on an active constraint from the
    feasible side. Returns why it stopped."""
    real = [j for j, v in enumerate(variables) if v.kind == "real"]
    integer = [j for j, v in enumerate(variables) if v.kind == "integer"]
    if not real and not integer:
        return "nothing to polish"
    span = np.array([v.high - v.low for v in variables])
    step = 0.1 * span
    x = x.copy()
    for j in integer:  # the cell centre: the design's value
        x[j] = float(variables[j].decode(float(x[j])))
    batch = first_generation
    for _ in range(iterations):
        moved = False
        for coords in (real, integer):  # integers are polled only when the real polls fail
            polls = []
            for j in coords:
                for sign in (1.0, -1.0):
                    p = x.copy()
                    if variables[j].kind == "real":
                        p[j] = min(max(x[j] + sign * step[j], variables[j].low), variables[j].high)
                    else:
                        p[j] = x[j] + sign
                    if p[j] != x[j] and variables[j].low <= p[j] <= variables[j].high:
                        polls.append(p)
            if not polls:
                continue
            F, CV = evaluate(np.array(polls), batch)
            batch += 1
            best = None
            for i in range(len(polls)):
                improves = _better(F[i, 0], CV[i], f, cv) and not (F[i, 0] == f and CV[i] == cv)
                if improves and (best is None or _better(F[i, 0], CV[i], F[best, 0], CV[best])):
                    best = i
            if best is not None:
                x, f, cv = polls[best], float(F[best, 0]), float(CV[best])
                moved = True
                break
        if moved:
            continue
        if not real or all(step[j] < tol_x * span[j] for j in real):
            return "step"
        step[real] *= 0.5
    return "iterations"


def dominates(fa: Array, cva: float, fb: Array, cvb: float) -> bool:
    """Constrained domination (Deb et al. 2002, §VI)."""
    if cva == 0.0 and cvb == 0.0:
        return bool(np.all(fa <= fb) and np.any(fa < fb))
    if cva == 0.0 or cvb == 0.0:
        return cva == 0.0
    return cva < cvb


def _fronts(F: Array, CV: Array) -> list[list[int]]:
    """Fast non-dominated sorting: the indices of each front, best first."""
    n = len(F)
    dominated: list[list[int]] = [[] for _ in range(n)]
    count = np.zeros(n, dtype=int)
    for i, j in itertools.combinations(range(n), 2):
        if dominates(F[i], CV[i], F[j], CV[j]):
            dominated[i].append(j)
            count[j] += 1
        elif dominates(F[j], CV[j], F[i], CV[i]):
            dominated[j].append(i)
            count[i] += 1
    fronts = [[i for i in range(n) if count[i] == 0]]
    while fronts[-1]:
        nxt = []
        for i in fronts[-1]:
            for j in dominated[i]:
                count[j] -= 1
                if count[j] == 0:
                    nxt.append(j)
        fronts.append(nxt)
    return fronts[:-1]


def _crowding(F: Array) -> Array:
    """Crowding distance of the points of one front (boundary points: infinite)."""
    n, m = F.shape
    dist = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for k in range(m):
        order = np.argsort(F[:, k], kind="stable")
        span = F[order[-1], k] - F[order[0], k]
        dist[order[0]] = dist[order[-1]] = np.inf
        if span > 0 and np.isfinite(span):
            dist[order[1:-1]] += (F[order[2:], k] - F[order[:-2], k]) / span
    return dist


def _rank_and_crowd(F: Array, CV: Array) -> tuple[Array, Array]:
    rank = np.zeros(len(F))  # front numbers (floats: one array type for both)
    crowd = np.zeros(len(F))
    for r, front in enumerate(_fronts(F, CV)):
        rank[front] = r
        finite = np.where(np.isfinite(F[front]), F[front], 0.0)
        crowd[front] = _crowding(finite)
    return rank, crowd


def nsga2(evaluate: Callable[[Array, int], tuple[Array, Array]], low: Array, high: Array,
           population: int, generations: int, rng: np.random.Generator) -> str:
    """NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002): binary tournaments on (rank, crowding),
    simulated binary crossover (eta 15, probability 0.9, each coordinate with probability 0.5)
    and polynomial mutation (eta 20, probability 1/d per coordinate), elitist (mu + lambda)
    survival by constrained non-dominated sorting and crowding distance."""
    d = len(low)
    span = high - low
    pop = _latin_hypercube(population, low, high, rng)
    F, CV = evaluate(pop, 0)
    rank, crowd = _rank_and_crowd(F, CV)
    for g in range(1, generations):
        def pick(rank: Array = rank, crowd: Array = crowd) -> int:
            a, b = rng.choice(population, 2, replace=False)
            if rank[a] != rank[b]:
                return int(a if rank[a] < rank[b] else b)
            return int(a if crowd[a] >= crowd[b] else b)

        children = np.empty_like(pop)
        for k in range(0, population, 2):
            p1, p2 = pop[pick()].copy(), pop[pick()].copy()
            if rng.random() < 0.9:
                for j in range(d):
                    if rng.random() < 0.5 and abs(p1[j] - p2[j]) > 1e-14:
                        u = rng.random()
                        beta = (2 * u) ** (1 / 16) if u <= 0.5 else (1 / (2 * (1 - u))) ** (1 / 16)
                        c1 = 0.5 * ((1 + beta) * p1[j] + (1 - beta) * p2[j])
                        c2 = 0.5 * ((1 - beta) * p1[j] + (1 + beta) * p2[j])
                        p1[j], p2[j] = c1, c2
            for child in (p1, p2):
                for j in range(d):
                    if rng.random() < 1.0 / d:
                        u = rng.random()
                        delta = (2 * u) ** (1 / 21) - 1 if u < 0.5 else 1 - (2 * (1 - u)) ** (1 / 21)
                        child[j] += delta * span[j]
                np.clip(child, low, high, out=child)
            children[k] = p1
            if k + 1 < population:
                children[k + 1] = p2
        Fc, CVc = evaluate(children, g)
        allx, allF, allCV = np.vstack([pop, children]), np.vstack([F, Fc]), np.concatenate([CV, CVc])
        chosen: list[int] = []
        for front in _fronts(allF, allCV):
            if len(chosen) + len(front) <= population:
                chosen += front
                continue
            crowd_front = _crowding(np.where(np.isfinite(allF[front]), allF[front], 0.0))
            order = np.argsort(-crowd_front, kind="stable")
            chosen += [front[i] for i in order[: population - len(chosen)]]
            break
        pop, F, CV = allx[chosen], allF[chosen], allCV[chosen]
        rank, crowd = _rank_and_crowd(F, CV)
    return "generations"
