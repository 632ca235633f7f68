"""Time the coupled solver: full FE vs modal model, one sample at a time vs batched.

The paper's bridge (``bvi_nb.paper.bridge()``) with Vehicle I at 10 m/s on the lane
y = 3.201 m over "damaged" roughness, outputs at nodes 10, 38 and 59, default time step.
For each bridge model (``n_modes=None`` = full FE, and a modal model) it times

* batch 1: a loop of ``--loop`` single-sample crossings (time per crossing = per sample);
* batch N: one crossing carrying ``--batch`` samples (time per sample = total / N);

and prints the per-sample speed-up of batching. Profiles are generated, and the bridge's
eigenproblem solved, before timing (a warm-up crossing per model). Timings are wall-clock
(``time.perf_counter``), the best of ``--repeat`` repetitions with the models interleaved
(the machine may be shared); pin the BLAS threads for comparable numbers::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_solver.py [--quick]

This is a script, not a test.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from bvi_nb import paper, roughness, simulate


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="small configuration: --loop 5 --batch 100")
    parser.add_argument("--loop", type=int, default=None,
                        help="single-sample crossings timed for batch 1 (default 20)")
    parser.add_argument("--batch", type=int, default=None,
                        help="samples in the batched crossing (default 1000)")
    parser.add_argument("--modes", type=int, default=40,
                        help="modes of the modal model (default 40)")
    parser.add_argument("--repeat", type=int, default=3,
                        help="repetitions; the best (smallest) time of each is reported "
                             "(default 3)")
    parser.add_argument("--pavement", default="damaged", choices=paper.PAVEMENTS)
    parser.add_argument("--seed", type=int, default=paper.SEED)
    args = parser.parse_args(argv)
    if args.loop is None:
        args.loop = 5 if args.quick else 20
    if args.batch is None:
        args.batch = 100 if args.quick else 1000
    if min(args.loop, args.batch, args.repeat) < 1:
        parser.error("--loop, --batch and --repeat must be >= 1")
    return args


def main(argv=None) -> None:
    args = parse_args(argv)
    bridge = paper.bridge()
    vehicle = paper.VEHICLE_I
    n_profiles = max(args.loop, args.batch)
    profiles = roughness.sample(paper.pavement(args.pavement), length=bridge.length, dx=0.05,
                                n_samples=n_profiles, seed=args.seed)
    dt = simulate.default_dt(bridge, vehicle, speed=paper.SPEED, lane_y=paper.LANE_Y,
                             f_road=profiles.f_max)
    kwargs = dict(speed=paper.SPEED, lane_y=paper.LANE_Y, nodes=paper.OUTPUT_NODES, dt=dt)
    n_steps = simulate.crossing(bridge, vehicle, profile=profiles[0], **kwargs).t.size

    threads = {k: os.environ.get(k, "unset") for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    print(f"bvi_nb solver benchmark ({'quick' if args.quick else 'full'} configuration)")
    print(f"  paper bridge: {bridge.n_dof} dofs, span {bridge.length:.3f} m; Vehicle I, "
          f"{paper.SPEED:g} m/s, {args.pavement} pavement (seed {args.seed})")
    print(f"  dt = {1e3 * dt:.4f} ms, {n_steps} steps per crossing")
    print(f"  batch 1 = loop of {args.loop} crossings, batch {args.batch} = one crossing; "
          f"best of {args.repeat}")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, "
          + ", ".join(f"{k}={v}" for k, v in threads.items()))

    models = {"full FE": None, f"modal ({args.modes})": args.modes}
    for n_modes in models.values():  # warm-up: eigenproblem, imports, caches
        simulate.crossing(bridge, vehicle, profile=profiles[0], n_modes=n_modes, **kwargs)
    best = {label: [np.inf, np.inf] for label in models}
    batch = profiles[:args.batch]
    for _ in range(args.repeat):  # models interleaved so they see the same machine load
        for label, n_modes in models.items():
            t0 = time.perf_counter()
            for k in range(args.loop):
                simulate.crossing(bridge, vehicle, profile=profiles[k], n_modes=n_modes,
                                  **kwargs)
            single = (time.perf_counter() - t0) / args.loop
            t0 = time.perf_counter()
            simulate.crossing(bridge, vehicle, profile=batch, n_modes=n_modes, **kwargs)
            batched = time.perf_counter() - t0
            best[label] = [min(best[label][0], single), min(best[label][1], batched)]
    rows = [(label, *best[label]) for label in models]

    n = args.batch
    print()
    header = (f"{'model':<12s} | {'batch 1':>12s} | {f'batch {n}':>12s} {'':>12s} | "
              f"{'batched speed-up':>16s}")
    sub = (f"{'':<12s} | {'per crossing':>12s} | {'per crossing':>12s} {'per sample':>12s} | "
           f"{'per sample':>16s}")
    print(header)
    print(sub)
    print("-" * len(header))
    for label, single, batched in rows:
        print(f"{label:<12s} | {single * 1e3:9.1f} ms | {batched:10.3f} s  "
              f"{batched / n * 1e3:9.3f} ms | {single / (batched / n):15.1f}x")
    print("-" * len(header))
    (_, s_full, b_full), (_, s_modal, b_modal) = rows
    print(f"full / modal time: batch 1 {s_full / s_modal:.2f}x, batch {n} {b_full / b_modal:.2f}x")
    print(f"{n} samples one at a time would take {s_full * n:.1f} s (full FE), "
          f"{s_modal * n:.1f} s (modal), batched {b_full:.1f} s and {b_modal:.1f} s")


if __name__ == "__main__":
    main()
