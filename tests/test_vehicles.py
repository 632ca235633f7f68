"""Vehicle models: matrices, statics (weight and moments), frequencies, presets, validation."""

import numpy as np
import pytest

from bvi_nb.vehicles import (
    GRAVITY,
    HS20_AXLE_LOADS,
    Axle,
    Oscillator,
    QuarterCar,
    RigidVehicle,
    hs20_truck,
    two_axle_truck,
)


def _moment_about_front(vehicle):
    """Moment of the weights about the front axle, nose-down positive [N m]."""
    front = max(a.offset for a in vehicle.axles)
    moment = vehicle.body_mass * GRAVITY * (front - 0.0)
    for a in vehicle.axles:
        moment += a.mass * GRAVITY * (front - a.offset)
    return moment


@pytest.mark.parametrize("vehicle", [two_axle_truck(), two_axle_truck(roll=True), hs20_truck(),
                                     hs20_truck(roll=True)])
def test_static_wheel_loads_balance_weight_and_moments(vehicle):
    loads = vehicle.static_wheel_loads
    weight = (vehicle.body_mass + sum(a.mass for a in vehicle.axles)) * GRAVITY
    assert loads.sum() == pytest.approx(weight, rel=1e-12)
    assert vehicle.weight == pytest.approx(weight, rel=1e-12)
    behind_front = -vehicle.wheel_offsets_from_front
    assert np.sum(loads * behind_front) == pytest.approx(_moment_about_front(vehicle), rel=1e-10)
    lateral = np.array([w.lateral for w in vehicle.wheels])
    assert abs(np.sum(loads * lateral)) < 1e-9 * weight  # symmetric: no rolling moment


def test_two_axle_statics_by_hand():
    truck = two_axle_truck()
    a, b = truck.axles[0].offset, -truck.axles[1].offset  # CoM to front / rear axle [m]
    body = truck.body_mass * GRAVITY
    front = body * b / (a + b) + truck.axles[0].mass * GRAVITY
    rear = body * a / (a + b) + truck.axles[1].mass * GRAVITY
    np.testing.assert_allclose(truck.static_wheel_loads, [front, rear], rtol=1e-12)


def test_hs20_preset_has_the_aashto_axle_loads_and_spacings():
    truck = hs20_truck()
    np.testing.assert_allclose(truck.static_wheel_loads, HS20_AXLE_LOADS, rtol=1e-10)
    np.testing.assert_allclose(truck.wheel_offsets_from_front, [0.0, -4.27, -8.54], atol=1e-12)
    rolled = hs20_truck(roll=True)
    np.testing.assert_allclose(rolled.static_wheel_loads.reshape(3, 2).sum(axis=1),
                               HS20_AXLE_LOADS, rtol=1e-10)
    assert {w.lateral for w in rolled.wheels} == {0.915, -0.915}


def test_quarter_car_matrices_and_frequencies():
    mb, ma, ks, cs, kt, ct = 1e4, 1e3, 4e5, 1e4, 3.5e6, 200.0
    car = QuarterCar(mb, ma, ks, cs, kt, ct)
    np.testing.assert_array_equal(car.mass_matrix, np.diag([mb, ma]))
    np.testing.assert_allclose(car.stiffness_matrix, [[ks, -ks], [-ks, ks + kt]])
    np.testing.assert_allclose(car.damping_matrix, [[cs, -cs], [-cs, cs + ct]])
    assert car.static_wheel_loads[0] == pytest.approx((mb + ma) * GRAVITY, rel=1e-12)
    # characteristic equation of the 2-DOF system: det(K - w^2 M) = 0
    p = np.polynomial.Polynomial([ks * kt, -(ks * (mb + ma) + kt * mb), mb * ma])
    expected = np.sqrt(np.sort(p.roots().real)) / (2 * np.pi)
    np.testing.assert_allclose(car.natural_frequencies_hz, expected, rtol=1e-10)


def test_oscillator_frequency_interface():
    osc = Oscillator(1e4, 4e4, 1e8)
    np.testing.assert_allclose(osc.natural_frequencies_hz, [osc.frequency_hz])


def test_rigid_vehicle_matrices_are_symmetric_and_roll_decouples():
    truck = two_axle_truck(roll=True)
    for matrix in (truck.stiffness_matrix, truck.damping_matrix):
        np.testing.assert_allclose(matrix, matrix.T, atol=1e-9 * np.abs(matrix).max())
    k = truck.stiffness_matrix
    roll = [i for i, label in enumerate(truck.dof_labels) if "roll" in label]
    bounce = [i for i, label in enumerate(truck.dof_labels) if "roll" not in label]
    assert np.all(k[np.ix_(roll, bounce)] == 0)  # symmetric vehicle: roll uncoupled
    plain = two_axle_truck()
    np.testing.assert_allclose(k[np.ix_(bounce, bounce)], plain.stiffness_matrix, rtol=1e-12)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: QuarterCar(-1.0, 1e3, 4e5, 1e4, 3.5e6), "body_mass"),
        (lambda: QuarterCar(1e4, 1e3, 4e5, -1.0, 3.5e6), "suspension_damping"),
        (lambda: QuarterCar(1e4, 1e3, 4e5, 1e4, 0.0), "tyre_stiffness"),
        (lambda: Axle(np.nan, 700, 4e5, 1e4, 1.75e6), "offset"),
        (lambda: Axle(0.0, 700, 4e5, 1e4, 1.75e6, track=-1.0), "track"),
        (lambda: Axle(0.0, 700, 4e5, 1e4, 1.75e6, roll_inertia=10.0), "roll_inertia needs"),
        (lambda: RigidVehicle(1e4, 1e5, ()), "axles"),
        (lambda: RigidVehicle(1e4, 1e5, (Axle(1.0, 700, 4e5, 1e4, 1.75e6),)), "moments"),
        (lambda: RigidVehicle(1e4, 1e5, (Axle(1.0, 700, 4e5, 1e4, 1.75e6),
                                         Axle(2.0, 700, 4e5, 1e4, 1.75e6))), "no static load"),
        (lambda: RigidVehicle(1e4, 1e5, (Axle(1.0, 700, 4e5, 1e4, 1.75e6),
                                         Axle(-2.0, 700, 4e5, 1e4, 1.75e6)),
                              roll_inertia=1e4), "track on every axle"),
        (lambda: hs20_truck(damping_ratio=1.5), "damping_ratio"),
    ],
)
def test_vehicle_validation(make, match):
    with pytest.raises(ValueError, match=match):
        make()
