"""Monte Carlo by superposition reproduces the march sample by sample."""

import numpy as np
import pytest

from bvi_nb import bridges, montecarlo, roughness, simulate
from bvi_nb.vehicles import Oscillator, two_axle_truck

L = 20.0
VEHICLE = Oscillator(mass=1e4, damping=4e4, stiffness=1e7)


@pytest.fixture(scope="module")
def beam():
    return bridges.beam(L, 2.5e10, 1e4, 16, damping_ratio=0.02)


def both(bridge, vehicle, psd, **kwargs):
    options = dict(progress=False, n_terms=1024)
    options.update(kwargs)
    march = montecarlo.run(bridge, vehicle, psd, **options)
    superposed = montecarlo.run(bridge, vehicle, psd, method="superposition", **options)
    return march, superposed


def assert_same_samples(march, superposed):
    # rounding only (observed 6e-13 relative in the DAF, 5e-13 of the peak in the SD): the
    # basis is the FFT series evaluated term by term
    np.testing.assert_allclose(superposed.daf, march.daf, rtol=1e-9, atol=0)
    scale = np.abs(march.smooth).max()
    np.testing.assert_allclose(superposed.mean, march.mean, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(superposed.std, march.std, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(superposed.lift_off, march.lift_off, rtol=0,
                               atol=1.5 / march.t.size)  # one step at a zero crossing
    np.testing.assert_array_equal(superposed.smooth, march.smooth)


@pytest.mark.filterwarnings("ignore::bvi_nb.simulate.TensileContactWarning")
def test_superposition_reproduces_the_march(beam):
    march, superposed = both(beam, VEHICLE, roughness.honda("damaged"), n_samples=70,
                             seed=11, speed=15.0, n_modes=6, dx=0.1,
                             points=[(L / 2, 0.0), (0.2 * L, 0.0)])
    assert_same_samples(march, superposed)
    assert superposed.inputs["method"] == "superposition" and "method" not in march.inputs
    assert march.inputs["fingerprint"] != superposed.inputs["fingerprint"]


@pytest.mark.filterwarnings("ignore::bvi_nb.simulate.TensileContactWarning")
def test_superposition_reproduces_two_tracks_and_two_vehicles():
    beam = bridges.beam(25.0, 2.5e10, 1.0e4, 20, damping_ratio=0.02)
    fleet = [(two_axle_truck(roll=True), 0.0, 0.0), (VEHICLE, 0.0, -12.0)]
    march, superposed = both(beam, fleet, roughness.honda("damaged", f_max=1.5),
                             n_samples=5, seed=3, speed=20.0, n_modes=4,
                             coherence="isotropic", points=[(12.5, 0.0)])
    assert_same_samples(march, superposed)


@pytest.mark.filterwarnings("ignore::bvi_nb.simulate.TensileContactWarning")
def test_superposition_does_not_depend_on_the_number_of_samples(beam):
    options = dict(seed=2, speed=15.0, n_modes=4, dx=0.1, progress=False, n_terms=512,
                   method="superposition", psd=roughness.honda("good"))
    psd = options.pop("psd")
    few = montecarlo.run(beam, VEHICLE, psd, n_samples=3, **options)
    many = montecarlo.run(beam, VEHICLE, psd, n_samples=70, **options)
    np.testing.assert_array_equal(many.daf[:3], few.daf)


def test_superposition_refuses_unilateral_contact_and_checkpoints(beam, tmp_path):
    psd = roughness.honda("good")
    kw = dict(n_samples=2, seed=1, speed=15.0, progress=False, method="superposition")
    with pytest.raises(ValueError, match="needs contact='linear'"):
        montecarlo.run(beam, VEHICLE, psd, contact="unilateral", **kw)
    with pytest.raises(ValueError, match="pass neither executor nor checkpoint"):
        montecarlo.run(beam, VEHICLE, psd, checkpoint=tmp_path / "c.npz", **kw)
    with pytest.raises(ValueError, match="method must be 'march' or 'superposition'"):
        montecarlo.run(beam, VEHICLE, psd, **{**kw, "method": "pem"})


@pytest.mark.filterwarnings("ignore::bvi_nb.simulate.TensileContactWarning")
def test_any_range_of_samples_gives_the_same_samples(beam):
    from bvi_nb.montecarlo import superposition

    psd = roughness.honda("good")
    vehicle, kw, length, smooth = simulate.plan_crossing(
        beam, VEHICLE, psd, simulate.CrossingOptions(speed=15.0, n_modes=4))
    b = superposition.basis(beam, vehicle, psd, options=kw, smooth=smooth,
                            path_length=length, dx=0.1, n_terms=512)

    def run(first, count):
        parts = list(superposition.samples(b, seed=4, first=first, count=count, n_outputs=1))
        assert parts[0][0] == first
        return np.concatenate([d for _, d, _ in parts])

    np.testing.assert_array_equal(run(5, 70), run(0, 80)[5:75])


def test_superposition_reproduces_the_march_for_load_effects(beam):
    """Moment, shear and a reaction (with its inertia term), 6 modes under the static
    correction: the superposed samples are the march's (observed 2.2e-13 of the peak)."""
    from bvi_nb.outputs import Output

    outputs = [Output("moment", x=10.0), Output("shear", x=5.0),
               Output("reaction", support=0)]
    march, superposed = both(beam, VEHICLE, roughness.HondaPSD(a=2e-6, f_max=1.5),
                             speed=12.0, n_modes=6, outputs=outputs, n_samples=6, seed=2)
    assert march.inputs["outputs"] == superposed.inputs["outputs"]
    assert_same_samples(march, superposed)
