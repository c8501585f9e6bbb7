"""The Python side of `cargo xtask swarm`: scipy's differential evolution on the same constrained
problems as the Rust side, with the same budget, reported as JSON on stdout.

The CEC 2006 problems g01 ... g24 are pymoo's definitions (`pymoo.problems.get_problem("g1")`
...), so that the two sides are independent implementations; g11 is written here with the
report's equality h = x2 - x1^2 = 0 (pymoo writes it as an inequality, whose optimum is 0.75),
and the welded beam and the pressure vessel, which pymoo does not have, are written here too.

Budget per run: a population of exactly 30 (the seeded `init=` array), `maxiter=999`, so
30 x 1000 candidates plus scipy's polish (trust-constr, on by default; run by `_polish` exactly
as scipy runs it, so that a polish that raises keeps the DE result), `tol=0` so that no run
stops early on its population's spread. Constraints are one `NonlinearConstraint` with
g <= 0 and -1e-4 <= h <= 1e-4. A run's best is feasible when every g <= 0 and every
|h| <= 1e-4, the rule of the Rust side. Seeds 1..=N, runs spread over worker processes.

Usage: python reference.py --seeds 10 --workers 2 --problems g01,g02,...,welded-beam
Output: {"versions": {...}, "settings": {...}, "runs": [{"problem", "seed", "f", "feasible",
"violation" (the largest g or |h| - 1e-4, at least 0), "nfev", "x", "polish", "seconds", "cpu_seconds"}, ...]}; a non-finite f is null; nfev counts the
points whose objective was evaluated, polish included. Errors: one line on stderr, exit 1.
"""

import os

# One thread per worker process: the runs themselves are spread over processes.
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402
import pymoo  # noqa: E402
import scipy  # noqa: E402
from pymoo.problems import get_problem  # noqa: E402
from scipy.optimize import (  # noqa: E402
    Bounds,
    NonlinearConstraint,
    differential_evolution,
    minimize,
)

EQUALITY_TOLERANCE = 1e-4
POPULATION = 30
MAX_ITERATIONS = 999


def _columns(value, rows, count):
    """pymoo's G or H output as an array of shape (rows, count)."""
    if count == 0 or value is None:
        return np.zeros((rows, 0))
    if isinstance(value, (list, tuple)):
        value = np.column_stack(value)
    return np.reshape(np.asarray(value, dtype=float), (rows, count))


class Definition:
    """A problem: bounds, inequality and equality counts, and `evaluate(X)` for X of shape
    (S, N) returning F (S,), G (S, inequalities), H (S, equalities)."""

    def __init__(self, lower, upper, inequalities, equalities, evaluate):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.inequalities = inequalities
        self.equalities = equalities
        self.evaluate = evaluate


def _pymoo(number):
    problem = get_problem(f"g{number}")

    def evaluate(X):
        out = {}
        problem._evaluate(X, out)
        F = np.reshape(np.asarray(out["F"], dtype=float), (len(X), -1))[:, 0]
        G = _columns(out.get("G"), len(X), problem.n_ieq_constr)
        H = _columns(out.get("H"), len(X), problem.n_eq_constr)
        return F, G, H

    return Definition(
        problem.xl, problem.xu, problem.n_ieq_constr, problem.n_eq_constr, evaluate
    )


def _g11():
    # CEC 2006 g11: the equality of the report, not pymoo's inequality.
    def evaluate(X):
        F = X[:, 0] ** 2 + (X[:, 1] - 1) ** 2
        H = (X[:, 1] - X[:, 0] ** 2)[:, None]
        return F, np.zeros((len(X), 0)), H

    return Definition([-1, -1], [1, 1], 0, 1, evaluate)


def _welded_beam():
    # Coello Coello (2000), J = 2 sqrt(2) h l (l^2/12 + ((h+t)/2)^2).
    def evaluate(X):
        h, l, t, b = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
        p, length, e, shear = 6000.0, 14.0, 30e6, 12e6
        tau1 = p / (math.sqrt(2) * h * l)
        moment = p * (length + l / 2)
        r = np.sqrt(l**2 / 4 + ((h + t) / 2) ** 2)
        j = 2 * (math.sqrt(2) * h * l * (l**2 / 12 + ((h + t) / 2) ** 2))
        tau2 = moment * r / j
        tau = np.sqrt(tau1**2 + 2 * tau1 * tau2 * l / (2 * r) + tau2**2)
        sigma = 6 * p * length / (b * t**2)
        delta = 4 * p * length**3 / (e * t**3 * b)
        buckling = (
            4.013 * e * np.sqrt(t**2 * b**6 / 36) / length**2
            * (1 - t / (2 * length) * math.sqrt(e / (4 * shear)))
        )
        F = 1.10471 * h**2 * l + 0.04811 * t * b * (14 + l)
        G = np.column_stack(
            [
                tau - 13600,
                sigma - 30000,
                h - b,
                0.10471 * h**2 + 0.04811 * t * b * (14 + l) - 5,
                0.125 - h,
                delta - 0.25,
                p - buckling,
            ]
        )
        return F, G, np.zeros((len(X), 0))

    return Definition([0.1, 0.1, 0.1, 0.1], [2, 10, 10, 2], 7, 0, evaluate)


def _pressure_vessel():
    # Sandgren (1990), continuous thicknesses.
    def evaluate(X):
        ts, th, r, l = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
        F = 0.6224 * ts * r * l + 1.7781 * th * r**2 + 3.1661 * ts**2 * l + 19.84 * ts**2 * r
        G = np.column_stack(
            [
                -ts + 0.0193 * r,
                -th + 0.00954 * r,
                -math.pi * r**2 * l - 4 / 3 * math.pi * r**3 + 1296000,
                l - 240,
            ]
        )
        return F, G, np.zeros((len(X), 0))

    return Definition([0, 0, 10, 10], [99, 99, 200, 200], 4, 0, evaluate)


