"""Drive-by monitoring: the contact-point response, the closed-form vehicle response of a
light sprung mass on a one-mode beam (Yang, Lin & Yau 2004), identification of f1 and of a
uniform stiffness loss, and the two-vehicle residual."""

import numpy as np
import pytest

from bvi_nb import bridges, driveby, roughness, simulate, vehicles

L, EI, MB = 25.0, 2.87e9, 2303.0  # f1 = 2.806 Hz


def beam(length=L, rigidity=EI, n_elements=20):
    return bridges.beam(length, EI=rigidity, mass_per_length=MB, n_elements=n_elements,
                        damping_ratio=0.0)


def oscillator(f_hz=1.0, zeta=0.0, mass=1220.0):
    k = mass * (2 * np.pi * f_hz) ** 2
    return vehicles.Oscillator(mass, 2 * zeta * np.sqrt(k * mass), k)


@pytest.mark.parametrize("veh, dt, tol", [
    (oscillator(3.0), 1e-3, 2e-11),                       # observed 5.0e-12: exact form
    (oscillator(3.0, zeta=0.1), 1e-3, 5e-7),              # observed 1.7e-7, O(dt^2)
    (vehicles.QuarterCar(400., 50., 2e4, 1.5e3, 2e5, 100.), 1e-3, 1.2e-7),  # observed 3.9e-8
])
def test_contact_point_response_is_the_deck_under_the_wheel_on_a_smooth_deck(veh, dt, tol):
    c = simulate.crossing(beam(30.0, 2.5e10), veh, speed=10.0, dt=dt, n_modes=None)
    deck = c.wheel_deck_displacement[:, :, 0]
    err = np.abs(c.contact_point_response().values - deck).max() / np.abs(deck).max()
    assert err < tol


def test_damped_form_converges_at_second_order():
    errs = []
    for dt in (1e-3, 5e-4):
        c = simulate.crossing(beam(30.0, 2.5e10), oscillator(3.0, zeta=0.1), speed=10.0, dt=dt)
        deck = c.wheel_deck_displacement[:, :, 0]
        errs.append(np.abs(c.contact_point_response().values - deck).max())
    assert 3.0 < errs[0] / errs[1] < 5.0  # observed 4.0: the trapezoidal rule's dt^2


def test_contact_point_response_on_a_rough_deck_is_deck_plus_profile():
    veh = oscillator(1.5)
    profile = roughness.sample(roughness.iso8608("C"), length=40.0, dx=0.05, n_samples=3,
                               seed=4)
    c = simulate.crossing(beam(), veh, speed=15.0, profile=profile, n_modes=5)
    surface = c.wheel_deck_displacement[:, :, 0] + c.wheel_road[:, :, 0]
    err = np.abs(c.contact_point_response().values - surface).max() / np.abs(surface).max()
    assert err < 1e-9  # observed ~1e-12 (the undamped form is exact)
    # the undamped formula on a damped vehicle misses the damper's share
    damped = simulate.crossing(beam(), oscillator(1.5, zeta=0.2), speed=15.0, profile=profile,
                               n_modes=5)
    surface = damped.wheel_deck_displacement[:, :, 0] + damped.wheel_road[:, :, 0]
    wrong = damped.contact_point_response(form="undamped").values
    right = damped.contact_point_response().values
    assert np.abs(right - surface).max() < 0.1 * np.abs(wrong - surface).max()


