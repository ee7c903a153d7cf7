"""Tests of the reference motion profiles in :mod:`hydrohex.trajectories`."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hydrohex.trajectories import (
    PROFILES,
    make_trajectory,
    profile1,
    profile2,
    straight_line,
)

# SRS gimbal points (m): upper in the platform frame, lower in the base frame (z down).
UPPER = np.array(
    [
        [1.5969, 0.1000, 0],
        [-0.7118, 1.4329, 0],
        [-0.8850, 1.3329, 0],
        [-0.8850, -1.3329, 0],
        [-0.7118, -1.4329, 0],
        [1.5969, -0.1000, 0],
    ]
)
LOWER = np.array(
    [
        [1.0711, 1.2551, 2.39],
        [0.5514, 1.5551, 2.39],
        [-1.6225, 0.3000, 2.39],
        [-1.6225, -0.3000, 2.39],
        [0.5514, -1.5551, 2.39],
        [1.0711, -1.2551, 2.39],
    ]
)
L_NEUTRAL, L_MIN, L_MAX = 2.7061, 2.131, 3.281

ALL_NAMES = ("hold", "profile1", "profile2", "profile2_roll_pitch", "straight_line")
PERIODIC = ("profile1", "profile2", "profile2_roll_pitch")


def rotation(phi, theta, psi):
    """ZYX rotation matrices T = Rz(psi) Ry(theta) Rx(phi), shape (n, 3, 3)."""
    cf, sf, ct, st, cp, sp = (
        np.cos(phi),
        np.sin(phi),
        np.cos(theta),
        np.sin(theta),
        np.cos(psi),
        np.sin(psi),
    )
    return np.stack(
        [
            np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], -1),
            np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], -1),
            np.stack([-st, ct * sf, ct * cf], -1),
        ],
        -2,
    )


def leg_lengths(pose):
    """Jack lengths |c + T p_i - b_i| for poses of shape (n, 6), shape (n, 6)."""
    rot = rotation(pose[:, 3], pose[:, 4], pose[:, 5])
    vec = pose[:, None, :3] + np.einsum("nij,kj->nki", rot, UPPER) - LOWER
    return np.linalg.norm(vec, axis=2)


def jack_stats(traj, t0, t1, dt=1e-3):
    """Max |L - L0|, max per-jack range and max jack speed over [t0, t1]."""
    t = np.arange(t0, t1, dt)
    lengths = leg_lengths(traj.evaluate(t)[0])
    speed = np.gradient(lengths, dt, axis=0)
    return (np.abs(lengths - L_NEUTRAL).max(), np.ptp(lengths, axis=0).max(), np.abs(speed).max())


def test_geometry_neutral_length():
    lengths = leg_lengths(np.zeros((1, 6)))
    np.testing.assert_allclose(lengths, L_NEUTRAL, atol=1e-4)


# --------------------------------------------------------------------------- derivatives
def _fd_check(traj, t, h=1e-6, rel=1e-6):
    _, rate, acc = traj.evaluate(t)
    p_plus, r_plus, _ = traj.evaluate(t + h)
    p_minus, r_minus, _ = traj.evaluate(t - h)
    fd_rate = (p_plus - p_minus) / (2 * h)
    fd_acc = (r_plus - r_minus) / (2 * h)
    assert np.abs(fd_rate - rate).max() <= rel * np.abs(rate).max()
    assert np.abs(fd_acc - acc).max() <= rel * np.abs(acc).max()


@pytest.mark.parametrize("name", PERIODIC)
@pytest.mark.parametrize("kwargs", [{}, {"lead_in": False}, {"ramp_s": 0.7}])
def test_periodic_derivatives_match_finite_differences(name, kwargs):
    traj = make_trajectory(name, **kwargs)
    t = np.linspace(-1.0, traj.duration_s + 1.0, 6001)
    _fd_check(traj, t)


def test_lspb_derivatives_match_finite_differences_away_from_breaks():
    traj = straight_line(start_s=0.5)
    t = np.linspace(0.0, traj.duration_s + 0.5, 7001)
    breaks = (
        np.concatenate([[0.0, traj.total_s], traj.blend_s, traj.total_s - np.asarray(traj.blend_s)])
        + traj.start_s
    )
    keep = np.min(np.abs(t[:, None] - breaks[None, :]), axis=1) > 1e-4
    _fd_check(traj, t[keep])


# --------------------------------------------------------------------------- smoothness
def _max_jump(traj, t0=0.0, t1=25.0, dt=1e-4):
    t = np.arange(t0, t1, dt)
    _, rate, acc = traj.evaluate(t)
    return np.abs(np.diff(rate, axis=0)).max() / dt, np.abs(np.diff(acc, axis=0)).max() / dt


@pytest.mark.parametrize("name", PERIODIC)
def test_acceleration_has_no_jumps(name):
    # 0 … 25 s covers the rest, the move 5-10 s, the hold, the start at 15 s, the end of
    # the phase ramp at 17 s and two steady periods. A jump of the acceleration would give
    # |Δacc| / dt ~ 1e4 (jump / 1e-4 s); the largest jerk of these profiles is ~ 2.
    traj = make_trajectory(name)
    rate_slope, jerk = _max_jump(traj)
    assert jerk < 5.0
    assert rate_slope < 5.0


def test_abrupt_start_is_detected():
    # Negative control: without the phase ramp the circle starts with a velocity jump of
    # 2 pi R / P = 0.63 m/s, i.e. the smoothness check above would fail.
    rate_slope, jerk = _max_jump(profile2(ramp_s=0.0))
    assert rate_slope * 1e-4 == pytest.approx(2 * math.pi * 0.5 / 5.0, rel=1e-3)
    assert jerk > 1e3


@pytest.mark.parametrize("name", PERIODIC)
def test_boundaries_of_lead_in_and_ramp_are_at_rest_or_continuous(name):
    traj = make_trajectory(name)
    p0 = traj.initial_pose()
    pose, rate, acc = traj.evaluate(np.array([0.0, 5.0, 10.0, 12.5, 15.0]))
    np.testing.assert_allclose(pose[:2], 0.0, atol=1e-15)
    np.testing.assert_allclose(pose[2:], np.tile(p0, (3, 1)), atol=1e-15)
    np.testing.assert_allclose(rate, 0.0, atol=1e-15)
    np.testing.assert_allclose(acc, 0.0, atol=1e-15)
    end = traj.start_s + traj.ramp_s
    before, after = traj.evaluate(np.array([end - 1e-9, end + 1e-9]))[2]
    np.testing.assert_allclose(before, after, atol=1e-7)


# --------------------------------------------------------------------------- periodic shape
def test_profile1_steady_part_is_the_thesis_heave():
    traj = profile1()
    assert traj.phase_offset_s == pytest.approx(16.0)
    t = np.linspace(traj.start_s + traj.ramp_s, traj.duration_s, 3001)
    pose, rate, _ = traj.evaluate(t)
    phase = 0.4 * np.pi * (t - traj.phase_offset_s)
    np.testing.assert_allclose(pose[:, 2], 0.2 * np.sin(phase), atol=1e-12)
    np.testing.assert_allclose(rate[:, 2], 0.2 * 0.4 * np.pi * np.cos(phase), atol=1e-12)
    np.testing.assert_array_equal(np.delete(pose, 2, axis=1), 0.0)
    np.testing.assert_array_equal(traj.evaluate(np.linspace(0, 15, 301))[0], 0.0)


@pytest.mark.parametrize("roll_pitch", [False, True])
def test_circle_radius_and_period_after_ramp(roll_pitch):
    traj = profile2(roll_pitch=roll_pitch)
    t = np.linspace(traj.start_s + traj.ramp_s, traj.duration_s - 5.0, 2001)
    pose, rate, _ = traj.evaluate(t)
    phase = 2 * np.pi * (t - traj.phase_offset_s) / 5.0
    np.testing.assert_allclose(np.hypot(pose[:, 0], pose[:, 1]), 0.5, atol=1e-12)
    np.testing.assert_allclose(pose[:, 0], 0.5 * np.cos(phase), atol=1e-12)
    np.testing.assert_allclose(pose[:, 1], 0.5 * np.sin(phase), atol=1e-12)
    np.testing.assert_allclose(np.hypot(rate[:, 0], rate[:, 1]), 0.5 * 2 * np.pi / 5, rtol=1e-12)
    np.testing.assert_allclose(traj.evaluate(t + 5.0)[0], pose, atol=1e-12)
    np.testing.assert_array_equal(pose[:, [2, 5]], 0.0)


def test_roll_pitch_amplitude_is_10_deg_per_s_with_period_2_5_s():
    traj = profile2(roll_pitch=True)
    t = np.linspace(traj.start_s + traj.ramp_s, traj.duration_s, 4001)
    pose, rate, _ = traj.evaluate(t)
    angle_amp = math.radians(10.0) / (2 * math.pi / 2.5)
    phase = 2 * np.pi * (t - traj.phase_offset_s) / 2.5
    for k in (3, 4):  # roll and pitch in phase (default pitch_phase_rad = 0)
        np.testing.assert_allclose(pose[:, k], angle_amp * np.sin(phase), atol=1e-12)
        assert np.abs(rate[:, k]).max() == pytest.approx(math.radians(10.0), rel=1e-5)
    np.testing.assert_allclose(traj.evaluate(t + 2.5)[0][:, 3:], pose[:, 3:], atol=1e-12)


def test_lead_in_moves_to_the_circle_start_and_can_be_switched_off():
    traj = profile2()
    np.testing.assert_allclose(traj.initial_pose(), [0.5, 0, 0, 0, 0, 0], atol=1e-15)
    x = traj.evaluate(np.linspace(5.0, 10.0, 501))[0][:, 0]
    assert np.all(np.diff(x) >= 0.0)
    free = profile2(lead_in=False, ramp_s=0.0)
    assert free.start_s == 0.0
    t = np.linspace(0.0, 10.0, 101)
    np.testing.assert_allclose(free.evaluate(t)[0][:, 0], 0.5 * np.cos(0.4 * np.pi * t), atol=1e-12)
    ramped = profile2(lead_in=False)
    assert ramped.phase_offset_s == pytest.approx(1.0)
    np.testing.assert_allclose(ramped.evaluate(0.0)[1], 0.0, atol=1e-15)


# --------------------------------------------------------------------------- straight line
def test_lspb_cruise_speeds_blends_and_end_poses():
    traj = straight_line()
    assert traj.blend_s[2] == pytest.approx(6.0 - 0.5 / 0.14)
    assert traj.blend_s[3] == pytest.approx(6.0 - 0.4 / 0.08)
    pose, rate, _ = traj.evaluate(np.array([0.0, 3.0, 6.0, 6.5]))
    np.testing.assert_allclose(pose[0], [0, 0, 0.25, -0.2, 0, 0], atol=1e-15)
    np.testing.assert_allclose(pose[2:], np.tile([0, 0, -0.25, 0.2, 0, 0], (2, 1)), atol=1e-12)
    assert rate[1, 2] == pytest.approx(-0.14, rel=1e-12)  # heave up at V
    assert rate[1, 3] == pytest.approx(0.08, rel=1e-12)  # roll at omega
    np.testing.assert_allclose(rate[2:], 0.0, atol=1e-12)
    t = np.linspace(0.0, 6.0, 6001)
    _, rate, acc = traj.evaluate(t)
    assert np.abs(rate[:, 2]).max() == pytest.approx(0.14, rel=1e-12)
    assert np.abs(rate[:, 3]).max() == pytest.approx(0.08, rel=1e-12)
    in_blend = t < traj.blend_s[2]
    np.testing.assert_allclose(acc[in_blend & (t > 0), 2], -0.14 / traj.blend_s[2])
    # velocity is continuous (C1): |Δrate| <= max|acc| * dt = 0.08 rad/s^2 * 1e-3 s
    assert np.abs(np.diff(rate, axis=0)).max() <= 0.08 * 1e-3 * (1 + 1e-9)


@pytest.mark.parametrize(
    ("kwargs", "culprit"),
    [
        ({"max_linear_speed": 0.05}, "z"),  # D/V = 10 s > 6 s
        ({"max_linear_speed": 1.0}, "z"),  # D/V = 0.5 s < 3 s
        ({"max_angular_speed": 0.05}, "roll"),
        ({"total_s": 20.0}, "z"),
    ],
)
def test_lspb_infeasible_raises(kwargs, culprit):
    with pytest.raises(ValueError, match=rf"^{culprit}: .*infeasible"):
        straight_line(**kwargs)


# --------------------------------------------------------------------------- workspace
@pytest.mark.parametrize("name", ALL_NAMES)
def test_all_profiles_stay_inside_the_jack_limits(name):
    traj = make_trajectory(name)
    t = np.arange(0.0, traj.duration_s, 2e-3)
    lengths = leg_lengths(traj.evaluate(t)[0])
    assert lengths.min() > L_MIN
    assert lengths.max() < L_MAX


def test_roll_pitch_jack_numbers_quoted_in_the_docstring():
    window = (20.0, 25.0)
    circle = jack_stats(profile2(), *window)
    np.testing.assert_allclose(circle, [0.267, 0.463, 0.291], atol=3e-3)
    rate_reading = jack_stats(profile2(roll_pitch=True), *window)
    np.testing.assert_allclose(rate_reading, [0.353, 0.627, 0.621], atol=3e-3)
    quadrature = jack_stats(profile2(roll_pitch=True, pitch_phase_rad=np.pi / 2), *window)
    np.testing.assert_allclose(quadrature, [0.285, 0.565, 0.532], atol=3e-3)
    # 10 deg angle amplitude = 10 deg * 2 pi / 2.5 s rate amplitude: beyond 0.9 m/s
    angle_reading = jack_stats(
        profile2(roll_pitch=True, tilt_rate_amplitude_deg_s=10.0 * 2 * np.pi / 2.5), *window
    )
    np.testing.assert_allclose(angle_reading, [0.548, 0.991, 1.138], atol=3e-3)


def test_straight_line_lengths_quoted_in_the_docstring():
    lengths = leg_lengths(straight_line().evaluate(np.linspace(0, 6, 6001))[0])
    assert lengths.min() == pytest.approx(2.2496, abs=2e-4)
    assert lengths.max() == pytest.approx(3.1894, abs=2e-4)


# --------------------------------------------------------------------------- API
def test_registry_and_names():
    assert set(PROFILES) == set(ALL_NAMES)
    for name in ALL_NAMES:
        traj = make_trajectory(name)
        assert traj.name == name
        assert traj.duration_s > 0
        pose, rate, acc = traj.evaluate(np.linspace(0, traj.duration_s, 11))
        assert pose.shape == rate.shape == acc.shape == (11, 6)
    assert make_trajectory("profile1", amplitude_m=0.1).evaluate(16.0 + 1.25)[0][0, 2] == (
        pytest.approx(0.1)
    )
    assert profile1().evaluate(3.0)[0].shape == (1, 6)


def test_trajectory_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        profile1().ramp_s = 1.0  # type: ignore[misc]


def test_unknown_name_lists_valid_names():
    with pytest.raises(ValueError, match="profile3") as info:
        make_trajectory("profile3")
    for name in ALL_NAMES:
        assert name in str(info.value)


NAN = float("nan")


@pytest.mark.parametrize(
    ("factory", "kwargs", "pattern"),
    [
        (profile1, {"period_s": -5.0}, r"period_s must be > 0, got -5\.0"),
        (profile1, {"period_s": NAN}, r"period_s must be finite, got nan"),
        (profile1, {"amplitude_m": NAN}, r"amplitude_m"),
        (profile1, {"ramp_s": -1.0}, r"ramp_s must be >= 0, got -1\.0"),
        (profile1, {"n_cycles": 0}, r"n_cycles must be > 0, got 0"),
        (profile1, {"rest_until_s": -1.0}, r"rest_until_s must be >= 0, got -1\.0"),
        (profile1, {"move_until_s": 4.0}, r"move_until_s=4\.0 must be > rest_until_s=5\.0"),
        (profile1, {"start_s": 8.0}, r"start_s=8\.0 must be >= move_until_s=10\.0"),
        (profile1, {"start_s": -2.0, "lead_in": False}, r"start_s must be >= 0, got -2\.0"),
        (profile2, {"radius_m": NAN}, r"radius_m"),
        (profile2, {"tilt_period_s": 0.0}, r"tilt_period_s must be > 0, got 0\.0"),
        (profile2, {"tilt_rate_amplitude_deg_s": NAN}, r"tilt_rate_amplitude_deg_s"),
        (profile2, {"pitch_phase_rad": NAN}, r"pitch_phase_rad"),
        (straight_line, {"total_s": -6.0}, r"total_s must be > 0, got -6\.0"),
        (straight_line, {"start_s": -1.0}, r"start_s must be >= 0, got -1\.0"),
        (straight_line, {"max_angular_speed": NAN}, r"max_angular_speed"),
        (straight_line, {"start_pose": (0, 0, NAN, 0, 0, 0)}, r"start_pose must be finite"),
        (straight_line, {"end_pose": (0, 0, 0)}, r"end_pose must have 6 components"),
    ],
)
def test_bad_arguments_name_the_culprit(factory, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        factory(**kwargs)


def test_bad_time_array():
    with pytest.raises(ValueError, match="t must be finite"):
        profile1().evaluate(np.array([0.0, NAN]))
    with pytest.raises(ValueError, match="t must be a scalar or 1-D"):
        profile1().evaluate(np.zeros((2, 2)))


def test_hold_is_still_at_its_pose():
    from hydrohex.trajectories import hold

    pose, rate, acc = hold((0.1, 0, -0.05, 0, 0.02, 0), 3.0).evaluate([0.0, 1.5, 3.0])
    np.testing.assert_array_equal(pose, np.tile([0.1, 0, -0.05, 0, 0.02, 0], (3, 1)))
    assert not rate.any() and not acc.any()
    with pytest.raises(ValueError, match="duration_s"):
        hold(duration_s=0.0)
