"""The governing HS20 rear spacing against hand results.

On a simply supported span every influence line of a moment or a reaction is a triangle or
a straight line, so the shortest rear spacing (4.27 m) governs, and the extremes have the
classic closed forms written below. A longer spacing governs a two-span continuous beam's
hogging moment over the interior support, whose influence line is written here from the
three-moment equation (the bridges builder makes simple spans only).
"""

import numpy as np
import pytest

from bvi_nb.bridges import BeamSection, beam, slab_girder
from bvi_nb.governing import (
    DEFAULT_SPACINGS,
    governing_rear_spacing,
    governing_rear_spacing_of_line,
    train_extreme,
)
from bvi_nb.outputs import Output
from bvi_nb.simulate import influence_line

P1, P2, P3 = 35.6e3, 142.3e3, 142.3e3  # HS20-44 axle loads, front to rear [N]
W = P1 + P2 + P3
S = 4.27  # front and minimum rear spacing [m]
#: The resultant lies behind the middle axle by E [m] (moments about the front axle).
E = (P2 * S + P3 * 2 * S) / W - S


def _beam(length, n_elements=40):
    return beam(length, 1e10, 1e4, n_elements)


@pytest.mark.parametrize("length", [10.0, 20.0, 40.0])
def test_simple_span_midspan_moment_governed_by_the_minimum_spacing(length):
    """Midspan moment: the middle axle at midspan, the others 4.27 m either side on the
    triangle ``min(x, L - x) / 2``: ``M = W L / 4 - (P1 + P3) 4.27 / 2`` (for 60 ft in kip:
    72 * 60 / 4 - 40 * 7 = 800 kip ft, the textbook value). Observed relative error 2e-12
    (the FE solution's round-off); tolerance 1e-9."""
    result = governing_rear_spacing(_beam(length), Output("moment", x=length / 2))
    assert result.spacing == 4.27
    assert result.value == pytest.approx(W * length / 4 - (P1 + P3) * S / 2, rel=1e-9)
    longest = governing_rear_spacing(_beam(length), Output("moment", x=length / 2),
                                     spacings=[9.14])
    assert longest.value < result.value - 0.01 * abs(result.value)  # strictly worse


def test_absolute_maximum_moment_by_the_position_rule():
    """The classic rule: the absolute maximum moment lies under the middle axle when the
    midspan bisects the distance ``e`` between it and the resultant, ``M = W (L - e)^2 /
    (4 L) - P1 4.27``. For the truck driving towards +x the resultant trails the middle
    axle, so the section is at ``L/2 + e/2``; the span ``L = 20 e`` puts it on node 21 of
    40. Driving either way, its mirror section ``L/2 - e/2`` reaches the same value (driving
    towards +x only, 1.2 % less). Observed relative errors 3e-12; tolerance 1e-9."""
    length = 20 * E
    bridge = _beam(length)
    section = length / 2 + E / 2
    assert bridge.x_nodes[21] == pytest.approx(section, abs=1e-12)
    rule = W * (length - E) ** 2 / (4 * length) - P1 * S
    result = governing_rear_spacing(bridge, Output("moment", x=section))
    assert result.spacing == 4.27
    assert result.value == pytest.approx(rule, rel=1e-9)
    midspan = governing_rear_spacing(bridge, Output("moment", x=length / 2)).value
    assert rule > midspan
    mirror = Output("moment", x=float(bridge.x_nodes[19]))
    assert governing_rear_spacing(bridge, mirror).value < rule * (1 - 1e-4)
    assert governing_rear_spacing(bridge, mirror, both_directions=True).value == (
        pytest.approx(rule, rel=1e-9))


def test_simple_span_reactions_and_the_deck_ends():
    """Left reaction: the rear axle on the support, the others on the span, ``R = W -
    (P2 4.27 + P1 8.54) / L``. Right reaction, the truck driving towards it: the middle
    axle on the support and the front axle already off the deck, ``R = P2 + P3 (1 - 4.27 /
    L)`` (more than with the front axle still on). Observed 6e-13; tolerance 1e-9."""
    length = 20.0
    left = governing_rear_spacing(_beam(length), Output("reaction", support=0))
    right = governing_rear_spacing(_beam(length), Output("reaction", support=1))
    assert left == (4.27, pytest.approx(W - (P2 * S + P1 * 2 * S) / length, rel=1e-9))
    assert right == (4.27, pytest.approx(P2 + P3 * (1 - S / length), rel=1e-9))