def _light_mass_closed_form(t, mass, stiffness, speed):
    """Vehicle displacement and acceleration of a sprung mass on the first mode of a simply
    supported beam, the vehicle's inertia on the beam neglected (Yang, Lin & Yau 2004).

    Beam: q'' + w_b^2 q = -(2 m g / (m_b L)) sin(W t), W = pi v / L, from rest:
    q = A (sin W t - S sin w_b t), A = -2 m g / (m_b L w_b^2 (1 - S^2)), S = W / w_b.
    Contact: u_c = q sin W t = A [(1 - cos 2Wt)/2 - S/2 (cos(w_b - W)t - cos(w_b + W)t)].
    Vehicle: u'' + w_v^2 u = w_v^2 u_c from rest, each cosine C cos(w t) giving
    C w_v^2 / (w_v^2 - w^2) (cos w t - cos w_v t)."""
    wb = np.pi ** 2 / L ** 2 * np.sqrt(EI / MB)
    wv, om = np.sqrt(stiffness / mass), np.pi * speed / L
    s = om / wb
    a = -2 * mass * 9.81 / (MB * L * wb ** 2 * (1 - s ** 2))
    u, acc = np.zeros_like(t), np.zeros_like(t)
    for c, w in ((a / 2, 0.0), (-a / 2, 2 * om), (-a * s / 2, wb - om), (a * s / 2, wb + om)):
        g = c * wv ** 2 / (wv ** 2 - w ** 2)
        u += g * (np.cos(w * t) - np.cos(wv * t))
        acc += g * (wv ** 2 * np.cos(wv * t) - w ** 2 * np.cos(w * t))
    return u, acc, (wb - om) / (2 * np.pi), wv / (2 * np.pi)


def test_light_sprung_mass_matches_the_closed_form_and_its_spectral_peaks():
    mass, stiffness, speed = 0.0122, 5.0, 10.0  # 3.22 Hz; 2e-7 of the beam's mass
    c = simulate.crossing(beam(), vehicles.Oscillator(mass, 0.0, stiffness), speed=speed,
                          n_modes=1, dt=2.5e-4)
    u, acc, f_shifted, f_vehicle = _light_mass_closed_form(c.t, mass, stiffness, speed)
    ours = c.vehicle_response(0)
    err = np.abs(ours.values[0] - acc).max() / np.abs(acc).max()
    assert err < 2e-4  # observed 6.0e-5 (2.3e-4 at 10x the mass, 3.2e-4 at 2 dt)
    theirs = simulate.VehicleSignal(c.t, ours.x, acc[None], ours.sampling_rate, "a", "m/s^2")
    spec_ours, spec_theirs = driveby.spectrum(ours), driveby.spectrum(theirs)
    bin_hz = spec_ours.f[1] - spec_ours.f[0]
    for band, expected in (((1.5, 2.7), f_shifted), ((3.1, 4.0), f_vehicle)):
        peak = driveby.identify_frequency(spec_ours, band).mean
        assert abs(peak - driveby.identify_frequency(spec_theirs, band).mean) < 0.1 * bin_hz
        assert abs(peak - expected) < spec_ours.resolution_hz  # observed 0.007 and 0.2 Hz


@pytest.mark.parametrize("speed", [2.0, 5.0])
def test_smooth_passes_identify_f1_and_a_uniform_loss_by_sqrt_factor(speed):
    veh = oscillator(1.0)
    healthy, damaged = beam(), beam().with_damage((0.0, L), 0.9)
    f1 = healthy.frequencies(1)[0]
    found = {}
    for name, bridge in (("healthy", healthy), ("damaged", damaged)):
        c = simulate.crossing(bridge, veh, speed=speed, n_modes=5)
        spec = driveby.spectrum(c.contact_point_response())
        found[name] = driveby.identify_frequency(spec, (2.0, 4.0))
    assert abs(found["healthy"].mean - f1) < found["healthy"].resolution_hz  # off 0.003 Hz
    ratio = found["damaged"].mean / found["healthy"].mean
    assert abs(ratio - np.sqrt(0.9)) < 1e-3  # observed 3e-4 (2 m/s), 7e-5 (5 m/s)


def _profile_flat_over(gap):
    """A class-C road that is level over its first ``gap`` m, rising smoothly over 1 m."""
    p = roughness.sample(roughness.iso8608("C"), length=40.0, dx=0.05, n_samples=2, seed=3)
    s = np.clip((p.x - gap) / 1.0, 0.0, 1.0)
    w, dw = s ** 2 * (3 - 2 * s), 6 * s * (1 - s) / 1.0
    return roughness.Profiles(x=p.x, elevation=p.elevation * w,
                              slope=p.slope * w + p.elevation * dw, f_max=p.f_max)


