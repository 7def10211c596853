"""PDE with ask/tell: Pareto-frontier Differential Evolution with self-adapted rates and a diversity guard.

The algorithm of SPANN-R (Teo and Abbass 2004; the paper's Algorithm 1), built on PDE (Abbass, Sarker and
Newton, CEC 2001) and its self-adaptive form SPDE (Abbass, CEC 2002). One generation, REFERENCE §2:

1. tell: rank the evaluated population; survivors = the non-dominated set, topped up front by front to at
   least `min_survivors`, thinned by PDE crowding to at most `parents`.
2. ask: survivors first (unchanged), then children from a main parent a1 and supporting parents a2, a3:
   crossover element-wise with the child's crossover rate and always on a random element z, Gaussian mutation
   with the child's mutation rate, hidden switches thresholded at 0.5 and flipped by mutation, rates made
   the DE way and repaired.

Diversity guard (REFERENCE §4: the self-adapted rates collapse, survivors become clones): `duplicate_removal`
drops a survivor whose expressed genes are within `duplicate_eps` of a better-ranked survivor's, and
`rate_restart` re-draws the survivors' rates from U(0, 1) when their means have collapsed. Both are on by
default and can be switched off; `survivor_diversity(state)` gives the figures to log.

    state = pde.init(rng, genome, settings)           # or init(rng, genome, settings, population=...)
    for g in range(G):
        pop = pde.ask(rng, state)                     # (P, K); the first state.n_survivors rows are survivors
        state = pde.tell(state, pop, objectives)      # objectives (P, M), every column minimised

Same Generator seed, same calls: identical populations, bit for bit.

Named choices where the sources are ambiguous (each a PDESettings field): `step` = "per_child" (one N(0,1)
per child; REFERENCE §2 found it better, and `curricc bench pde` agrees at the paper's 8 parents: median HV
of 10 seeds on ZDT1/2/3 .831/.495/1.287 per child against .818/.483/1.267 per element; with 40 parents
per element wins, .830/.512/1.234 against .772/.468/1.184; on a driving task in the simulator, population
50, 100 generations, 6 seeds, per child reached a training fitness of 110-131 in every run, per element
stalled at 60-75 in three); `child_rates` = True (a child's crossover and
mutation use its own new rates); the mutation N(0, rate) reads the rate as the standard deviation;
`rate_repair` = "clip"; `crowding_scale` = True (objectives normalised before crowding); `keep_extremes` =
True (thinning spares the best point of every objective, so the fittest network survives); when topping up
overshoots `parents`, only the last front taken is thinned; parents are drawn uniformly.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from curricdsl.learn import operators as op
from curricdsl.learn.operators import Genome
from curricdsl.learn.pareto import fronts, nondominated_ranks, thin_by_crowding


class PDESettings(BaseModel):
    """The strategy's settings; immutable (change with `model_copy(update=...)`)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    population: int = Field(50, ge=4, description="networks (or vectors) per generation, survivors included")
    parents: int = Field(8, ge=3, description="cap on the survivors: the paper's '8 selected parents'")
    min_survivors: int = Field(3, ge=3, description="top up the non-dominated set from the next fronts to this")
    step: Literal["per_element", "per_child"] = Field(
        "per_child",
        description="N(0,1) factor of a1 + N(0,1)(a2 - a3): one per child (default: better on ZDT1-3 with "
        "8 parents, see the module docstring) or one per element (PDE 2001 as written)",
    )
    child_rates: bool = Field(
        True, description="crossover/mutation of a child use its own new rates (SPDE); False: a1's rates"
    )
    rate_repair: str = Field(
        "clip", description="how a self-adapted rate outside [0, 1] is brought back (original unknown): a "
        "name in operators.REPAIRS (clip, reflect, redraw, or one registered there)"
    )
    bounds_repair: str = Field(
        "clip", description="how a bounded real gene outside its bounds is brought back (operators.REPAIRS)"
    )
    crowding_scale: bool = Field(
        True, description="thin on objectives normalised to [0, 1] over the candidates (units differ)"
    )
    keep_extremes: bool = Field(
        True, description="thinning never removes the best point of an objective (so never the fittest "
        "network); our addition, as in NSGA-II; False: PDE 2001 as written"
    )
    duplicate_removal: bool = Field(
        True, description="diversity guard: drop survivors within duplicate_eps of a better-ranked survivor"
    )
    duplicate_eps: float = Field(1e-6, ge=0, description="genotype (max-abs) distance below which two are clones")
    rate_restart: bool = Field(
        True, description="diversity guard: re-draw the survivors' rates U(0,1) when their means have collapsed"
    )
    crossover_max: float = Field(
        0.99, ge=0, le=1, description="rate_restart: a mean crossover rate above this has collapsed"
    )
    mutation_min: float = Field(
        0.001, ge=0, le=1, description="rate_restart: a mean mutation rate below this has collapsed"
    )

    @model_validator(mode="after")
    def _consistent(self):
        for name in (self.rate_repair, self.bounds_repair):
            if name not in op.REPAIRS:
                raise ValueError(f"unknown repair {name!r}; known: {', '.join(op.REPAIRS)}")
        if self.min_survivors > self.parents:
            raise ValueError(f"min_survivors ({self.min_survivors}) must not exceed parents ({self.parents})")
        if self.parents >= self.population:
            raise ValueError(f"parents ({self.parents}) must be below population ({self.population})")
        return self


