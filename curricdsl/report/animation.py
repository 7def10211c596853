"""The animation of the recorded generations: every generation's best network on held-out episode 0, side by
side and in step, as a GIF (written by Pillow)."""

from __future__ import annotations

import io

import numpy as np

from curricdsl.report.figures import SHEEP, SHEPHERD, pyplot, short
from curricdsl.report.maps import draw_goal, generation_panels, generation_title, generations_box

MAX_FRAMES = 50
FPS = 8
DPI = 75


def frame_steps(longest: int, frames: int = MAX_FRAMES) -> np.ndarray:
    """The steps shown: evenly spaced from 0 to the longest episode, the last step included."""
    return np.unique(np.linspace(0, longest, min(frames, longest + 1)).round().astype(int))


class PaletteFrames:
    """The frames of a GIF, grabbed from the canvas as blitted: only the moving artists are drawn per frame (a full
    redraw per frame, mostly text, took ten times longer), and every frame is mapped onto the first frame's palette
    (Pillow's per-frame median cut was most of the rest). Pillow writes the GIF itself, through its public API."""

    def __init__(self, canvas):
        self.canvas = canvas
        self.frames = []

    def grab(self) -> None:
        from PIL import Image

        im = Image.frombuffer("RGBA", self.canvas.get_width_height(), self.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        im = im.convert("RGB")
        if not self.frames:
            self.frames.append(im.quantize(colors=96, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE))
        else:
            self.frames.append(im.quantize(palette=self.frames[0], dither=Image.Dither.NONE))

    def gif(self) -> bytes:
        buffer = io.BytesIO()
        self.frames[0].save(buffer, format="GIF", save_all=True, append_images=self.frames[1:],
                            duration=round(1000 / FPS), loop=0)
        return buffer.getvalue()


def generations_gif(label: str, gens: dict | None, world: dict | None, frames_wanted: int = MAX_FRAMES) -> bytes | None:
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
    fig.suptitle(f"{short(label)}: recorded generations on held-out episode 0 (red: shepherd, blue: sheep)", fontsize=10)
    fig.canvas.draw()  # the still parts, laid out once
    fig.set_layout_engine("none")
    background = fig.canvas.copy_from_bbox(fig.bbox)
    frames = PaletteFrames(fig.canvas)
    for t in frame_steps(max(steps), frames_wanted):
        fig.canvas.restore_region(background)
        for k, (ax, flock, trail, dog, clock) in enumerate(moving):
            at = min(int(t), steps[k])
            flock.set_offsets(gens["sheep"][k, at])
            trail.set_data(gens["shepherd"][k, : at + 1, 0], gens["shepherd"][k, : at + 1, 1])
            dog.set_data([gens["shepherd"][k, at, 0]], [gens["shepherd"][k, at, 1]])
            clock.set_text(f"step {at}" + (" (ended)" if t > steps[k] else ""))
            for a in (flock, trail, dog, clock):
                ax.draw_artist(a)
        frames.grab()
    data = frames.gif()
    plt.close(fig)
    return data
