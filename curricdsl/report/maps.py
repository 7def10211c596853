"""Maps of the field, from stored (or replayed) episodes only: footprint heat maps of where the shepherd and
the flock spent the held-out episodes, and the trajectories of the recorded generations (the still;
animation.py makes the GIF).

Every function returns a matplotlib Figure, or None when its data are missing.
"""

from __future__ import annotations

import numpy as np

from curricdsl.report.figures import GOAL, SHEEP, SHEPHERD, pyplot, short

ENTITY = {"gcm": "GCM of the flock", "furthest": "furthest sheep"}
CONTOURS = (0.01, 0.1, 0.5)  # the blue entity's contours, as shares of its densest cell


# ---------------------------------------------------------------- footprints


def valid_positions(array: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """The rows 0..steps[e] of every episode of an (E, T+1, 2) array, stacked to (M, 2), finite only."""
    parts = [array[e, : int(steps[e]) + 1] for e in range(array.shape[0])]
    pts = np.concatenate(parts) if parts else np.zeros((0, 2))
    return pts[np.all(np.isfinite(pts), axis=1)]


def extent(points: list[np.ndarray], world: dict | None) -> tuple[float, float, float, float]:
    side = float((world or {}).get("L", 150.0))
    lo, hi = np.array([0.0, 0.0]), np.array([side, side])
    for p in points:
        if len(p):
            lo = np.minimum(lo, np.percentile(p, 0.5, axis=0))
            hi = np.maximum(hi, np.percentile(p, 99.5, axis=0))
    pad = 0.04 * float(max(hi - lo))
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def shares(points: np.ndarray, box, cells: tuple[int, int]) -> np.ndarray:
    """(ny, nx): the share of `points` in each cell of `box`, in percent of all of them."""
    x0, x1, y0, y1 = box
    h, _, _ = np.histogram2d(points[:, 0], points[:, 1], bins=cells, range=[[x0, x1], [y0, y1]])
    return 100.0 * h.T / max(len(points), 1)


def draw_goal(ax, world: dict | None):
    world = world or {}
    gx, gy, r = world.get("goal_x", 0.0), world.get("goal_y", 0.0), world.get("goal_radius", 10.0)
    ax.add_patch(pyplot().Circle((gx, gy), r, fill=False, color=GOAL, lw=1.5, ls="--"))
    ax.plot([gx], [gy], marker="*", color=GOAL, ms=9, ls="none")


def log_ticks(low: float, high: float) -> list[float]:
    """Round values (1, 2 and 5 times a power of ten) between low and high, for a log colour bar."""
    ticks = [m * 10.0 ** k for k in range(int(np.floor(np.log10(low))), int(np.ceil(np.log10(high))) + 1)
             for m in (1, 2, 5)]
    return [float(f"{t:.3g}") for t in ticks if low <= t <= high] or [low, high]


def _layout(episodes: list[dict], blue: str, world: dict | None, bins: int):
    """(shepherd points, blue points, box, cells (nx, ny), ratio)."""
    red_pts = np.concatenate([valid_positions(e["shepherd"], e["steps"]) for e in episodes])
    blue_pts = np.concatenate([valid_positions(e[blue], e["steps"]) for e in episodes])
    box = extent([red_pts, blue_pts], world)
    ratio = (box[3] - box[2]) / max(box[1] - box[0], 1e-9)
    cells = (bins, max(10, round(bins * ratio))) if ratio <= 1 else (max(10, round(bins / ratio)), bins)
    return red_pts, blue_pts, box, cells, ratio


def _footprint_axes(fig, ax, title: str, episodes: list[dict], blue: str, world: dict | None, bins: int) -> None:
    """The shepherd's share of steps per cell as a heat map with its colour bar, the blue entity's as contours."""
    from matplotlib.colors import LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter, NullFormatter

    red_pts, blue_pts, box, cells, _ = _layout(episodes, blue, world, bins)
    red = shares(red_pts, box, cells)
    positive = red[red > 0]
    norm = LogNorm(vmin=max(float(positive.min()), 1e-4), vmax=float(positive.max())) if positive.size else None
    image = ax.imshow(np.ma.masked_less_equal(red, 0), origin="lower", extent=box, interpolation="nearest",
                      aspect="equal", cmap="Reds", norm=norm)
    bar = fig.colorbar(image, ax=ax, shrink=0.82, pad=0.02)
    bar.set_label("shepherd: % of its steps in the cell (log scale)", fontsize=8)
    if norm is not None:
        bar.set_ticks(log_ticks(norm.vmin, norm.vmax))
    bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    bar.ax.yaxis.set_minor_formatter(NullFormatter())
    bar.ax.tick_params(labelsize=7)
    flock = shares(blue_pts, box, cells)
    name = ENTITY.get(blue, blue)
    if flock.max() > 0 and min(flock.shape) > 1:
        xs = np.linspace(box[0], box[1], cells[0] + 1)
        ys = np.linspace(box[2], box[3], cells[1] + 1)
        ax.contour((xs[:-1] + xs[1:]) / 2, (ys[:-1] + ys[1:]) / 2, flock, levels=[c * flock.max() for c in CONTOURS],
                   colors=SHEEP, linewidths=(0.6, 0.9, 1.4))
    draw_goal(ax, world)
    count = sum(len(e["steps"]) for e in episodes)
    width, height = (box[1] - box[0]) / cells[0], (box[3] - box[2]) / cells[1]
    ax.set_title(f"{short(title)}\n{count} held-out episodes, cells of {width:.1f} x {height:.1f} units", fontsize=9)
    ax.set_xlabel("x (world units)")
    ax.set_ylabel("y (world units)")
    ax.legend(handles=[Line2D([], [], color=SHEEP, label=f"{name}: contours at 1%, 10%, 50% of its densest cell"),
                       Line2D([], [], color=GOAL, ls="--", label="goal")], fontsize=7, loc="upper left")


def _usable(episodes, blue: str) -> list[dict]:
    return [e for e in episodes if e is not None and blue in e and "shepherd" in e and len(e["steps"])]


def footprint(label: str, episodes: list[dict], blue: str, world: dict | None, bins: int = 80):
    """Where the shepherd (heat map) and the `blue` entity (gcm or furthest, contours) spent the episodes."""
    episodes = _usable(episodes, blue)
    if not episodes:
        return None
    plt = pyplot()
    ratio = _layout(episodes, blue, world, 10)[4]
    shape = min(max(ratio, 0.3), 1.6)
    fig, ax = plt.subplots(figsize=(6.4 if shape <= 1 else 5.6 / shape + 1.6, 5.6 * min(shape, 1) + 0.9),
                           constrained_layout=True)
    _footprint_axes(fig, ax, label, episodes, blue, world, bins)
    return fig


def footprints(panels: list[tuple[str, list[dict], str]], world: dict | None, bins: int = 80):
    """One footprint per (label, episodes, blue entity), side by side."""
    panels = [(label, _usable(eps, blue), blue) for label, eps, blue in panels]
    panels = [p for p in panels if p[1]]
    if not panels:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.4 * len(panels), 5.0), constrained_layout=True,
                             squeeze=False)
    for ax, (label, eps, blue) in zip(axes[0], panels):
        _footprint_axes(fig, ax, label, eps, blue, world, bins)
    return fig


