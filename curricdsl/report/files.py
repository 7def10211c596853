"""Figures written atomically, through the shared atomic writer of curricdsl/files.py."""

from __future__ import annotations

from pathlib import Path

from curricdsl.files import write_atomic

def write_figure_atomic(fig, path: Path, **savefig) -> None:
    """Save a matplotlib figure atomically (format from the suffix)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".") or "png", dpi=savefig.pop("dpi", 110), **savefig)
    write_atomic(path, buf.getvalue())
