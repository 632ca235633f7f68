"""The road goes on after the bridge: a wheel that has left the deck is still excited."""

import numpy as np
import pytest

from bvi_nb import bridges, roughness, simulate
from bvi_nb.vehicles import two_axle_truck

L, WAVELENGTH, AMPLITUDE = 20.0, 2.0, 0.005


def _sine(length: float) -> roughness.Profiles:
    x = np.linspace(0.0, length, int(round(length / 0.01)) + 1)
    k = 2 * np.pi / WAVELENGTH
    return roughness.Profiles(x, AMPLITUDE * np.sin(k * x)[None],
                              AMPLITUDE * k * np.cos(k * x)[None], f_max=1 / WAVELENGTH)


def test_the_front_axle_keeps_its_excitation_after_it_leaves_the_deck():
    # a near-rigid deck: the tyre forces are the road's alone; the front axle leaves the
    # deck 5.5 m before the march ends (when the rear axle leaves)
    deck = bridges.beam(L, 1e12, 1e4, 10)  # f1 = 39 Hz, far above the truck's modes
    truck = two_axle_truck()
    length = simulate.path_length(deck, truck)
    assert length == pytest.approx(L + 2 * 5.5)  # the rear's approach offset and the exit
    res = simulate.crossing(deck, truck, speed=10.0, profile=_sine(length), n_modes=4,
                            dt=2e-4)
    front = res.tyre_force[0, :, 0] - res.static_wheel_load[0]
    on, off = res.wheel_position[:, 0] <= L, res.wheel_position[:, 0] > L
    steady = on & (res.t > 1.0)  # after the start-up transient
    # observed: SD off / on the deck 0.91 (the same forced response; the body modes' start-up
    # transient has not quite died out on the deck); a level exit road would leave the
    # front tyre with a free decay only
    continued = np.std(front[off]) / np.std(front[steady])
    assert 0.8 < continued < 1.1
    # the old behaviour, written out: a level road from where the front wheel leaves
    road = _sine(length)
    exit_x = L + 5.5  # road coordinate of the deck's far end for the front wheel
    level = np.where(road.x > exit_x, np.interp(exit_x, road.x, road.elevation[0]),
                     road.elevation[0])
    flat = roughness.Profiles(road.x, level[None], np.where(road.x > exit_x, 0.0,
                              road.slope[0])[None], f_max=road.f_max)
    res_flat = simulate.crossing(deck, truck, speed=10.0, profile=flat, n_modes=4, dt=2e-4)
    front_flat = res_flat.tyre_force[0, :, 0] - res_flat.static_wheel_load[0]
    levelled = np.std(front_flat[off]) / np.std(front_flat[steady])
    # observed 0.71 against 0.91: the front tyre, left with a free decay, loses a fifth of
    # its excitation over the last 5.5 m
    assert levelled < 0.85 * continued
    with pytest.raises(ValueError, match="shorter than the path"):
        simulate.crossing(deck, truck, speed=10.0, profile=_sine(L + 5.5), n_modes=4)