def test_a_span_too_short_for_the_rear_axle_ties_and_returns_the_minimum():
    """On 8 m only one heavy axle fits: ``M = P2 L / 4`` whatever the spacing; the tie
    returns 4.27 m."""
    bridge = _beam(8.0, 16)
    result = governing_rear_spacing(bridge, Output("moment", x=4.0))
    assert result == (4.27, pytest.approx(P2 * 8.0 / 4, rel=1e-9))
    assert governing_rear_spacing(bridge, Output("moment", x=4.0), spacings=[9.14]).value == (
        pytest.approx(result.value, rel=1e-12))


def _two_span_support_moment(x, span):
    """Influence line of the interior support moment of two equal continuous spans [m per
    unit load, N m per N], by the three-moment equation: a unit load at ``a`` from the end
    support gives ``M_B = -a (L^2 - a^2) / (4 L^2)``, symmetric about the pier."""
    a = np.where(x <= span, x, 2 * span - x)
    return -a * (span**2 - a**2) / (4 * span**2)


@pytest.mark.parametrize("span", [8.0, 10.0])
def test_hogging_over_a_pier_governed_by_a_longer_spacing(span):
    """Two spans: the hogging extreme is stationary in the spacing only with the rear axle
    at the peak of span 1, ``a = L / sqrt(3)``, and in the position with
    ``P2 M_B'(middle) + P1 M_B'(front) = 0`` in span 2: with ``u`` the middle axle's
    distance from the far support, ``-3 (P1 + P2) u^2 + 6 (4.27) P1 u + (P1 + P2) L^2 -
    3 P1 4.27^2 = 0``, and the spacing is ``2 L - u - L / sqrt(3)`` (6.24 m for 8 m spans,
    7.86 m for 10 m; a continuous optimiser from many starts finds the same). Observed:
    spacing within 0.0045 m (the 0.01 m grid), value within 4e-7 (the 2L/4000 sampling);
    tolerances 0.01 m and 2e-6."""
    x = np.linspace(0.0, 2 * span, 4001)
    line = _two_span_support_moment(x, span)
    roots = np.roots([-3 * (P1 + P2), 6 * S * P1, (P1 + P2) * span**2 - 3 * P1 * S**2])
    (u,) = roots[(roots > S) & (roots < span)]
    peak = span / np.sqrt(3)
    spacing = 2 * span - u - peak
    value = (P3 * _two_span_support_moment(peak, span)
             + P2 * _two_span_support_moment(2 * span - u, span)
             + P1 * _two_span_support_moment(2 * span - u + S, span))
    result = governing_rear_spacing_of_line(x, line)
    assert result.spacing == pytest.approx(spacing, abs=0.01)
    assert result.value == pytest.approx(value, rel=2e-6)
    assert result.value < 0  # hogging
    shortest = governing_rear_spacing_of_line(x, line, spacings=[4.27])
    assert shortest.value > result.value * 0.95  # >= 5 % less hogging (observed 7.6, 15 %)
    assert governing_rear_spacing_of_line(x, line, sign=1).value == 0.0  # nothing sags


def test_hogging_over_long_spans_is_governed_by_the_longest_spacing():
    """For 15 m spans the stationary spacing (12.0 m) lies beyond AASHTO's 9.14 m, so the
    longest spacing governs."""
    x = np.linspace(0.0, 30.0, 4001)
    result = governing_rear_spacing_of_line(x, _two_span_support_moment(x, 15.0))
    assert result.spacing == 9.14


def test_train_extreme_is_exact_on_a_coarse_line_and_takes_the_sign_asked():
    """Two unit axles 1.5 m apart on the triangle ``min(x, 10 - x) / 2`` sampled at three
    points only: one axle on the peak, ``2.5 + 3.5 / 2 = 4.25``. A line of both signs:
    the larger magnitude (-2 at x = 2) unless a sign is asked."""
    peak = train_extreme([0.0, 5.0, 10.0], [0.0, 2.5, 0.0], [1.0, 1.0], [0.0, -1.5])
    assert peak.value == pytest.approx(4.25, rel=1e-15)
    assert peak.position in (pytest.approx(5.0), pytest.approx(6.5))
    x, line = [0.0, 1.0, 2.0, 3.0], [0.0, 1.0, -2.0, 0.0]
    assert train_extreme(x, line, [1.0], [0.0]) == (-2.0, 2.0)
    assert train_extreme(x, line, [1.0], [0.0], sign=1) == (1.0, 1.0)
    assert train_extreme(x, line, [1.0], [0.0], sign=-1) == (-2.0, 2.0)


