"""What this machine can do at most: memory bandwidth and floating-point throughput of one core.

    .venv/bin/python benchmarks/dem/machine_limits.py [--mib 256] [--repeats 7]

The ceilings against which docs/benchmarks-dem.md (section 8) sets the pair kernel's bytes and
flops:

* memory bandwidth, stream-like: copy ``a[i] = b[i]`` and triad ``a[i] = b[i] + s c[i]`` over
  arrays far larger than the caches (``--mib`` each), in NumPy and in a numba loop; the bytes
  counted are those the loop names (16 per element for copy, 24 for triad; the write-allocate
  read of ``a`` that a cache adds is not counted, as in STREAM);
* the same two loops on arrays that fit in the L3 cache (4 MiB each: the pair list and the
  grains of N = 8192 together take about 2 MiB) and in the L2 cache (256 KiB each: the grains of
  N = 2048, and the neighbourhood a sorted pair list gathers from at any N);
* floating-point throughput, numba loops compiled for the host: scalar and SIMD fused
  multiply-adds on many independent chains (the peak), scalar division and square root on
  independent values (their throughput, the ops of the pair kernel's critical path), and the
  latency of a dependent chain of additions (3 cycles on AMD Zen 3 and Intel since Skylake-SP:
  the core clock follows from it).

Everything single-threaded, process CPU time, best of ``--repeats``. The machine code of the
throughput loops is checked (``--show-asm`` prints the instruction counts of each): a loop
meant to be scalar must hold no ``ymm`` arithmetic and a SIMD one must.
"""

from __future__ import annotations

import argparse
import re
import sys
import time

import numpy as np
from numba import njit

# independent chains in the throughput loops: more than FMA latency x FMA units (4 x 2 on Zen 3)
CHAINS = 16


@njit(cache=True)
def copy_loop(a, b):
    for i in range(a.shape[0]):
        a[i] = b[i]


@njit(cache=True)
def triad_loop(a, b, c, s):
    for i in range(a.shape[0]):
        a[i] = b[i] + s * c[i]


@njit(cache=True, fastmath={"contract"})
def simd_fma(acc, multiplier, addend, rounds):
    """acc[k] = acc[k] m + a, ``rounds`` times over an L1-sized array: LLVM vectorizes it (fused
    multiply-adds on full vector registers, CHAINS-wide and more of independent work)."""
    for _ in range(rounds):
        for k in range(acc.shape[0]):
            acc[k] = acc[k] * multiplier + addend


@njit(cache=True, fastmath={"contract"})
def scalar_fma(values, multiplier, addend, rounds):
    """Scalar fused multiply-adds on CHAINS independent chains. The chains are different
    functions of one another's index (a mix of +/- addend) so that the SLP vectorizer does not
    pack them into vectors (checked in the machine code)."""
    x0, x1, x2, x3 = values[0], values[1], values[2], values[3]
    x4, x5, x6, x7 = values[4], values[5], values[6], values[7]
    x8, x9, x10, x11 = values[8], values[9], values[10], values[11]
    x12, x13, x14, x15 = values[12], values[13], values[14], values[15]
    for _ in range(rounds):
        x0 = x0 * multiplier + addend
        x1 = x1 * multiplier - addend
        x2 = addend - x2 * multiplier
        x3 = x3 * multiplier + addend
        x4 = x4 * multiplier - addend
        x5 = addend - x5 * multiplier
        x6 = x6 * multiplier + addend
        x7 = x7 * multiplier - addend
        x8 = addend - x8 * multiplier
        x9 = x9 * multiplier + addend
        x10 = x10 * multiplier - addend
        x11 = addend - x11 * multiplier
        x12 = x12 * multiplier + addend
        x13 = x13 * multiplier - addend
        x14 = addend - x14 * multiplier
        x15 = x15 * multiplier + addend
    return x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + x8 + x9 + x10 + x11 + x12 + x13 + x14 + x15


@njit(cache=True)
def scalar_division(values, rounds):
    """Sum of 1/x over the values, ``rounds`` times: the divisions are independent, the sum is an
    ordered (unvectorizable) chain of additions, cheaper than a division."""
    total = 0.0
    for _ in range(rounds):
        for k in range(values.shape[0]):
            total += 1.0 / values[k]
    return total


@njit(cache=True)
def scalar_sqrt(values, rounds):
    """Sum of √x over the values, ``rounds`` times (as :func:`scalar_division`)."""
    total = 0.0
    for _ in range(rounds):
        for k in range(values.shape[0]):
            total += np.sqrt(values[k])
    return total


@njit(cache=True)
def dependent_adds(start, step, count):
    """``count`` additions, each waiting for the one before: the latency of an addition."""
    x = start
    for _ in range(count):
        x = x + step
        x = x - step * 0.5
    return x


def best_seconds(call, repeats: int) -> float:
    """The least process CPU time of ``repeats`` calls of ``call``."""
    best = np.inf
    for _ in range(repeats):
        started = time.process_time()
        call()
        best = min(best, time.process_time() - started)
    return best


