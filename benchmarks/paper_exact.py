"""One paper case: exact SD against a large superposition Monte Carlo, and DAF fractiles.

For ``--pavement`` and ``--vehicle`` (the paper's bridge, 10 m/s, lane y = 3.201 m, nodes
10, 38, 59, default time step, ``--modes`` modes, default the full FE model as in
``bvi-nb paper``) it prints

* the cost of :func:`bvi_nb.moments.response_statistics` (seconds, marches);
* a ``--samples`` Monte Carlo by ``montecarlo.run(method="superposition")`` (seconds) and
  the worst and mean ``(MC SD - exact SD) / SE`` over the history and the outputs, with the
  Gaussian SE ``sigma / sqrt(2 (n - 1))``;
* the 50/90/95/99/99.9 % DAF fractiles with 95 % bootstrap intervals (``--bootstrap``
  resamples, seed 0) and the fitted double log-normal's fractiles.

    OMP_NUM_THREADS=1 python benchmarks/paper_exact.py --pavement normal --vehicle I \\
        --samples 100000

This is a script, not a test (~3 min for 1e5 samples on one core).
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from bvi_nb import moments, montecarlo, paper
from bvi_nb.simulate import TensileContactWarning


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pavement", default="normal", choices=paper.PAVEMENTS)
    parser.add_argument("--vehicle", default="I", choices=tuple(paper.VEHICLES))
    parser.add_argument("--samples", type=int, default=100000)
    parser.add_argument("--modes", type=int, default=None)
    parser.add_argument("--bootstrap", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=paper.SEED)
    args = parser.parse_args()
    warnings.simplefilter("ignore", TensileContactWarning)
    bridge, vehicle = paper.bridge(), paper.VEHICLES[args.vehicle]
    psd = paper.pavement(args.pavement)
    common = dict(speed=paper.SPEED, lane_y=paper.LANE_Y, nodes=paper.OUTPUT_NODES,
                  n_modes=args.modes)
    start = time.perf_counter()
    exact = moments.response_statistics(bridge, vehicle, psd, **common)
    t_exact = time.perf_counter() - start
    print(f"{args.pavement} / Vehicle {args.vehicle}, n_modes={args.modes}: exact statistics "
          f"{t_exact:.1f} s, {exact.n_marches} marches, last change {exact.change:.1e}")
    start = time.perf_counter()
    mc = montecarlo.run(bridge, vehicle, psd, n_samples=args.samples, seed=args.seed,
                        progress=False, method="superposition", **common)
    t_mc = time.perf_counter() - start
    n = args.samples
    live = exact.std > 1e-6 * exact.std.max()
    z = (mc.std - exact.std)[live] / exact.std[live] * np.sqrt(2 * (n - 1))
    print(f"  superposition Monte Carlo {n} samples: {t_mc:.1f} s; SD (MC - exact)/SE: "
          f"worst {np.abs(z).max():.2f}, mean {z.mean():+.2f}; "
          f"peak SD exact {exact.std_peak()} m, MC {mc.std.max(axis=0)} m")
    print(f"  mean DAF {mc.daf_mean()}, smooth DAF {mc.smooth_daf}, lift-off fraction "
          f"{mc.lift_off_fraction():.3f}")
    start = time.perf_counter()
    frac = mc.daf_fractiles(n_bootstrap=args.bootstrap, seed=0)
    print(f"  fractiles ({time.perf_counter() - start:.1f} s; 95 % bootstrap intervals):")
    for o, label in enumerate(frac.output_labels):
        cells = [f"{100 * p:g}%: {frac.value[i, o]:.4f} [{frac.low[i, o]:.4f}, "
                 f"{frac.high[i, o]:.4f}] fit {frac.fitted[i, o]:.4f}"
                 for i, p in enumerate(frac.probabilities)]
        print(f"    {label}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
