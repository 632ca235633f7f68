"""The memory a crossing is checked against (``timestep.crossing_bytes``, which
``crossing``, ``montecarlo.run`` and ``bvi-nb run --dry-run`` use) is what numpy allocates."""

import tracemalloc

import pytest

from bvi_nb import bridges, roughness, vehicles
from bvi_nb.outputs import Output
from bvi_nb.simulate import crossing, path_length
from bvi_nb.simulate.timestep import crossing_bytes


@pytest.mark.parametrize("n_samples", [40, 200])  # one thread; two threads, joined
def test_the_crossing_memory_estimate_bounds_its_allocation_peak(n_samples):
    beam = bridges.beam(EI=1.5e11, mass_per_length=1.5e4, n_elements=(6, 8, 6),
                        spans=(30.0, 40.0, 30.0), damping_ratio=0.02)
    truck = vehicles.hs20_truck()
    outputs = [Output("displacement", x=50.0), Output("moment", x=50.0),
               Output("moment", x=30.0)]
    length = path_length(beam, truck) + 1.0
    road = roughness.sample(roughness.iso8608("C"), length=length, dx=0.05,
                            n_samples=n_samples, seed=1)
    run = dict(profile=road, speed=20.0, outputs=outputs, n_modes=12, contact="unilateral")
    crossing(beam, truck, **run)  # imports and caches first
    tracemalloc.start()
    res = crossing(beam, truck, **run)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    counted = crossing_bytes(res.t.size, n_samples, res.tyre_force.shape[2], 12, len(outputs),
                             n_vehicle_dofs=truck.n_dof)
    # observed 1.39 (40 samples, 124 of 89 MiB) and 0.99 (200 samples, 591 of 597 MiB)
    assert 0.95 < counted / peak < 1.6
