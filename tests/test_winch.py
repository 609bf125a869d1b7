"""Winch arithmetic (explorer/runner/winch.py): four quadrants by hand, figures, drum winding."""

import numpy as np
import pytest

from explorer.runner.winch import (
    drum_winding,
    motor_torque,
    series_figures,
    winch_from_rates,
    winch_series,
)

# one winch: r = 0.1 m, i = 10, eta = 0.9, J = J_motor + J_drum / i^2 = 2e-4 + 2e-3 / 100
WINCH = dict(drum_radius=0.1, gear_ratio=10.0, efficiency=0.9, motor_inertia=2e-4,
             drum_inertia=2e-3)
J = 2e-4 + 2e-3 / 100


def _one(speed, acceleration, tension):
    s = winch_from_rates([[speed]], [[acceleration]], [[tension]], **WINCH)
    return (float(s.load_torque[0, 0]), float(s.motor_torque[0, 0]),
            float(s.motor_speed[0, 0]), float(s.power[0, 0]))


def test_lift_reeling_in_under_tension_motors():
    """A lift (docs/physics.md §8, hand arithmetic): reeling in at dL/dt = -0.5 m/s and speeding
    up (d2L/dt2 = -0.2 m/s^2) under T = 1000 N: ω_m = -i v / r = +50 rad/s,
    α_m = +20 rad/s^2, τ = T r / i + J α_m = 10 + 20 J; τ ω_m > 0, so the motor supplies
    τ / η and its power τ_m ω_m is positive."""
    load, torque, speed, power = _one(-0.5, -0.2, 1000.0)
    assert speed == pytest.approx(50.0, rel=1e-15)
    assert load == pytest.approx(10.0 + 20 * J, rel=1e-15)
    assert torque == pytest.approx((10.0 + 20 * J) / 0.9, rel=1e-15)
    assert power == pytest.approx(50.0 * (10.0 + 20 * J) / 0.9, rel=1e-15) and power > 0


def test_lowering_paying_out_under_tension_generates():
    """A lowering (docs/physics.md §8, hand arithmetic): paying out at +0.5 m/s while slowing
    (d2L/dt2 = -0.2 m/s^2) under 1000 N: ω_m = -50 rad/s, α_m = +20 rad/s^2,
    τ = 10 + 20 J > 0; τ ω_m < 0, so the motor generates: it sees τ η, and its power is
    negative."""
    load, torque, speed, power = _one(0.5, -0.2, 1000.0)
    assert speed == pytest.approx(-50.0, rel=1e-15)
    assert load == pytest.approx(10.0 + 20 * J, rel=1e-15)
    assert torque == pytest.approx((10.0 + 20 * J) * 0.9, rel=1e-15)
    assert power == pytest.approx(-50.0 * (10.0 + 20 * J) * 0.9, rel=1e-15) and power < 0


def test_constant_speed_payout_is_the_static_torque():
    """A constant-speed payout (α = 0): the load torque is T r / i exactly (10 N m for
    1000 N, r = 0.1 m, i = 10), generating, so the motor torque is T r η / i."""
    load, torque, speed, power = _one(0.5, 0.0, 1000.0)
    assert load == 1000.0 * 0.1 / 10.0
    assert torque == pytest.approx(1000.0 * 0.1 * 0.9 / 10.0, rel=1e-15)
    assert power == pytest.approx(-50.0 * 9.0, rel=1e-15)


def test_other_quadrants_holding_and_nan():
    """Driving a payout faster with a slack cable (T = 0, v = +0.5 m/s, d2L/dt2 = +0.2):
    τ = -20 J < 0 and ω_m < 0, so τ ω_m > 0: the motor motors (τ / η, positive power).
    Holding (ω_m = 0) is taken as τ / η, the conservative side; NaN stays NaN."""
    load, torque, _, power = _one(0.5, 0.2, 0.0)
    assert load == pytest.approx(-20 * J, rel=1e-15)
    assert torque == pytest.approx(-20 * J / 0.9, rel=1e-15) and power > 0
    assert motor_torque(10.0, 0.0, 0.9) == pytest.approx(10.0 / 0.9, rel=1e-15)
    assert np.isnan(motor_torque(np.nan, 5.0, 0.9)) and np.isnan(motor_torque(1.0, np.nan, 0.9))


def test_series_figures_by_hand():
    """Two 'trajectories' of one cable with piecewise-linear power, integrated by the
    trapezoid rule by hand: energies, peaks in each quadrant and the time-weighted RMS
    sqrt(Σ ∫ τ² dt / Σ ∫ dt) over both; no trajectories gives NaN."""
    t1 = np.array([0.0, 1.0, 2.0])
    # a constant-tension lift then a lowering of the same cable: v = -1, 0 (holding), +1
    a = winch_from_rates([[-1.0], [0.0], [1.0]], np.zeros((3, 1)), np.full((3, 1), 900.0),
                         drum_radius=0.1, gear_ratio=1.0, efficiency=0.9)
    # torque 90 / 0.9 = 100 (lift, holding), 90 x 0.9 = 81 (lowering); ω_m = 10, 0, -10
    np.testing.assert_allclose(a.motor_torque[:, 0], [100.0, 100.0, 81.0], rtol=1e-15)
    np.testing.assert_allclose(a.power[:, 0], [1000.0, 0.0, -810.0], rtol=1e-15)
    t2 = np.array([0.0, 2.0])
    b = winch_from_rates([[-0.5], [-0.5]], np.zeros((2, 1)), np.full((2, 1), 900.0),
                         drum_radius=0.1, gear_ratio=1.0, efficiency=0.9)
    f = series_figures([(t1, a), (t2, b)])
    assert f["motor_torque"] == f["motor_torque_motoring"] == pytest.approx(100.0)
    assert f["motor_torque_braking"] == pytest.approx(81.0)
    assert f["motor_speed"] == pytest.approx(10.0)
    assert f["motor_speed_rpm"] == pytest.approx(10.0 * 60 / (2 * np.pi))
    assert f["power"] == pytest.approx(1000.0)
    assert f["power_regenerative"] == pytest.approx(810.0)
    # ∫ max(P, 0): (1000 + 0) / 2 over [0, 1] + 500 x 2 = 500 + 1000; ∫ max(-P, 0) = 405
    assert f["energy_motoring"] == pytest.approx(1500.0)
    assert f["energy_regenerated"] == pytest.approx(405.0)
    squared = (100**2 + 100**2) / 2 + (100**2 + 81**2) / 2 + 100**2 * 2
    assert f["motor_torque_rms"] == pytest.approx(np.sqrt(squared / 4.0))
    assert all(np.isnan(v) for v in series_figures([]).values())