@pytest.mark.parametrize("rigidity, dt", [(1e12, 1e-3), (1e13, 2.5e-4), (1e14, 1e-4)])
def test_two_vehicle_residual_removes_the_road(rigidity, dt):
    """Two identical vehicles 5 m apart: the residual of their accelerations is only the
    bridge's part, so it vanishes as 1/EI on a stiffer and stiffer deck (observed 9.4e-5,
    9.4e-6, 9.4e-7 of the signal); the residual of their undamped contact-point responses is
    the difference of the deck under them, to round-off (the road cancels whatever the deck)."""
    veh, gap, speed = oscillator(1.5), 5.0, 10.0
    convoy = [vehicles.Placement(veh, entry_x=0.0), vehicles.Placement(veh, entry_x=-gap)]
    c = simulate.crossing(beam(20.0, rigidity, 10), convoy, speed=speed,
                          profile=_profile_flat_over(gap), n_modes=1, dt=dt, approach=5.0)
    road_only = c.vehicle_response(0).values
    res = driveby.residual(c.vehicle_response(0), c.vehicle_response(1))
    assert np.abs(res.values).max() / np.abs(road_only).max() < 3e-4 * (1e12 / rigidity)
    lag = int(round(gap / speed / c.dt))
    deck = c.wheel_deck_displacement
    cp = driveby.residual(c.contact_point_response(0), c.contact_point_response(1))
    surface = np.abs(c.contact_point_response(0).values).max()
    err = np.abs(cp.values - (deck[:, lag:, 1] - deck[:, :-lag, 0])).max() / surface
    # observed 5.6e-11, 7.2e-10, 4.7e-9 of the surface: round-off of u + u''/omega^2
    assert err < 1.5e-8


def test_residual_refuses_a_spacing_off_the_time_grid():
    veh = oscillator(1.5)
    convoy = [vehicles.Placement(veh, entry_x=0.0), vehicles.Placement(veh, entry_x=-5.0037)]
    c = simulate.crossing(beam(), convoy, speed=10.0, n_modes=1, dt=1e-3)
    with pytest.raises(ValueError, match="whole number of time steps"):
        driveby.residual(c.vehicle_response(0), c.vehicle_response(1))


def test_sensor_noise_and_rate():
    c = simulate.crossing(beam(), oscillator(1.5), speed=10.0, n_modes=3, dt=1e-3)
    clean = c.vehicle_response(0)
    noisy = c.vehicle_response(0, snr_db=20.0, seed=1)
    ratio = np.sqrt(np.mean((noisy.values - clean.values) ** 2) / np.mean(clean.values ** 2))
    assert abs(ratio - 0.1) < 0.01  # 20 dB: noise rms a tenth of the signal's (observed 0.100)
    assert np.array_equal(noisy.values, c.vehicle_response(0, snr_db=20.0, seed=1).values)
    slow = c.vehicle_response(0, sampling_rate=100.0)
    assert slow.sampling_rate == 100.0 and slow.t[1] == pytest.approx(0.01)
    # below the sensor's 40 Hz filter the signal is the same (a 1.5 Hz vehicle, 2.8 Hz deck)
    back = np.interp(clean.t, slow.t, slow.values[0])
    inner = slice(200, -200)
    assert np.abs(back[inner] - clean.values[0, inner]).max() < 0.02 * np.abs(clean.values).max()
    with pytest.raises(ValueError, match="seed must be given"):
        c.vehicle_response(0, snr_db=20.0)
    with pytest.raises(ValueError, match="sampling_rate must be <="):
        c.vehicle_response(0, sampling_rate=5000.0)


def test_bad_inputs_are_named():
    c = simulate.crossing(beam(), vehicles.MovingForce(1e4), speed=10.0, n_modes=1)
    with pytest.raises(ValueError, match="one tyre"):
        c.contact_point_response(0)
    c = simulate.crossing(beam(), oscillator(1.5), speed=10.0, n_modes=1)
    with pytest.raises(ValueError, match="vehicle must be an index"):
        c.contact_point_response(2)
    with pytest.raises(ValueError, match="form must be one of"):
        c.contact_point_response(0, form="exact")
    with pytest.raises(ValueError, match="form='quarter_car' needs a QuarterCar"):
        c.contact_point_response(0, form="quarter_car")
    with pytest.raises(ValueError, match="resolution_hz"):
        driveby.spectrum(c.vehicle_response(0), resolution_hz=0.01)
    with pytest.raises(ValueError, match="band must be"):
        driveby.identify_frequency(driveby.spectrum(c.vehicle_response(0)), (3.0, 3.01))