def instruction_counts(dispatcher) -> dict[str, int]:
    """Counts of the arithmetic of a compiled function's machine code (its first signature):
    scalar (``sd``) and vector (``ymm``) fused multiply-adds, divisions and square roots."""
    asm = next(iter(dispatcher.inspect_asm().values()))
    patterns = {
        "vfmadd/vfmsub/vfnmadd sd": r"\bvf(n?m(add|sub))\d+sd\b",
        "vfmadd/vfmsub/vfnmadd pd": r"\bvf(n?m(add|sub))\d+pd\b",
        "ymm registers used": r"%ymm\d+",
        "vdivsd": r"\bvdivsd\b",
        "vdivpd": r"\bvdivpd\b",
        "vsqrtsd": r"\bvsqrtsd\b",
        "vsqrtpd": r"\bvsqrtpd\b",
    }
    return {name: len(re.findall(pattern, asm)) for name, pattern in patterns.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mib", type=int, default=256, help="MiB per array of the memory runs")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--show-asm", action="store_true")
    args = parser.parse_args(argv)
    if args.mib <= 0 or args.repeats <= 0:
        parser.error("--mib and --repeats must be > 0")

    print("| what | value |")
    print("|---|---|")
    rows: dict[str, float] = {}
    for label, size in (("memory", args.mib * 2**20 // 8), ("L3", 2**19), ("L2", 2**15)):
        b = np.random.default_rng(0).random(size)
        c = np.random.default_rng(1).random(size)
        a = np.empty(size)
        repeat = max(1, 2**24 // size)  # enough work per timing in the small case
        copy_loop(a, b)
        triad_loop(a, b, c, 3.0)

        def numba_copy(a=a, b=b, repeat=repeat):
            for _ in range(repeat):
                copy_loop(a, b)

        def numba_triad(a=a, b=b, c=c, repeat=repeat):
            for _ in range(repeat):
                triad_loop(a, b, c, 3.0)

        def numpy_copy(a=a, b=b, repeat=repeat):
            for _ in range(repeat):
                np.copyto(a, b)

        def numpy_triad(a=a, b=b, c=c, repeat=repeat):
            for _ in range(repeat):
                np.multiply(c, 3.0, out=a)
                a += b  # two passes: NumPy's triad moves 40 bytes for the 24 counted

        for name, call, per_element in (
            ("copy, numba", numba_copy, 16),
            ("triad, numba", numba_triad, 24),
            ("copy, NumPy", numpy_copy, 16),
            ("triad, NumPy (two passes)", numpy_triad, 24),
        ):
            seconds = best_seconds(call, args.repeats)
            rate = per_element * size * repeat / seconds / 1e9
            rows[f"{label} {name}"] = rate
            print(f"| {label} bandwidth, {name} | {rate:.1f} GB/s |", flush=True)

    values = np.random.default_rng(2).random(4096) + 1.0
    acc = values[:512].copy()
    rounds = 20000
    simd_fma(acc, 0.999, 1e-3, 1)
    seconds = best_seconds(lambda: simd_fma(acc, 0.999, 1e-3, rounds), args.repeats)
    simd_rate = acc.shape[0] * rounds / seconds / 1e9
    print(f"| SIMD fused multiply-adds (vector FMA, {acc.shape[0]} lanes of work) | "
          f"{simd_rate:.2f} G FMA/s = {2 * simd_rate:.1f} GFLOP/s |", flush=True)  # fmt: skip
    chain_rounds = 20_000_000
    scalar_fma(values, 0.999, 1e-3, 1)
    seconds = best_seconds(lambda: scalar_fma(values, 0.999, 1e-3, chain_rounds), args.repeats)
    scalar_rate = CHAINS * chain_rounds / seconds / 1e9
    print(f"| scalar fused multiply-adds ({CHAINS} chains) | {scalar_rate:.2f} G FMA/s = "
          f"{2 * scalar_rate:.1f} GFLOP/s |", flush=True)  # fmt: skip
    division_rounds = 5000
    scalar_division(values, 1)
    seconds = best_seconds(lambda: scalar_division(values, division_rounds), args.repeats)
    division_ns = seconds / (values.shape[0] * division_rounds) * 1e9
    print(f"| scalar division, independent (throughput) | {division_ns:.2f} ns each |",
          flush=True)  # fmt: skip
    scalar_sqrt(values, 1)
    seconds = best_seconds(lambda: scalar_sqrt(values, division_rounds), args.repeats)
    sqrt_ns = seconds / (values.shape[0] * division_rounds) * 1e9
    print(f"| scalar square root, independent (throughput) | {sqrt_ns:.2f} ns each |",
          flush=True)  # fmt: skip
    count = 50_000_000
    dependent_adds(1.0, 1e-9, 1)
    seconds = best_seconds(lambda: dependent_adds(1.0, 1e-9, count), args.repeats)
    add_ns = seconds / (2 * count) * 1e9
    print(f"| dependent addition (latency) | {add_ns:.3f} ns each: core clock "
          f"{3.0 / add_ns:.2f} GHz if an addition takes 3 cycles |", flush=True)  # fmt: skip
    if args.show_asm:
        for dispatcher in (simd_fma, scalar_fma, scalar_division, scalar_sqrt, dependent_adds):
            print(f"{dispatcher.__name__}: {instruction_counts(dispatcher)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
