"""Maps of the field, from stored episodes only: footprint heat maps (the paper's Figure 3) and the
trajectories of the recorded generations (the still; animation.py makes the GIF).

Every function returns a matplotlib Figure, or None when its data are missing.
"""

from __future__ import annotations

import numpy as np

from curricdsl.report.figures import GOAL, SHEEP, SHEPHERD, pyplot


# ---------------------------------------------------------------- footprints (the paper's Figure 3)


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


def _density(points: np.ndarray, box, bins: tuple[int, int]) -> np.ndarray:
    x0, x1, y0, y1 = box
    h, _, _ = np.histogram2d(points[:, 0], points[:, 1], bins=bins, range=[[x0, x1], [y0, y1]])
    h = np.log1p(h.T)
    return h / h.max() if h.max() > 0 else h


def draw_goal(ax, world: dict | None):
    world = world or {}
    gx, gy, r = world.get("goal_x", 0.0), world.get("goal_y", 0.0), world.get("goal_radius", 10.0)
    ax.add_patch(pyplot().Circle((gx, gy), r, fill=False, color=GOAL, lw=1.5, ls="--"))
    ax.plot([gx], [gy], marker="*", color=GOAL, ms=9, ls="none")


def _footprint_image(episodes: list[dict], blue: str, world: dict | None, bins: int):
    """(RGB image, box, ratio): red where the shepherd was, blue where `blue` was, dark where both were."""
    red_pts = np.concatenate([valid_positions(e["shepherd"], e["steps"]) for e in episodes])
    blue_pts = np.concatenate([valid_positions(e[blue], e["steps"]) for e in episodes])
    box = extent([red_pts, blue_pts], world)
    ratio = (box[3] - box[2]) / max(box[1] - box[0], 1e-9)
    cells = (bins, max(10, round(bins * ratio))) if ratio <= 1 else (max(10, round(bins / ratio)), bins)
    s, b = _density(red_pts, box, cells), _density(blue_pts, box, cells)
    return np.stack([1 - b, (1 - s) * (1 - b), 1 - s], axis=-1), box, ratio


def _footprint_axes(ax, title: str, episodes: list[dict], blue: str, world: dict | None, bins: int) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    image, box, _ = _footprint_image(episodes, blue, world, bins)
    ax.imshow(image, origin="lower", extent=box, interpolation="nearest", aspect="equal")
    draw_goal(ax, world)
    count = sum(len(e["steps"]) for e in episodes)
    name = {"gcm": "GCM of the flock", "furthest": "furthest sheep"}.get(blue, blue)
    ax.set_title(f"{title}\nfootprint over {count} held-out episodes", fontsize=10)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(handles=[Patch(color=SHEPHERD, label="shepherd"), Patch(color=SHEEP, label=name),
                       Line2D([], [], color=GOAL, ls="--", label="goal")], fontsize=8, loc="upper left")


def _usable(episodes, blue: str) -> list[dict]:
    return [e for e in episodes if e is not None and blue in e and "shepherd" in e and len(e["steps"])]


def footprint(label: str, episodes: list[dict], blue: str, world: dict | None, bins: int = 80):
    """Heat map of where the shepherd (red) and the `blue` entity (gcm or furthest) spent the episodes."""
    episodes = _usable(episodes, blue)
    if not episodes:
        return None
    plt = pyplot()
    _, _, ratio = _footprint_image(episodes, blue, world, 10)
    shape = min(max(ratio, 0.3), 1.6)
    fig, ax = plt.subplots(figsize=(5.6 if shape <= 1 else 5.6 / shape + 0.8, 5.6 * min(shape, 1) + 0.9),
                           constrained_layout=True)
    _footprint_axes(ax, label, episodes, blue, world, bins)
    return fig


def footprints(panels: list[tuple[str, list[dict], str]], world: dict | None, bins: int = 80):
    """The paper's Figure 3: one footprint per (label, episodes, blue entity), side by side."""
    panels = [(label, _usable(eps, blue), blue) for label, eps, blue in panels]
    panels = [p for p in panels if p[1]]
    if not panels:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.9), constrained_layout=True,
                             squeeze=False)
    for ax, (label, eps, blue) in zip(axes[0], panels):
        _footprint_axes(ax, label, eps, blue, world, bins)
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
    fig.suptitle(f"{label}: best network of each recorded generation, held-out episode 0", fontsize=10)
    return fig