@dataclass(frozen=True, eq=False)
class PDEState:
    """Everything PDE carries between generations; immutable, changed with dataclasses.replace.

    population/objectives/ranks: the last told generation (None before the first tell, when population holds
    the initial draw). survivors/survivor_objectives: the selected parents. clones_skipped: candidates the
    guard passed over in the last tell as clones of a survivor (front by front, until enough were chosen).
    """

    genome: Genome
    settings: PDESettings
    generation: int
    population: np.ndarray
    objectives: np.ndarray | None = None
    ranks: np.ndarray | None = None
    survivors: np.ndarray | None = None
    survivor_objectives: np.ndarray | None = None
    clones_skipped: int = 0

    @property
    def n_survivors(self) -> int:
        return 0 if self.survivors is None else len(self.survivors)


def init(rng: np.random.Generator, genome: Genome, settings: PDESettings | None = None,
         population: np.ndarray | None = None) -> PDEState:
    """A fresh state. population: the initial (P, K) rows (e.g. network.init_population); drawn from
    genome.random when omitted."""
    settings = settings or PDESettings()
    if population is None:
        population = genome.random(rng, settings.population)
    population = np.array(population, dtype=np.float64)
    if population.shape != (settings.population, genome.size):
        raise ValueError(f"initial population must be {(settings.population, genome.size)}, got {population.shape}")
    return PDEState(genome=genome, settings=settings, generation=0, population=population)


def ask(rng: np.random.Generator, state: PDEState) -> np.ndarray:
    """The next population to evaluate, (P, K): before the first tell the initial population, afterwards the
    survivors first (genes unchanged; rate_restart may re-draw their rates) and P - n_survivors children."""
    if state.survivors is None:
        return state.population.copy()
    settings, genome = state.settings, state.genome
    survivors = state.survivors
    if settings.rate_restart:
        survivors = restart_rates(rng, survivors, genome, settings)
    children = reproduce(rng, survivors, settings.population - len(survivors), genome, settings)
    return np.vstack([survivors, children])


def restart_rates(rng: np.random.Generator, survivors: np.ndarray, genome: Genome,
                  settings: PDESettings) -> np.ndarray:
    """Diversity guard `rate_restart`: when the survivors' rates have collapsed (mean mutation rate below
    mutation_min or mean crossover rate above crossover_max, REFERENCE §4), every survivor's two rates are
    re-drawn from U(0, 1) before reproduction. Genes are untouched. Returns new rows (or the same array)."""
    c, m = genome.crossover, genome.mutation
    if not (collapsed(survivors[:, c], survivors[:, m], settings)):
        return survivors
    out = survivors.copy()
    out[:, c] = rng.random(len(out))
    out[:, m] = rng.random(len(out))
    return out


