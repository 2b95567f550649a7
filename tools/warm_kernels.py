"""Compile (and cache) the numba kernels of fma_planner.core.primitives once, at install time
(generation, input_feasibility, position_feasibility, polynomials).

Without this the first test or experiment that generates primitives compiles them (4-13 s of
CPU), which on a 2-core machine starves whatever node graph runs beside it.

Usage: python tools/warm_kernels.py
"""
from __future__ import annotations

import time

import numpy as np

from fma_planner.core.primitives import generate


def main() -> int:
    start = time.perf_counter()
    zeros = np.zeros((2, 3))
    P = generate(zeros, zeros, zeros, np.array([1.0, 2.0]), pos=np.ones((2, 3)), vel=zeros,
                 acc=zeros)
    P.input_feasibility(5.0, 25.0, 20.0, 0.02)
    P.plane_feasible(np.zeros(3), np.array([0.0, 0.0, 1.0]))
    P.box_feasible((-5.0, -5.0, 0.0), (5.0, 5.0, 10.0))
    print(f'primitive kernels ready in {time.perf_counter() - start:.1f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
