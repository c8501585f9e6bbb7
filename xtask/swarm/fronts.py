"""pymoo's MOPSO-CD and NSGA-II on the multi-objective problems of `cargo xtask swarm`.

Called by xtask/src/swarm/fronts.rs with one argument, a JSON object:

    {"pop_size": 100, "archive_size": 100, "seeds": [1, 2, ...],
     "problems": [{"name": "zdt1", "n_var": 30, "n_obj": 2, "evaluations": 25100}, ...]}

and prints one JSON object on stdout:

    {"pymoo": "0.6.2", "mopso_cd": true or an explanation,
     "problems": {"zdt1": {"front": [[f1, f2], ...] (the true front, sampled),
                           "nsga2": [{"seed": 1, "evaluations": 25100, "F": [[...], ...]}, ...],
                           "mopso_cd": [...]}}}

The final non-dominated sets are returned, not hypervolumes: the Rust side measures every
algorithm with the same hypervolume code (pso::hypervolume). Both algorithms run at pymoo's
defaults but for the population (and MOPSO-CD's archive) size, until `evaluations`
evaluations (pymoo's `("n_eval", N)` termination); each reports how many it used.
"""

import json
import sys
import time
import warnings

import numpy as np
import pymoo
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize
from pymoo.problems import get_problem

try:
    from pymoo.algorithms.moo.mopso_cd import MOPSO_CD
except ImportError as error:  # pymoo before 0.6.2 has no MOPSO-CD
    MOPSO_CD = None
    MOPSO_CD_MISSING = f"pymoo {pymoo.__version__} has no MOPSO-CD ({error})"


def problem_of(spec):
    """The pymoo problem of a spec."""
    name = spec["name"]
    if name.startswith("dtlz"):
        return get_problem(name, n_var=spec["n_var"], n_obj=spec["n_obj"])
    return get_problem(name, n_var=spec["n_var"])


def true_front(spec, problem):
    """A sample of the true Pareto front (fronts.rs uses the exact hypervolume where it has a
    closed form, all but ZDT3's)."""
    if spec["name"] == "dtlz2":
        # The positive octant of the unit sphere, on a grid of angles.
        a, b = np.meshgrid(np.linspace(0, np.pi / 2, 20), np.linspace(0, np.pi / 2, 20))
        a, b = a.ravel(), b.ravel()
        return np.column_stack([np.cos(a) * np.cos(b), np.cos(a) * np.sin(b), np.sin(a)])
    if spec["name"] == "zdt3":
        # Its five pieces, sampled by pymoo (the keyword differs from the other ZDTs').
        return problem.pareto_front(n_points=2000)
    return problem.pareto_front(n_pareto_points=2000)


def run(algorithm, problem, evaluations, seed):
    """One run to `evaluations` evaluations; its non-dominated set and evaluation count."""
    result = minimize(problem, algorithm, ("n_eval", evaluations), seed=seed, verbose=False)
    F = result.F if result.F is not None else np.empty((0, problem.n_obj))
    return {
        "seed": seed,
        "evaluations": int(result.algorithm.evaluator.n_eval),
        "F": np.atleast_2d(F).tolist(),
    }


def main():
    spec = json.loads(sys.argv[1])
    warnings.filterwarnings("ignore")
    out = {
        "pymoo": pymoo.__version__,
        "mopso_cd": True if MOPSO_CD is not None else MOPSO_CD_MISSING,
        "problems": {},
    }
    start = time.perf_counter()
    for problem_spec in spec["problems"]:
        problem = problem_of(problem_spec)
        entry = {"front": true_front(problem_spec, problem).tolist(), "nsga2": [], "mopso_cd": []}
        for seed in spec["seeds"]:
            algorithm = NSGA2(pop_size=spec["pop_size"])
            entry["nsga2"].append(run(algorithm, problem, problem_spec["evaluations"], seed))
            if MOPSO_CD is not None:
                algorithm = MOPSO_CD(
                    pop_size=spec["pop_size"], archive_size=spec["archive_size"]
                )
                entry["mopso_cd"].append(
                    run(algorithm, problem, problem_spec["evaluations"], seed)
                )
        out["problems"][problem_spec["name"]] = entry
    out["seconds"] = time.perf_counter() - start
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
