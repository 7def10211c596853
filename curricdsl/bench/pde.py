"""`curricc bench pde`: PDE on ZDT1-3 (hypervolume and IGD, median over seeds), pymoo's NSGA-II beside it.

Zitzler, Deb and Thiele, "Comparison of multiobjective evolutionary algorithms: empirical results",
Evolutionary Computation 8(2), 2000: 30 decision variables in [0, 1], both objectives minimised. The PDE
genome is the 30 variables plus its two self-adapted rates (no network). Hypervolume with reference point
(1.1, 1.1) and IGD against 1000 points of the true front, both measured on the non-dominated points of the
last evaluated population (as pymoo reports NSGA-II's result). REFERENCE §2 orientation figures (HV, median
of 10 seeds, 250 generations, population 50): pymoo NSGA-II .861/.526/.721; a plain PDE capped at 40
survivors .839/.515/.704. Our ZDT1/ZDT2 hypervolumes agree with pymoo's own HV indicator; on ZDT3, whose
f2 goes down to -0.77, the raw hypervolume for (1.1, 1.1) is about 1.32 (pymoo's HV gives the same), so
REFERENCE's .721 must come from objectives normalised some other way; compare ZDT3 by the ratios.
"""

from __future__ import annotations

import time

import numpy as np

from curricdsl.commands.counts import count
from curricdsl.learn import pde
from curricdsl.learn.operators import Genome
from curricdsl.learn.pareto import hypervolume_2d, igd, nondominated_ranks

DESCRIPTION = "PDE on ZDT1-3: hypervolume and IGD against pymoo's NSGA-II on the same budget"
REFERENCE_POINT = (1.1, 1.1)
N_VAR = 30
POPULATION = 50


# ---------------------------------------------------------------- ZDT problems (vectorised, rows = points)


def _g(x: np.ndarray) -> np.ndarray:
    return 1.0 + 9.0 * x[:, 1:].sum(axis=1) / (x.shape[1] - 1)


def zdt1(x: np.ndarray) -> np.ndarray:
    f1, g = x[:, 0], _g(x)
    return np.column_stack([f1, g * (1.0 - np.sqrt(f1 / g))])


def zdt2(x: np.ndarray) -> np.ndarray:
    f1, g = x[:, 0], _g(x)
    return np.column_stack([f1, g * (1.0 - (f1 / g) ** 2)])


def zdt3(x: np.ndarray) -> np.ndarray:
    f1, g = x[:, 0], _g(x)
    return np.column_stack([f1, g * (1.0 - np.sqrt(f1 / g) - (f1 / g) * np.sin(10.0 * np.pi * f1))])


PROBLEMS = {"zdt1": zdt1, "zdt2": zdt2, "zdt3": zdt3}


def true_front(name: str, n: int = 1000) -> np.ndarray:
    """n points of the Pareto front (g = 1); ZDT3's disconnected front keeps only the non-dominated ones."""
    f1 = np.linspace(0.0, 1.0, n if name != "zdt3" else 20 * n)
    x = np.zeros((len(f1), 2))
    x[:, 0] = f1
    f = PROBLEMS[name](x)
    if name == "zdt3":
        f = f[nondominated_ranks(f) == 0]
        f = f[np.linspace(0, len(f) - 1, n).astype(int)]
    return f


def _front_figures(name: str, f: np.ndarray, front: np.ndarray) -> tuple[float, float]:
    nd = f[nondominated_ranks(f) == 0]
    return hypervolume_2d(nd, REFERENCE_POINT), igd(nd, front)


# ---------------------------------------------------------------- the two optimisers


def run_pde(name: str, seed: int, generations: int, settings: pde.PDESettings) -> np.ndarray:
    """Objectives (P, 2) of the last evaluated population of one PDE run."""
    rng = np.random.default_rng(seed)
    genome = Genome.vector(N_VAR)
    problem = PROBLEMS[name]
    state = pde.run(rng, genome, lambda pop: problem(pop[:, :N_VAR]), generations, settings)
    return state.objectives


