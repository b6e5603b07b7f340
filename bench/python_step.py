"""Gymnasium step time vs the Rust-only step at the same control rate.

    python bench/python_step.py [--steps N] [--control-hz HZ]

Both loops run in this process, one after the other, on the same episodes:
the Python loop steps ``comanip.gym.TrayCarryEnv`` (``env.step``: the
Python wrapper, the pyo3 call, the observation array and info dict), with
action (0, 0) (a pure admittance follower; the hard person leads), resetting
with the next seed whenever an episode ends; the Rust loop
(``comanip._core.bench_rust_steps``) runs the same ``step`` in Rust with
the same core seeds, without Python in the loop. Prints the median step
times and their ratio.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from comanip import _core
from comanip.gym import TrayCarryEnv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--control-hz", type=float, default=50.0)
    ap.add_argument("--study", default="builtin:quick")
    ap.add_argument("--partner", default="hard")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--make",
        action="store_true",
        help="step the env made by gymnasium.make (with its checker and order wrappers)",
    )
    ap.add_argument(
        "--vector",
        type=int,
        default=0,
        metavar="K",
        help="also measure the throughput of K envs in gymnasium.vector.AsyncVectorEnv and in TrayCarryVectorEnv",
    )
    args = ap.parse_args()

    if args.make:
        import gymnasium

        env = gymnasium.make(
            "comanip.gym:comanip/TrayCarry-v0",
            study=args.study,
            partner=args.partner,
            control_hz=args.control_hz,
        )
    else:
        env = TrayCarryEnv(study=args.study, partner=args.partner, control_hz=args.control_hz)
    action = np.zeros(2, dtype=np.float32)
    seed = args.seed
    env.reset(seed=seed)
    seeds = [env.unwrapped.core_seed]
    py_times = []
    for _ in range(args.steps):
        t0 = time.perf_counter()
        _, _, term, trunc, _ = env.step(action)
        py_times.append(time.perf_counter() - t0)
        if term or trunc:
            seed += 1
            env.reset(seed=seed)
            seeds.append(env.unwrapped.core_seed)

    rust_times = _core.bench_rust_steps(
        args.steps, seeds, study=args.study, partner=args.partner, control_hz=args.control_hz
    )
    py_med = statistics.median(py_times)
    rust_med = statistics.median(rust_times)
    period = 1e3 / args.control_hz
    print(
        f"TrayCarry-v0 at {args.control_hz:g} Hz ({1000 / args.control_hz:g} physics steps per "
        f"control step), {args.steps} steps over {len(seeds)} episodes, study {args.study}, "
        f"partner {args.partner}, env {'gymnasium.make' if args.make else 'TrayCarryEnv'}"
    )
    print(f"gymnasium env.step median: {py_med * 1e6:9.1f} us  (mean {statistics.fmean(py_times) * 1e6:.1f})")
    print(f"rust-only step   median:   {rust_med * 1e6:9.1f} us  (mean {statistics.fmean(rust_times) * 1e6:.1f})")
    print(f"ratio python / rust:       {py_med / rust_med:9.3f}  (target <= 2)")
    print(f"real-time factor (python): {period / (py_med * 1e3):9.1f}x")
    if args.vector:
        vector_throughput(args, py_times)


def vector_throughput(args: argparse.Namespace, py_times: list) -> None:
    """Env steps per second of K AsyncVectorEnv workers vs the single env above."""
    import functools

    import gymnasium

    k = args.vector
    make = functools.partial(
        TrayCarryEnv, study=args.study, partner=args.partner, control_hz=args.control_hz
    )
    venv = gymnasium.vector.AsyncVectorEnv([make] * k)
    try:
        venv.reset(seed=[args.seed + i for i in range(k)])
        actions = np.zeros((k, 2), dtype=np.float32)
        n = max(1, args.steps // k)
        t0 = time.perf_counter()
        for _ in range(n):
            venv.step(actions)
        wall = time.perf_counter() - t0
    finally:
        venv.close()
    single = len(py_times) / sum(py_times)
    vec = n * k / wall
    print(
        f"AsyncVectorEnv x{k}:     {vec:9.0f} env steps/s vs {single:.0f} for one env "
        f"in this process ({vec / single:.2f}x)"
    )
    from comanip.gym import TrayCarryVectorEnv

    renv = TrayCarryVectorEnv(
        k, study=args.study, partner=args.partner, control_hz=args.control_hz
    )
    renv.reset(seed=args.seed)
    t0 = time.perf_counter()
    for _ in range(n):
        renv.step(actions)
    wall = time.perf_counter() - t0
    rv = n * k / wall
    print(
        f"TrayCarryVectorEnv x{k}: {rv:9.0f} env steps/s vs {single:.0f} for one env "
        f"({rv / single:.2f}x; Rust threads, GIL released)"
    )


if __name__ == "__main__":
    main()