def definition(name):
    """The definition of a problem by its name in the Rust suite."""
    if name == "g11":
        return _g11()
    if name == "welded-beam":
        return _welded_beam()
    if name == "pressure-vessel":
        return _pressure_vessel()
    if len(name) == 3 and name[0] == "g" and name[1:].isdigit() and 1 <= int(name[1:]) <= 24:
        return _pymoo(int(name[1:]))
    raise ValueError(f"unknown problem `{name}`")


class Cached:
    """The objective and the constraints of one run over one evaluation: scipy asks for them
    in separate calls, often with the same points."""

    def __init__(self, problem):
        self.problem = problem
        self.key = None
        self.value = None
        # Points whose objective scipy asked for (in vectorized mode its own `nfev` counts
        # calls, not points), polish included.
        self.evaluations = 0

    def _evaluate(self, x):
        x = np.asarray(x, dtype=float)
        X = x[None, :] if x.ndim == 1 else x.T
        key = (X.shape, X.tobytes())
        if len(X) == 0:
            p = self.problem
            return x.ndim, (np.zeros(0), np.zeros((0, p.inequalities)), np.zeros((0, p.equalities)))
        if key != self.key:
            with np.errstate(all="ignore"):
                self.value = self.problem.evaluate(np.ascontiguousarray(X))
            self.key = key
        return x.ndim, self.value

    def objective(self, x):
        ndim, (F, _, _) = self._evaluate(x)
        self.evaluations += 1 if ndim == 1 else np.shape(x)[1]
        return F

    def constraints(self, x):
        ndim, (_, G, H) = self._evaluate(x)
        values = np.hstack([G, H])
        return values[0] if ndim == 1 else values.T


def _polish(problem, cached, constraint, result):
    """scipy's own polish of a constrained run (`differential_evolution(polish=True)` in scipy
    1.15: trust-constr from the best member, kept when it succeeds with a lower cost inside
    the bounds), done here so that a polish that raises (trust-constr meets a NaN, as on g14
    where a finite-difference step leaves the domain of the logarithm) keeps the DE result
    instead of losing the run. Returns the point and "improved", "kept" or "failed"."""
    x = np.asarray(result.x, dtype=float)
    try:
        polished = minimize(
            lambda v: float(cached.objective(np.asarray(v, dtype=float)[:, None])[0]),
            np.copy(x),
            method="trust-constr",
            bounds=Bounds(problem.lower, problem.upper),
            constraints=constraint,
        )
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        return x, "failed"
    inside = np.all(problem.lower <= polished.x) and np.all(polished.x <= problem.upper)
    if polished.fun < result.fun and polished.success and inside:
        return np.asarray(polished.x, dtype=float), "improved"
    return x, "kept"


def run(task):
    """One seeded run of differential evolution: the best point, its cost and feasibility."""
    name, seed = task
    warnings.filterwarnings("ignore")
    problem = definition(name)
    cached = Cached(problem)
    inf = np.full(problem.inequalities, -np.inf)
    constraint = NonlinearConstraint(
        cached.constraints,
        np.concatenate([inf, np.full(problem.equalities, -EQUALITY_TOLERANCE)]),
        np.concatenate(
            [np.zeros(problem.inequalities), np.full(problem.equalities, EQUALITY_TOLERANCE)]
        ),
    )
    rng = np.random.default_rng(seed)
    span = problem.upper - problem.lower
    init = problem.lower + span * rng.random((POPULATION, len(span)))
    start, cpu = time.perf_counter(), time.process_time()
    result = differential_evolution(
        cached.objective,
        list(zip(problem.lower, problem.upper)),
        constraints=constraint,
        init=init,
        maxiter=MAX_ITERATIONS,
        tol=0,
        atol=0,
        rng=seed,
        vectorized=True,
        updating="deferred",
        polish=False,
    )
    x, polish = _polish(problem, cached, constraint, result)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    with np.errstate(all="ignore"):
        F, G, H = problem.evaluate(x[None, :])
    f = float(F[0])
    feasible = bool(np.all(G <= 0) and np.all(np.abs(H) <= EQUALITY_TOLERANCE))
    excess = np.concatenate([[0.0], G.ravel(), np.abs(H.ravel()) - EQUALITY_TOLERANCE])
    violation = float(np.max(excess))
    return {
        "problem": name,
        "seed": seed,
        "f": f if math.isfinite(f) else None,
        "feasible": feasible,
        "violation": violation if math.isfinite(violation) else None,
        "nfev": cached.evaluations,
        "x": [float(v) for v in x],
        "polish": polish,
        "seconds": seconds,
        "cpu_seconds": cpu,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--problems", required=True)
    args = parser.parse_args()
    names = [n for n in args.problems.split(",") if n]
    for name in names:
        definition(name)
    tasks = [(name, seed) for name in names for seed in range(1, args.seeds + 1)]
    start = time.perf_counter()
    if args.workers > 1:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            runs = list(pool.map(run, tasks, chunksize=1))
    else:
        runs = [run(task) for task in tasks]
    report = {
        "versions": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "pymoo": pymoo.__version__,
        },
        "settings": {
            "population": POPULATION,
            "maxiter": MAX_ITERATIONS,
            "tol": 0,
            "polish": True,
            "equality_tolerance": EQUALITY_TOLERANCE,
            "workers": args.workers,
        },
        "wall_seconds": time.perf_counter() - start,
        "runs": runs,
    }
    json.dump(report, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    try:
        main()
    except Exception as error:  # one line for xtask, whatever failed
        print(f"{type(error).__name__}: {error}".splitlines()[0], file=sys.stderr)
        sys.exit(1)