def test_winch_series_differentiates_the_lengths():
    """winch_series = winch_from_rates of cable_rates(t, L): a length falling linearly at
    0.3 m/s reels in at ω_m = i 0.3 / r; its second-order differences of a quadratic length
    are exact (numpy.gradient, edge_order=2)."""
    t = np.linspace(0.0, 2.0, 9)
    length = np.column_stack([10.0 - 0.3 * t, 5.0 + 0.25 * t**2])
    s = winch_series(t, length, np.full((9, 2), 500.0), **WINCH)
    np.testing.assert_allclose(s.motor_speed[:, 0], 10 * 0.3 / 0.1, rtol=1e-12)
    np.testing.assert_allclose(s.acceleration[:, 1], 0.5, rtol=1e-12)
    np.testing.assert_allclose(s.drum_torque, 50.0, rtol=1e-15)


def test_a_winch_at_rest_holds_whatever_the_sign_of_its_estimated_speed():
    """A path that starts at rest: the length L = 10 + k t^3 (k = ±0.5 m/s^3). Its exact
    speed at t = 0 is 0, a hold, so the motor supplies T r / (i η); numpy's one-sided
    estimate there is -2 k h^2 (∓1.25e-3 m/s), within the resolution 2 x h^2 |6 k| / 3 that
    storage.trajectories.speed_resolution gives, so cable_rates makes it 0 (a hold, power 0).
    At t = 1 s the cable moves at 3 k t^2:
    paying out under tension (k > 0) generates, T r η / i; reeling in motors, T r / (i η).
    A designer's review found the end samples' torque decided by the estimate's sign, a
    1/η^2 step either way."""
    from explorer.storage.trajectories import cable_rates, speed_resolution

    t = np.linspace(0.0, 2.0, 41)                     # h = 0.05 s
    for k in (0.5, -0.5):
        length = (10.0 + k * t**3)[:, None]
        raw = np.gradient(length[:, 0], t, edge_order=2)[0]
        assert raw == pytest.approx(-2 * k * 0.05**2, rel=1e-9)
        assert abs(raw) <= speed_resolution(t, length)[0, 0]
        speed, _ = cable_rates(t, length)
        assert speed[0, 0] == 0.0 and speed[20, 0] == pytest.approx(3 * k, rel=1e-3)
        s = winch_series(t, length, np.full((41, 1), 1000.0), **dict(WINCH, motor_inertia=0,
                                                                       drum_inertia=0))
        assert s.motor_torque[0, 0] == pytest.approx(1000 * 0.1 / 10 / 0.9, rel=1e-12)
        moving = s.motor_torque[20, 0]                 # t = 1 s, |speed| = 1.5 m/s
        assert moving == pytest.approx(1000 * 0.1 / 10 * (0.9 if k > 0 else 1 / 0.9),
                                       rel=1e-12)


def test_drum_winding_by_hand():
    """A 50-turn stroke on r = 0.1 m (2π 0.1 x 50 m) plus 3 dead wraps is 53 turns; at a
    pitch of 1.1 x 10 mm they need 0.583 m of drum in one layer; a 0.3 m drum holds
    0.3 / 0.011 = 27.3 turns a layer, so ceil(53 / 27.3) = 2 layers."""
    w = drum_winding(2 * np.pi * 0.1 * 50, 0.1, 3.0, 0.010, 0.3, max_layers=1)
    assert w.turns == pytest.approx(53.0)
    assert w.length_required == pytest.approx(53 * 0.011)
    assert w.layers == 2 and w.layers_ok is False
    assert drum_winding(2 * np.pi * 0.1 * 50, 0.1, 3.0, 0.010, 0.3, 2).layers_ok is True
    none = drum_winding(1.0, 0.1, 3.0, 0.010)
    assert none.layers is None and none.layers_ok is None
    assert np.isnan(drum_winding(1.0, 0.1, 3.0, np.nan, 0.3).length_required)


def test_rope_inertia_by_hand():
    """A winch whose cable reaches 60 m with 3 dead wraps on a drum of r = 0.1 m holds
    2π 0.1 x 3 + 60 = 61.885 m of rope, each metre a ring at r (docs/physics.md §8): at
    0.064 kg/m, 0.064 x 61.885 x 0.01 = 0.039606 kg m^2; 40 m gives 0.026806."""
    from explorer.runner.winch import rope_inertia

    np.testing.assert_allclose(rope_inertia(np.array([60.0, 40.0]), 0.064, 0.1, 3),
                               [0.039606, 0.026806], atol=1e-6)