def run_nsga2(name: str, seed: int, generations: int) -> np.ndarray | None:
    """Objectives of pymoo's NSGA-II result (its final non-dominated set), or None without pymoo."""
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.optimize import minimize
        from pymoo.problems import get_problem
    except ImportError:
        return None
    res = minimize(get_problem(name, n_var=N_VAR), NSGA2(pop_size=POPULATION), ("n_gen", generations),
                   seed=seed, verbose=False)
    return np.atleast_2d(res.F)


# ---------------------------------------------------------------- the benchmark


def add_arguments(parser) -> None:
    parser.add_argument("--seeds", type=count(), default=10, help="independent runs per problem (median reported)")
    parser.add_argument("--generations", type=count(), default=250, help="generations per run (population 50)")
    parser.add_argument("--parents", type=count(3, POPULATION - 1), default=None,
                        help="PDE survivor cap; default: both the paper's 8 and REFERENCE's 40")
    parser.add_argument("--step", choices=("per_child", "per_element", "both"), default="both",
                        help="PDE's N(0,1) step (default: measure both)")
    parser.add_argument("--no-nsga2", action="store_true", help="skip pymoo's NSGA-II")


def _variants(args) -> dict[str, pde.PDESettings]:
    caps = [args.parents] if args.parents else [8, 40]
    steps = ["per_child", "per_element"] if args.step == "both" else [args.step]
    return {
        f"pde-{cap}-{step}": pde.PDESettings(population=POPULATION, parents=cap, step=step)
        for cap in caps for step in steps
    }


def run(args) -> dict:
    seeds = range(args.seeds)
    figures: dict = {"seeds": args.seeds, "generations": args.generations, "population": POPULATION,
                     "reference_point": list(REFERENCE_POINT), "problems": {}}
    variants = _variants(args)
    started = time.perf_counter()
    for name in PROBLEMS:
        front = true_front(name)
        per = {}
        for label, settings in variants.items():
            per[label] = _summarise(name, front, [run_pde(name, s, args.generations, settings) for s in seeds])
        if not args.no_nsga2:
            runs = [run_nsga2(name, s, args.generations) for s in seeds]
            if runs[0] is not None:
                per["nsga2"] = _summarise(name, front, runs)
        if "nsga2" in per:
            for label in variants:
                per[label]["hv_ratio_to_nsga2"] = _ratio(per[label]["hv"], per["nsga2"]["hv"])
                per[label]["igd_ratio_to_nsga2"] = _ratio(per[label]["igd"], per["nsga2"]["igd"])
        figures["problems"][name] = per
        figures.setdefault("true_front_hv", {})[name] = hypervolume_2d(front, REFERENCE_POINT)
    figures["seconds"] = time.perf_counter() - started
    if not args.json:
        _print_table(figures)
    return figures


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else float("nan")  # a tiny budget can leave NSGA-II with no volume at all


def _summarise(name: str, front: np.ndarray, runs: list[np.ndarray]) -> dict:
    hv, ig = zip(*(_front_figures(name, f, front) for f in runs))
    return {"hv": float(np.median(hv)), "igd": float(np.median(ig)),
            "hv_min": float(np.min(hv)), "hv_max": float(np.max(hv))}


def _print_table(figures: dict) -> None:
    print(f"ZDT1-3, {N_VAR} variables, population {figures['population']}, {figures['generations']} generations, "
          f"median of {figures['seeds']} seeds; HV reference point {tuple(figures['reference_point'])}")
    print(f"{'problem':8} {'optimiser':22} {'HV':>7} {'IGD':>8} {'HV/NSGA-II':>11} {'IGD/NSGA-II':>12}")
    for name, per in figures["problems"].items():
        print(f"{name:8} {'(true front)':22} {figures['true_front_hv'][name]:7.3f} {0.0:8.4f}")
        for label, row in per.items():
            hv_r, igd_r = row.get("hv_ratio_to_nsga2"), row.get("igd_ratio_to_nsga2")
            ratios = f"{hv_r:11.3f} {igd_r:12.2f}" if hv_r is not None else ""
            print(f"{name:8} {label:22} {row['hv']:7.3f} {row['igd']:8.4f} {ratios}")
    print(f"wall time {figures['seconds']:.1f} s")