def test_campaign_is_seeded_per_pass_and_detects_a_loss():
    veh, band = oscillator(1.0), (2.0, 4.0)
    psd = roughness.iso8608("A")
    h = driveby.campaign(beam(), veh, speeds=(2.0, 6.0), n_passes=6, band=band, psd=psd,
                         seed=1, n_modes=3)
    first = driveby.campaign(beam(), veh, speeds=(2.0, 6.0), n_passes=3, band=band, psd=psd,
                             seed=1, n_modes=3)
    # the roughness of pass k is sample k whatever the number of passes; the speeds are
    # drawn in one stream, so the first three agree
    assert np.array_equal(first.speeds, h.speeds[:3])
    assert np.array_equal(first.frequency.per_pass, h.frequency.per_pass[:3])
    # batched like Monte Carlo: the passes in chunks on a pool of processes, bitwise
    pooled = driveby.campaign(beam(), veh, speeds=(2.0, 6.0), n_passes=6, band=band,
                              psd=psd, seed=1, n_modes=3, executor="processes",
                              chunk_size=4)
    assert np.array_equal(pooled.frequency.per_pass, h.frequency.per_pass)
    assert pooled.frequency.resolution_hz == h.frequency.resolution_hz
    with pytest.raises(ValueError, match="chunk_size"):
        driveby.campaign(beam(), veh, speeds=(2.0, 6.0), n_passes=6, band=band, chunk_size=0)
    smooth = driveby.campaign(beam(), veh, speeds=(2.0, 6.0), n_passes=4, band=band, seed=1,
                              n_modes=3)
    assert smooth.frequency.sd < 0.01  # observed 0.002 Hz: no road, no scatter
    # the campaign's resolution is its shortest (fastest) pass's: 1/T of its record
    fastest = simulate.crossing(beam(), veh, speed=float(smooth.speeds.max()), n_modes=3)
    assert smooth.frequency.resolution_hz == driveby.spectrum(
        fastest.contact_point_response(0)).resolution_hz
    damaged = driveby.campaign(beam().with_damage((0.0, L), 0.8), veh, speeds=(2.0, 6.0),
                               n_passes=4, band=band, seed=1, n_modes=3)
    p = driveby.detection_probability(smooth.frequency, damaged.frequency, n_passes=1)
    assert p > 0.999  # a 20 % loss shifts f1 by 0.30 Hz against 0.002 Hz of scatter
    assert driveby.detection_probability(smooth.frequency, smooth.frequency,
                                         n_passes=4) == pytest.approx(0.05, abs=1e-12)


def test_the_residual_reads_f1_through_a_rough_road_where_one_vehicle_cannot():
    """Class C, 3 m/s, 8 passes: one vehicle's contact-point spectrum peaks anywhere in
    2-4 Hz (observed 2.01-2.89 Hz), the two-vehicle residual at f1 on every pass (observed
    2.796-2.836 Hz against 2.806 Hz, resolution 0.12 Hz)."""
    veh, speed, psd = oscillator(1.0), 3.0, roughness.iso8608("C")
    bridge = beam()
    fleet, dt, approach = driveby.pair_grid(bridge, veh, speed=speed, spacing=5.0,
                                            approach=0.0, f_road=psd.f_max)
    length = simulate.path_length(bridge, fleet, approach=approach, speed=speed) + 1.0
    profile = roughness.sample(psd, length=length, dx=0.05, n_samples=8, seed=2)
    c = simulate.crossing(bridge, fleet, speed=speed, profile=profile, dt=dt, n_modes=5,
                          approach=approach)
    one = driveby.identify_frequency(driveby.spectrum(c.contact_point_response(0)), (2, 4))
    pair = driveby.residual(c.contact_point_response(0), c.contact_point_response(1))
    spec = driveby.spectrum(pair)
    two = driveby.identify_frequency(spec, (2, 4))
    f1 = bridge.frequencies(1)[0]
    assert np.all(np.abs(two.per_pass - f1) < spec.resolution_hz)
    assert one.sd > 5 * two.sd  # observed 0.30 Hz against 0.012 Hz
