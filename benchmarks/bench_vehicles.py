"""Vehicles on the paper's bridge: DAF means and lift-off fractions, and the cost per sample.

Cases (``--samples`` roughness samples each, modal model with ``--modes`` modes, the
paper's speed, lane and output nodes 10/38/59):

* Vehicle I on the damaged pavement, linear contact and with lift-off (``unilateral``);
* a moving mass of Vehicle I's mass on the damaged pavement (it cannot lift off: the
  fraction is that of samples with a tensile contact force);
* the HS20-44 truck (:func:`bvi_nb.vehicles.hs20_truck`, with roll, left/right tracks with
  the isotropic coherence) on both pavements, linear and unilateral.

Then the cost of one batched march of the same samples for Vehicle II and for the HS20
truck (wall clock / samples, ``time.perf_counter``), and with ``--case dt`` the time-step
sensitivity of the bouncing Vehicle I (unilateral, 50 damaged samples, default step and
1/2, 1/4, 1/8 of it). Run one case at a time with ``--case NAME`` to keep each command
short, or all (without ``dt``)::

    OMP_NUM_THREADS=1 python benchmarks/bench_vehicles.py [--samples 200] [--modes 40]
"""

from __future__ import annotations

import argparse
import time
import warnings

from bvi_nb import montecarlo, paper, roughness
from bvi_nb.simulate import TensileContactWarning, crossing, default_dt
from bvi_nb.vehicles import MovingMass, hs20_truck

CASES = {
    "I damaged linear": (lambda: paper.VEHICLE_I, "damaged", "linear", None),
    "I damaged unilateral": (lambda: paper.VEHICLE_I, "damaged", "unilateral", None),
    "mass damaged": (lambda: MovingMass(paper.VEHICLE_I.mass), "damaged", "linear", None),
    "HS20 normal linear": (lambda: hs20_truck(roll=True), "normal", "linear", "isotropic"),
    "HS20 normal unilateral": (lambda: hs20_truck(roll=True), "normal", "unilateral",
                               "isotropic"),
    "HS20 damaged linear": (lambda: hs20_truck(roll=True), "damaged", "linear", "isotropic"),
    "HS20 damaged unilateral": (lambda: hs20_truck(roll=True), "damaged", "unilateral",
                                "isotropic"),
}


def run_case(name: str, bridge, n_samples: int, n_modes: int) -> dict:
    make, pavement, contact, coherence = CASES[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TensileContactWarning)
        res = montecarlo.run(bridge, make(), paper.pavement(pavement), n_samples=n_samples,
                             seed=paper.SEED, speed=paper.SPEED, lane_y=paper.LANE_Y,
                             nodes=paper.OUTPUT_NODES, n_modes=n_modes, progress=False,
                             contact=contact, coherence=coherence)
    return {"case": name, "daf": res.daf_mean(), "lift": res.lift_off_fraction(),
            "time_off": float(res.lift_off.max(axis=1).mean())}


def cost(bridge, n_samples: int, n_modes: int) -> dict:
    psd = paper.pavement("damaged")
    out = {}
    for name, vehicle in (("Vehicle II", paper.VEHICLE_II), ("HS20 (roll)", hs20_truck(roll=True)),
                          ("HS20 (planar)", hs20_truck())):
        dt = default_dt(bridge, vehicle, speed=paper.SPEED, lane_y=paper.LANE_Y, f_road=psd.f_max)
        length = bridge.length + 9.0
        profiles = roughness.sample(psd, length=length, dx=0.05, n_samples=n_samples,
                                    seed=paper.SEED)
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TensileContactWarning)
            res = crossing(bridge, vehicle, speed=paper.SPEED, lane_y=paper.LANE_Y,
                           profile=profiles, dt=dt, n_modes=n_modes, nodes=paper.OUTPUT_NODES)
        wall = time.perf_counter() - start
        out[name] = (wall / n_samples, res.t.size, dt)
    return out


def dt_sensitivity(bridge, n_modes: int, n_samples: int = 50) -> None:
    psd = paper.pavement("damaged")
    profiles = roughness.sample(psd, length=bridge.length, dx=0.05, n_samples=n_samples,
                                seed=paper.SEED)
    dt0 = default_dt(bridge, paper.VEHICLE_I, speed=paper.SPEED, lane_y=paper.LANE_Y,
                     f_road=psd.f_max)
    for factor in (1, 2, 4, 8):
        res = crossing(bridge, paper.VEHICLE_I, speed=paper.SPEED, lane_y=paper.LANE_Y,
                       profile=profiles, dt=dt0 / factor, n_modes=n_modes,
                       nodes=paper.OUTPUT_NODES, contact="unilateral")
        daf = " ".join(f"{d:.3f}" for d in res.daf().mean(axis=0))
        print(f"dt/{factor} = {dt0 / factor:.3g} s: mean DAF (10/38/59) {daf}   mean time off "
              f"{res.lift_off.mean():.3f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--modes", type=int, default=40)
    parser.add_argument("--case", choices=list(CASES) + ["cost", "dt"], default=None)
    args = parser.parse_args()
    bridge = paper.bridge()
    names = list(CASES) if args.case is None else [args.case] if args.case in CASES else []
    for name in names:
        row = run_case(name, bridge, args.samples, args.modes)
        daf = " ".join(f"{d:.3f}" for d in row["daf"])
        print(f"{name:24s} mean DAF (10/38/59) {daf}   samples with lift-off "
              f"{row['lift']:.3f}   mean time off (worst wheel) {row['time_off']:.4f}",
              flush=True)
    if args.case == "dt":
        dt_sensitivity(bridge, args.modes)
    if args.case in (None, "cost"):
        for name, (per_sample, nt, dt) in cost(bridge, args.samples, args.modes).items():
            print(f"{name:14s} {1e3 * per_sample:.2f} ms per sample (nt = {nt}, dt = {dt:.3g} s, "
                  f"{args.samples} samples in one batch)", flush=True)


if __name__ == "__main__":
    main()