# ---------------------------------------------------------------- trajectories of recorded generations


def generation_panels(count: int, box):
    """A grid of `count` panels, three a row, each shaped like `box` (x0, x1, y0, y1)."""
    plt = pyplot()
    cols = min(count, 3)
    rows = (count + cols - 1) // cols
    ratio = min(max((box[3] - box[2]) / max(box[1] - box[0], 1e-9), 0.4), 1.5)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, (3.6 * ratio + 0.7) * rows + 0.4),
                             constrained_layout=True, squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:count])


def generation_title(gens: dict, k: int) -> str:
    steps = int(gens["steps"][k])
    outcome = f"passed at step {steps}" if bool(gens["passed"][k]) else f"not passed in {steps} steps"
    return f"generation {int(gens['generations'][k])}: {outcome}\nfitness {float(gens['fitness'][k]):.4g}"


def generations_box(gens: dict, world: dict | None):
    pts = []
    for k in range(len(gens["generations"])):
        steps = int(gens["steps"][k])
        pts.append(gens["shepherd"][k, : steps + 1])
        pts.append(gens["sheep"][k, : steps + 1].reshape(-1, 2))
    pts = [p[np.all(np.isfinite(p), axis=1)] for p in pts]
    return extent(pts, world)


def trajectories(label: str, gens: dict | None, world: dict | None):
    """Small multiples: each recorded generation's best network on held-out episode 0, whole episode."""
    if gens is None or len(gens.get("generations", [])) == 0:
        return None
    from matplotlib.lines import Line2D

    count = len(gens["generations"])
    box = generations_box(gens, world)
    fig, axes = generation_panels(count, box)
    for k, ax in enumerate(axes):
        steps = int(gens["steps"][k])
        sheep, shepherd = gens["sheep"][k, : steps + 1], gens["shepherd"][k, : steps + 1]
        for i in range(sheep.shape[1]):
            ax.plot(sheep[:, i, 0], sheep[:, i, 1], color=SHEEP, alpha=0.25, lw=0.6)
        ax.scatter(sheep[0, :, 0], sheep[0, :, 1], s=6, color="0.55", zorder=2)
        ax.scatter(sheep[-1, :, 0], sheep[-1, :, 1], s=8, color=SHEEP, zorder=3)
        ax.plot(shepherd[:, 0], shepherd[:, 1], color=SHEPHERD, lw=1.2)
        ax.plot(shepherd[-1, 0], shepherd[-1, 1], marker="o", color=SHEPHERD, ms=5)
        draw_goal(ax, world)
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
        ax.set_aspect("equal")
        ax.set_title(generation_title(gens, k), fontsize=9)
        ax.set_xlabel("x", fontsize=8)
        ax.set_ylabel("y", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(handles=[Line2D([], [], color=SHEPHERD, label="shepherd path"),
                            Line2D([], [], color=SHEEP, alpha=0.5, label="sheep paths"),
                            Line2D([], [], color="0.55", marker="o", ls="none", ms=3, label="sheep start"),
                            Line2D([], [], color=SHEEP, marker="o", ls="none", ms=3, label="sheep end")],
                   fontsize=6.5, loc="best")
    fig.suptitle(f"{short(label)}: best network of each recorded generation, held-out episode 0", fontsize=10)
    return fig