def test_train_extreme_reaches_the_limit_of_an_axle_leaving_the_deck():
    """On the line from -1 at x = 0 to 1 at x = 1, a 2 N front axle at the right end with
    its 1 N rear axle 1 m behind gives 2 - 1 = 1; moved left by any epsilon, the rear
    axle leaves the deck and the value tends to 2 (the supremum, not attained on a
    sample: observed 2 - 4e-9, from the 1e-9 step off the end; tolerance 1e-7). Its
    mirror, the front axle alone at x = 0, gives the minimum, -2."""
    result = train_extreme([0.0, 1.0], [-1.0, 1.0], [2.0, 1.0], [0.0, -1.0], sign=1)
    assert result.value == pytest.approx(2.0, rel=1e-7)
    assert result.position == pytest.approx(1.0, abs=1e-7)
    assert train_extreme([0.0, 1.0], [-1.0, 1.0], [2.0, 1.0], [0.0, -1.0], sign=-1) == (
        -2.0, 0.0)


def test_slab_girder_lane_and_track():
    """On a slab-girder deck the girder moment's line is read along the lane; with a track
    each axle is split over the two wheel lines (the same as averaging the two lines by
    hand: observed difference 0, tolerance 1e-12)."""
    deck = slab_girder(20.0, 8.0, 10, 4, 0.2, 3e10, 0.2, 2500.0, girder_lines=(2, 3, 4),
                       girder_section=BeamSection(0.3, 0.05, 0.01))
    output = Output("moment", line=3, x=10.0)
    result = governing_rear_spacing(deck, output, lane_y=3.0, track=1.83)
    x = np.asarray(deck.x_nodes, dtype=float)
    hand = 0.5 * (influence_line(deck, output, x, lane_y=3.0 - 0.915)
                  + influence_line(deck, output, x, lane_y=3.0 + 0.915))
    assert result == pytest.approx(governing_rear_spacing_of_line(x, hand), rel=1e-12)
    assert result.spacing == 4.27 and result.value > 0


@pytest.mark.parametrize(("call", "match"), [
    (lambda b: governing_rear_spacing(b, "moment"), "output must be"),
    (lambda b: governing_rear_spacing(b, Output("velocity", x=5.0)), "static influence"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), spacings=[4.0]),
     "spacings must lie between 4.27 and 9.14"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), spacings=[]), "spacings"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), spacings="6"), "spacings"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), sign=2), "sign must be"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), sign=True), "sign must"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), both_directions=1),
     "both_directions must be True or False"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), lane_y="a"), "lane_y"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), track=-1.0), "track"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), points_per_element=0),
     "points_per_element"),
    (lambda b: governing_rear_spacing(b, Output("moment", x=5.0), points_per_element=2.5),
     "points_per_element"),
    (lambda b: governing_rear_spacing_of_line([0.0, 1.0], [0.0]), "influence must have 2"),
    (lambda b: governing_rear_spacing_of_line([1.0, 0.0], [0.0, 0.0]), "strictly increasing"),
    (lambda b: governing_rear_spacing_of_line([0.0, np.nan], [0.0, 0.0]), "x must be finite"),
    (lambda b: train_extreme([0.0, 1.0], [0.0, 1.0], [1.0, -1.0], [0.0, -1.0]),
     "loads must be > 0"),
    (lambda b: train_extreme([0.0, 1.0], [0.0, 1.0], [1.0], [0.0, -1.0]),
     "offsets must have 1"),
    (lambda b: train_extreme([0.0, 1.0], [[0.0, 1.0]], [1.0], [0.0]), "influence must be"),
    (lambda b: train_extreme([0.0, 1.0], [0.0, 1j], [1.0], [0.0]), "influence must be a seq"),
    (lambda b: train_extreme([0.0, 1.0], [0.0, 1.0], ["1"], [0.0]), "loads must be a seq"),
])
def test_arguments_are_refused_by_name(call, match):
    with pytest.raises(ValueError, match=match):
        call(_beam(10.0, 10))


def test_a_bridge_that_is_not_one_is_a_type_error_naming_bridge():
    with pytest.raises(TypeError, match="^bridge must be a bvi_nb.bridges.Bridge, got None"):
        governing_rear_spacing(None, Output("moment", x=5.0))


def test_lane_off_a_deck_is_refused_with_the_wheel_line():
    deck = slab_girder(20.0, 8.0, 10, 4, 0.2, 3e10, 0.2, 2500.0, girder_lines=(2, 3, 4),
                       girder_section=BeamSection(0.3, 0.05, 0.01))
    with pytest.raises(ValueError, match=r"lane_y 7.5 m with track 1.83 m .* y = 8.415 m"):
        governing_rear_spacing(deck, Output("moment", line=3, x=10.0), lane_y=7.5,
                               track=1.83)


def test_default_spacings_cover_aashtos_range_in_centimetres():
    assert DEFAULT_SPACINGS[0] == 4.27 and DEFAULT_SPACINGS[-1] == 9.14
    np.testing.assert_allclose(np.diff(DEFAULT_SPACINGS), 0.01, atol=1e-12)
