"""The width of the machine's SIMD registers, in doubles: the step pads its rows to whole registers."""

from __future__ import annotations

import os


def simd_doubles() -> int:
    """Doubles in one SIMD register of the CPU numba compiles for: 8 with AVX-512, else 4 (AVX2; on a CPU with
    narrower vectors a multiple of them). The step's rows are padded to whole registers (sim.world.LANES): on
    an AVX2 machine a width of 8 left a 20-sheep row's passes a whole register of padding (1.04x measured by
    leaving it out on a Zen 3). Only the speed depends on it: any padding gives the same bits. numba keys its
    cache by the CPU, so each machine compiles with its own."""
    from llvmlite import binding

    if os.environ.get("NUMBA_CPU_NAME") not in (None, "", "host"):  # compiling for another CPU than this one
        return 4
    return 8 if binding.get_host_cpu_features().get("avx512f", False) else 4
