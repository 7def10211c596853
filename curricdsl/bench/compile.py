"""`curricc bench compile`: cold and warm compile of a curriculum, each in a new process.

cold: a fresh NUMBA_CACHE_DIR and a fresh build directory, so parse, check, generate and numba's JIT of every
kernel the rollout takes all run (target < 10 s); `all_kernels` also compiles the lazily compiled per-rule
kernels. warm: a new process with both caches in place (target < 1.5 s). Figures are wall times inside the
child from before `import curricdsl.compiler` to the kernels ready, of the whole child process, and the child's
CPU time (the steadier figure on a loaded machine).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from curricdsl.commands.counts import count

DESCRIPTION = "cold (fresh caches) and warm (cached) compile of a curriculum, each timed in a new process"
SHIPPED = Path(__file__).resolve().parents[2] / "curricula" / "shepherding.curric"

_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from curricdsl.compiler import build
t1 = time.perf_counter()
c = build(sys.argv[1])
t2 = time.perf_counter()
import numpy as np
from sim.vocabulary import FRAME_SIZE
f = np.zeros(FRAME_SIZE)
for name in c.instructions:
    c.reward_rules(name)(f, f, np.zeros(max(len(c.rules(name)), 1)))
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "build_s": t2 - t0, "all_kernels_s": t3 - t0,
                  "cpu_s": time.process_time()}))
"""


def add_arguments(parser) -> None:
    parser.add_argument("--curriculum", default=str(SHIPPED), help="the curriculum (default: the shipped one)")
    parser.add_argument("--repeat", type=count(), default=3, help="warm repeats; the best is kept (default 3)")


def _child(path: str, env: dict) -> dict:
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _CHILD, path], capture_output=True, text=True, env=env,
                         timeout=600)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(f"the compile child failed: {out.stderr.strip()[-2000:]}")
    figures = json.loads(out.stdout.strip().splitlines()[-1])
    figures["process_s"] = wall
    return figures


def run(args) -> dict:
    path = str(Path(args.curriculum).resolve())
    with tempfile.TemporaryDirectory(prefix="curricc-bench-") as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"), CURRICC_BUILD_DIR=str(Path(tmp) / "build"))
        cold = _child(path, env)
        warm = min((_child(path, env) for _ in range(max(1, args.repeat))), key=lambda f: f["all_kernels_s"])
    figures = {"curriculum": path, "cold": cold, "warm": warm, "targets": {"cold_s": 10.0, "warm_s": 1.5}}
    if not args.json:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"curricc bench compile: {Path(path).name} (seconds, each in a new process)")
        for col in ("", "import", "build (rollout kernels)", "+ per-rule kernels", "whole process", "process CPU"):
            table.add_column(col, justify="right")
        for label, f in (("cold", cold), ("warm", warm)):
            table.add_row(label, f"{f['import_s']:.2f}", f"{f['build_s']:.2f}", f"{f['all_kernels_s']:.2f}",
                          f"{f['process_s']:.2f}", f"{f['cpu_s']:.2f}")
        Console().print(table)
        print("targets: cold < 10 s, warm < 1.5 s (build)")
    return figures