def collapsed(crossover: np.ndarray, mutation: np.ndarray, settings: PDESettings) -> bool:
    """True when the rates count as collapsed for `rate_restart`."""
    return bool(mutation.mean() < settings.mutation_min or crossover.mean() > settings.crossover_max)


def tell(state: PDEState, population: np.ndarray, objectives: np.ndarray) -> PDEState:
    """Select the survivors of an evaluated population. objectives: (P, M), every column minimised."""
    population = np.asarray(population, dtype=np.float64)
    objectives = np.asarray(objectives, dtype=np.float64)
    if objectives.ndim == 1:
        objectives = objectives[:, None]
    if len(objectives) != len(population):
        raise ValueError(f"{len(population)} rows but {len(objectives)} objective vectors")
    ranks = nondominated_ranks(objectives)
    chosen, skipped = select_survivors(population, objectives, ranks, state.genome, state.settings)
    return replace(
        state,
        generation=state.generation + 1,
        population=population,
        objectives=objectives,
        ranks=ranks,
        survivors=population[chosen].copy(),
        survivor_objectives=objectives[chosen].copy(),
        clones_skipped=skipped,
    )


def select_survivors(population, objectives, ranks, genome: Genome, settings: PDESettings):
    """Indices of the survivors (Algorithm 1 lines 1-7) and the number of candidates skipped as clones.

    Fronts are taken whole, best first, until at least min_survivors are chosen; if that exceeds `parents`,
    the last front taken is thinned by crowding (earlier fronts are kept whole, our reading), distances
    measured among all chosen points. With duplicate_removal, a point within duplicate_eps of an already
    chosen one is skipped; if the skipping leaves fewer than min_survivors distinct points in the whole
    population, clones are readmitted (lowest index first) so DE still has three parents.
    """
    chosen: list[int] = []
    skipped: list[int] = []
    last_front_start = 0
    for front in fronts(ranks):
        if len(chosen) >= settings.min_survivors:
            break
        last_front_start = len(chosen)
        for i in front:
            if settings.duplicate_removal and chosen:
                d = op.genotype_distance(population[[i]], population[chosen], genome)
                if d.min() <= settings.duplicate_eps:
                    skipped.append(int(i))
                    continue
            chosen.append(int(i))
    if len(chosen) < settings.min_survivors:
        readmit = sorted(skipped)[: settings.min_survivors - len(chosen)]
        skipped = [i for i in skipped if i not in readmit]
        chosen.extend(readmit)
    idx = np.array(chosen, dtype=np.int64)
    if len(idx) > settings.parents:
        removable = np.arange(len(idx)) >= last_front_start
        if settings.keep_extremes:
            removable[np.argmin(objectives[idx], axis=0)] = False
        kept = thin_by_crowding(objectives[idx], settings.parents, removable, scale=settings.crowding_scale)
        idx = idx[kept]
    return np.sort(idx), len(skipped)


