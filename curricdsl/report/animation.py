"""The animation of the recorded generations: every generation's best network on held-out episode 0, side by
side and in step, as a GIF (matplotlib's PillowWriter)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from curricdsl.report.figures import SHEEP, SHEPHERD, pyplot
from curricdsl.report.maps import draw_goal, generation_panels, generation_title, generations_box

MAX_FRAMES = 50
FPS = 8
DPI = 75


def frame_steps(longest: int, frames: int = MAX_FRAMES) -> np.ndarray:
    """The steps shown: evenly spaced from 0 to the longest episode, the last step included."""
    return np.unique(np.linspace(0, longest, min(frames, longest + 1)).round().astype(int))


def _writer():
    from matplotlib.animation import PillowWriter
    from PIL import Image

    class BlitWriter(PillowWriter):
        """PillowWriter grabbing the canvas as blitted: only the moving artists are drawn per frame (a full
        redraw per frame, mostly text, took ten times longer), and every frame mapped onto the first frame's
        palette (Pillow's per-frame median cut was most of the rest)."""

        palette = None

        def grab_frame(self, **savefig_kwargs):
            canvas = self.fig.canvas
            im = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
            im = im.convert("RGB")
            if self.palette is None:
                self.palette = im.quantize(colors=96, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
                self._frames.append(self.palette)
            else:
                self._frames.append(im.quantize(palette=self.palette, dither=Image.Dither.NONE))

    return BlitWriter(fps=FPS)


def generations_gif(label: str, gens: dict | None, world: dict | None, frames: int = MAX_FRAMES) -> bytes | None:
    """GIF bytes, or None without recorded generations."""
    if gens is None or len(gens.get("generations", [])) == 0:
        return None
    plt = pyplot()
    count = len(gens["generations"])
    steps = [int(s) for s in gens["steps"]]
    box = generations_box(gens, world)
    fig, axes = generation_panels(count, box)
    fig.set_dpi(DPI)
    moving = []  # (axes, sheep, trail, shepherd, clock) per panel
    for k, ax in enumerate(axes):
        draw_goal(ax, world)
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
        ax.set_aspect("equal")
        ax.set_title(generation_title(gens, k), fontsize=9)
        ax.tick_params(labelsize=7)
        artists = (ax.scatter(gens["sheep"][k, 0, :, 0], gens["sheep"][k, 0, :, 1], s=8, color=SHEEP),
                   ax.plot([], [], color=SHEPHERD, lw=1.1)[0],
                   ax.plot([], [], marker="o", color=SHEPHERD, ms=5, ls="none")[0],
                   ax.text(0.98, 0.97, "", transform=ax.transAxes, fontsize=8, ha="right", va="top"))
        for a in artists:
            a.set_animated(True)
        moving.append((ax, *artists))
    fig.suptitle(f"{label}: recorded generations on held-out episode 0 (red: shepherd, blue: sheep)", fontsize=10)
    fig.canvas.draw()  # the still parts, laid out once
    fig.set_layout_engine("none")
    background = fig.canvas.copy_from_bbox(fig.bbox)
    writer = _writer()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "generations.gif"
        with writer.saving(fig, path, DPI):
            for t in frame_steps(max(steps), frames):
                fig.canvas.restore_region(background)
                for k, (ax, flock, trail, dog, clock) in enumerate(moving):
                    at = min(int(t), steps[k])
                    flock.set_offsets(gens["sheep"][k, at])
                    trail.set_data(gens["shepherd"][k, : at + 1, 0], gens["shepherd"][k, : at + 1, 1])
                    dog.set_data([gens["shepherd"][k, at, 0]], [gens["shepherd"][k, at, 1]])
                    clock.set_text(f"step {at}" + (" (ended)" if t > steps[k] else ""))
                    for a in (flock, trail, dog, clock):
                        ax.draw_artist(a)
                writer.grab_frame()
        data = path.read_bytes()
    plt.close(fig)
    return data