def reproduce(rng: np.random.Generator, survivors: np.ndarray, n_children: int, genome: Genome,
              settings: PDESettings) -> np.ndarray:
    """(n_children, K) children of the survivors (Algorithm 1 lines 8-14; REFERENCE §2 steps 3-4)."""
    n_s = len(survivors)
    trio = op.pick_parents(rng, n_s, n_children)
    a1, a2, a3 = survivors[trio[:, 0]], survivors[trio[:, 1]], survivors[trio[:, 2]]
    rate_repair = op.REPAIRS[settings.rate_repair]
    c, m = genome.crossover, genome.mutation
    cr = op.de_rates(rng, a1[:, c], a2[:, c], a3[:, c], rate_repair)
    mr = op.de_rates(rng, a1[:, m], a2[:, m], a3[:, m], rate_repair)
    use_cr, use_mr = (cr, mr) if settings.child_rates else (a1[:, c], a1[:, m])

    genes = genome.evolved
    k = len(genes)
    trial = a1[:, genes] + op.de_step(rng, n_children, k, settings.step) * (a2[:, genes] - a3[:, genes])
    crossed = np.where(op.crossover_mask(rng, use_cr, k), trial, a1[:, genes])
    n_real = len(genome.real)
    real = op.gaussian_mutation(rng, crossed[:, :n_real], use_mr)
    if genome.bounded:
        real = op.REPAIRS[settings.bounds_repair](rng, real, genome.lower, genome.upper)
    switches = (crossed[:, n_real:] >= 0.5).astype(np.float64)
    switches = op.flip_mutation(rng, switches, use_mr)

    children = a1.copy()
    children[:, genome.real] = real
    children[:, genome.switches] = switches
    children[:, c] = cr
    children[:, m] = mr
    return children


_STATE_ARRAYS = ("population", "objectives", "ranks", "survivors", "survivor_objectives")


def state_arrays(state: PDEState) -> dict[str, np.ndarray]:
    """The state as plain arrays (for an .npz checkpoint); the genome and settings are saved by the caller.
    Together with the Generator's `bit_generator.state`, enough to resume bit for bit."""
    arrays = {"generation": np.array(state.generation), "clones_skipped": np.array(state.clones_skipped)}
    arrays.update({k: getattr(state, k) for k in _STATE_ARRAYS if getattr(state, k) is not None})
    return arrays


def state_from_arrays(arrays, genome: Genome, settings: PDESettings) -> PDEState:
    """The inverse of `state_arrays`."""
    fields = {k: np.array(arrays[k]) for k in _STATE_ARRAYS if k in arrays}
    return PDEState(genome=genome, settings=settings, generation=int(arrays["generation"]),
                    clones_skipped=int(arrays["clones_skipped"]), **fields)


@dataclass(frozen=True)
class SurvivorDiversity:
    """How distinct the survivors are: the figures the evolutionary loop logs to watch for collapse."""

    survivors: int
    distinct: int
    min_distance: float
    mean_crossover: float
    mean_mutation: float


def survivor_diversity(state: PDEState, eps: float | None = None) -> SurvivorDiversity:
    """Distinct survivors (greedy: a survivor counts unless within eps of one counted before; eps defaults to
    the settings' duplicate_eps), their smallest pairwise genotype distance and their mean rates.
    The helper for the loop on the driving skill (issue 5): log it every generation."""
    s = state.survivors if state.survivors is not None else state.population
    eps = state.settings.duplicate_eps if eps is None else eps
    d = op.genotype_distance(s, s, state.genome)
    np.fill_diagonal(d, np.inf)
    distinct = sum(1 for i in range(len(s)) if i == 0 or d[i, :i].min() > eps)
    return SurvivorDiversity(
        survivors=len(s),
        distinct=distinct,
        min_distance=float(d.min()) if len(s) > 1 else float("inf"),
        mean_crossover=float(s[:, state.genome.crossover].mean()),
        mean_mutation=float(s[:, state.genome.mutation].mean()),
    )


def spann_objectives(fitness: np.ndarray, active_hidden: np.ndarray) -> np.ndarray:
    """SPANN's two objectives as tell wants them, (P, 2) minimised: -fitness and the active hidden units."""
    return np.column_stack([-np.asarray(fitness, dtype=np.float64), np.asarray(active_hidden, dtype=np.float64)])


def run(rng: np.random.Generator, genome: Genome, evaluate, generations: int,
        settings: PDESettings | None = None, population: np.ndarray | None = None) -> PDEState:
    """Convenience loop: init, then `generations` rounds of ask, evaluate(pop) -> (P, M) objectives, tell."""
    state = init(rng, genome, settings, population)
    for _ in range(generations):
        pop = ask(rng, state)
        state = tell(state, pop, evaluate(pop))
    return state
