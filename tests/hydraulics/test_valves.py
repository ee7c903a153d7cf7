"""Servo-valves: three-stage (thesis eq. 3.11-3.22), second-order and ideal.

Checks against independent references: scipy's exact second-order step response, the
linearised model against the simulated nonlinear one (two formulations of the frequency
response), the three-stage valve against the second-order one at low frequency, the
integrator property of the main stage (x_m = u_r x_max exactly), a scipy root of the main
spool pressure balance, and the shared metering-edge kernel.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize, signal

from hydrohex.analysis import valve_response as vr
from hydrohex.blocks import BlockError
from hydrohex.hydraulics import orifices
from hydrohex.hydraulics import valves as vk
from hydrohex.parameters import load_parameters
from hydrohex.parameters.machine import ParameterError
from hydrohex.parameters.valves import (
    SecondOrderValve,
    ThreeStageValve,
    pack_second_order,
    pack_three_stage,
)

P_S = 160e5
P_T = 1e5
OUTPUT = Path(__file__).resolve().parents[1] / "output"
_SRS = load_parameters("srs")
SECOND_ORDER = dataclasses.asdict(_SRS.second_order_valve)
THREE_STAGE = dataclasses.asdict(_SRS.three_stage_valve)


@pytest.fixture(scope="module")
def so():
    return SecondOrderValve(**SECOND_ORDER)


@pytest.fixture(scope="module")
def ts():
    return ThreeStageValve(**THREE_STAGE)


def _phase_deg(h):
    return np.degrees(np.angle(h))


# ----------------------------------------------------------------------------- parameters


@pytest.mark.parametrize(("key", "value", "cls", "base"), [
    ("nozzle_diameter_m", -6e-4, ThreeStageValve, THREE_STAGE),
    ("pilot_discharge_coefficient", 1.3, ThreeStageValve, THREE_STAGE),
    ("main_spool_stop_m", 1.0e-3, ThreeStageValve, THREE_STAGE),
    ("magnetic_spring_n_m_per_rad", 9.0, ThreeStageValve, THREE_STAGE),
    ("nozzle_null_gap_m", 2e-4, ThreeStageValve, THREE_STAGE),
    ("torque_constant_n_m_per_a", 5.0, ThreeStageValve, THREE_STAGE),
    ("pilot_jet_angle_deg", 95.0, ThreeStageValve, THREE_STAGE),
    ("damping_ratio", 0.0, SecondOrderValve, SECOND_ORDER),
    ("spool_stop_m", 1.0e-3, SecondOrderValve, SECOND_ORDER),
])
def test_bad_parameters_name_the_key(key, value, cls, base):
    with pytest.raises(ParameterError, match=rf"^\[\w+_valve\] {key} = "):
        cls(**{**base, key: value})


def test_unknown_valve_lists_the_valid_names(so):
    with pytest.raises(BlockError, match="ideal, second_order, three_stage"):
        vr.bandwidth("two_stage", so, P_S)


# ----------------------------------------------------------------------------- second order


def test_second_order_matches_the_exact_step_response(so):
    vp = pack_second_order(so)
    amp, dt = 0.02, 1e-5
    res = vr.step_response("second_order", so, amp, 0.03, dt, P_S)
    w, z = vp.omega, vp.zeta
    _, y = signal.step(signal.lti([w * w], [1.0, 2 * z * w, w * w]), T=res["t"])
    assert np.abs(res["x_m_norm"] / amp - y).max() < 1e-4
    assert np.abs(res["states"][:, 1]).max() < 0.1 * vp.v_max  # linear: no limit touched


@pytest.mark.parametrize("dt", [1e-5, 2e-4])
def test_second_order_rate_and_stroke_limits(so, dt):
    tight = dataclasses.replace(so, spool_stop_m=so.rated_spool_stroke_m)
    x_max, v_max = so.rated_spool_stroke_m, so.spool_velocity_limit_m_s
    n_on, n_off = round(0.025 / dt), round(0.015 / dt)
    u = np.concatenate([np.ones(2 * n_on), -np.ones(2 * n_off + 1)])
    x0 = np.array([-x_max, 0.0])
    _, free, _ = vr.simulate("second_order", dataclasses.replace(so, spool_stop_m=1.0), u, dt,
                             P_S, x0=x0)
    _, st, x_m = vr.simulate("second_order", tight, u, dt, P_S, x0=x0)
    # without the stop the step overshoots x_max: the stop is exercised
    assert free[:, 0].max() > 1.005 * x_max
    # the stop holds to within one step's travel, and pulls an excess back
    assert x_m.max() <= x_max + 0.5 * dt * v_max
    # rate limit: reached, never exceeded (also at the engine's 0.2 ms step)
    assert abs(st[:, 1]).max() <= v_max * (1 + 1e-9)
    assert abs(st[:, 1]).max() >= v_max * (1 - 1e-3)
    # no windup: at the stop it sits at x_max, and leaves it as soon as the command reverses
    assert x_m[n_on] == pytest.approx(x_max, rel=1e-3)
    k = n_on + round(1e-3 / dt)
    assert x_m[k] < x_m[n_on] - 0.05 * x_max
    assert x_m[-1] == pytest.approx(-x_max, rel=1e-3)


def test_ideal_valve(ts, so):
    assert vk.ideal_spool_position(0.4, pack_three_stage(ts)) == pytest.approx(0.6e-3)
    assert vk.ideal_spool_position(-3.0, pack_second_order(so)) == pytest.approx(-1.5e-3)
    assert vr.bandwidth("ideal", so, P_S)["phase90_hz"] == math.inf


# ----------------------------------------------------------------------------- three stage


def test_null_state_is_an_equilibrium(ts):
    vp = pack_three_stage(ts)
    x0 = vr.null_state("three_stage", ts, P_S, P_T)
    assert P_T < x0[vk.P_N3] < x0[vk.P_N1] == x0[vk.P_N2] < P_S
    dx = np.zeros(vk.N_THREE_STAGE)
    vk.three_stage_derivatives(x0, 0.0, P_S, P_T, vp, dx)
    # pressure rates relative to the chamber's own E/V * null flow (~4e10 Pa/s)
    assert np.abs(dx[vk.P_N1:vk.P_N3 + 1]).max() < 1e-6 * vp.E_V_n * 5e-6
    assert np.abs(dx[[vk.X_F, vk.V_F, vk.X_S, vk.V_S, vk.X_M]]).max() < 1e-9
    # and it stays there
    _, st, _ = vr.simulate("three_stage", ts, np.zeros(1001), 2e-5, P_S, P_T)
    assert np.abs(st[-1] - x0).max() / P_S < 1e-9


def test_main_spool_pressure_balance_against_scipy(ts):
    vp = pack_three_stage(ts)
    p_m, phi_m, _ = vk.main_spool_pressure(5e-5, P_S, P_T, vp)
    assert p_m == pytest.approx(0.5 * (P_S + P_T), abs=1e-3)
    lop = vp._replace(d_s1=3e-6, d_s2=0.5e-6, d_s3=-2e-6, d_s4=1.5e-6)
    for x_s in (-1e-4, -2e-6, 0.0, 1e-6, 3e-5, 2e-4):
        p_m, phi_m, _ = vk.main_spool_pressure(x_s, P_S, P_T, lop)

        def imbalance(p, x_s=x_s):
            e1, e2, e3, e4, _ = vk._pilot_edges(x_s, p, P_S, P_T, lop)
            return (e1 - e4) - (e3 - e2)

        ref = optimize.brentq(imbalance, P_T, P_S, xtol=1e-9)
        assert p_m == pytest.approx(ref, abs=1e-3)
        e1, e2, e3, e4, _ = vk._pilot_edges(x_s, p_m, P_S, P_T, lop)
        assert (e1 - e4) == pytest.approx(e3 - e2, rel=1e-9, abs=1e-16)
        assert phi_m == pytest.approx(e1 - e4, rel=1e-9, abs=1e-16)


def test_pilot_edge_matches_the_shared_edge_kernel(ts):
    vp = pack_three_stage(ts)
    sp = orifices.make_spool_params(
        ts.pilot_discharge_coefficient, ts.pilot_port_width_m, [ts.pilot_underlap_m] * 4,
        ts.pilot_radial_clearance_m, 1e-3, ts.oil_density_kg_m3, ts.oil_dynamic_viscosity_pa_s,
        ts.transition_pressure_pa)
    for s in (-2e-5, -1e-6, -1e-9, 0.0, 1e-6, 2e-4):
        for dp in (-80e5, -3e4, -1.0, 0.0, 2e4, 6e4, 80e5):
            phi, slope = vk._pilot_edge_flow(s, dp, vp)
            assert phi == pytest.approx(orifices.edge_flow(s, dp, sp), rel=1e-12, abs=1e-20)
            h = 1e-4 * max(abs(dp), 1e3)
            fd = (vk._pilot_edge_flow(s, dp + h, vp)[0] - vk._pilot_edge_flow(s, dp - h, vp)[0])
            assert slope == pytest.approx(fd / (2 * h), rel=1e-5)


def test_flow_force_closes_the_pilot(ts):
    vp = pack_three_stage(ts)
    forces = [vk.main_spool_pressure(x, P_S, P_T, vp)[2] for x in (-2e-4, -1e-5, 0.0, 1e-5, 2e-4)]
    assert forces[2] == pytest.approx(0.0, abs=1e-12)
    assert forces[0] < forces[1] < 0.0 < forces[3] < forces[4]
    # an open edge: 2 C_d C_v h x Δp cos 69° per edge, two edges, Δp = (P_s - P_t)/2
    x = 2e-4
    expected = 2 * (2 * 0.611 * 0.98 * ts.pilot_port_width_m * math.cos(math.radians(69.0))
                    * math.hypot(x + ts.pilot_underlap_m, ts.pilot_radial_clearance_m)
                    * 0.5 * (P_S - P_T))
    assert forces[4] == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("u_r", [1.0, -1.0, 0.3])
def test_three_stage_steady_state(ts, u_r):
    vp = pack_three_stage(ts)
    n = 2500
    _, st, x_m = vr.simulate("three_stage", ts, np.full(2 * n + 1, u_r), 2e-5, P_S, P_T)
    x_end = st[-1]
    assert x_m[-1] == pytest.approx(u_r * vp.x_max, rel=1e-3)  # the main stage integrates
    # ẋ_m = 0 needs Φ_m = 0, hence the pilot spool back at null and the current at zero
    assert abs(x_end[vk.X_S]) < 1e-3 * ts.rated_pilot_opening_m()
    assert abs(x_end[vk.X_F]) < 1e-3 * vp.x_f0
    assert abs(vk.coil_current(u_r, x_m[-1], vp)) < 1e-3 * vp.i_max
    assert abs(vk.main_spool_pressure(x_end[vk.X_S], P_S, P_T, vp)[1]) < 1e-3 * 8e-5


def test_three_stage_bandwidth_is_150_hz(ts):
    bw = vr.bandwidth("three_stage", ts, P_S, P_T)
    assert bw["phase90_hz"] == pytest.approx(150.0, rel=0.2)
    assert bw["minus3db_hz"] == pytest.approx(150.0, rel=0.3)
    # the same definitions on the second-order valve give its ω exactly
    assert vr.bandwidth("second_order", SecondOrderValve(**SECOND_ORDER), P_S)["phase90_hz"] \
        == pytest.approx(150.0, rel=1e-3)


@pytest.mark.parametrize("name", ["three_stage", "second_order"])
def test_linearised_and_simulated_frequency_responses_agree(ts, so, name):
    params = ts if name == "three_stage" else so
    res = vr.frequency_response(name, params, [20.0, 150.0, 300.0], P_S, 1e-4, P_T)
    lin, sim = res["linear"], res["simulated"]
    assert np.abs(np.abs(sim) / np.abs(lin) - 1).max() < 0.02
    assert np.abs(_phase_deg(sim / lin)).max() < 3.0
    assert abs(lin[1]) < 0.9  # 150 Hz is well inside the roll-off: the check has teeth


def test_three_stage_agrees_with_second_order_at_low_frequency(ts, so):
    f = [2.0, 5.0, 10.0, 20.0]
    h3 = vr.linear_frequency_response("three_stage", ts, f, P_S, P_T)
    h2 = vr.linear_frequency_response("second_order", so, f, P_S, P_T)
    assert np.abs(np.abs(h3) / np.abs(h2) - 1).max() < 0.01
    assert np.abs(_phase_deg(h3 / h2)).max() < 1.0
    assert _phase_deg(h2[-1]) < -10.0  # 20 Hz already lags 10.8°: a delay would show


def test_large_steps_keep_pressures_and_flapper_in_range(ts, so):
    vp = pack_three_stage(ts)
    dt, n = 2e-5, 600
    u = np.concatenate([np.ones(2 * n), -np.ones(2 * n), np.ones(2 * n + 1)])
    x0 = vr.null_state("three_stage", ts, P_S, P_T)
    x0[vk.X_M] = -vp.x_max
    t, st, x_m = vr.simulate("three_stage", ts, u, dt, P_S, P_T, x0)
    p = st[:, vk.P_N1:vk.P_N3 + 1]
    assert P_T < p.min() and p.max() < P_S
    assert np.abs(st[:, vk.X_F]).max() < 0.8 * vp.x_f0  # never touches a nozzle
    assert np.abs(x_m).max() <= vp.x_stop
    # slew limited: the three-stage full stroke runs at the second-order's v_max (±5 %)
    v_m = np.gradient(x_m, t)
    assert np.abs(v_m).max() == pytest.approx(so.spool_velocity_limit_m_s, rel=0.05)


def test_rk4_at_the_engine_sub_step(ts):
    """3 sub-steps per 0.2 ms plant step: stable and accurate (fastest |λ| h < 2.78)."""
    lam = vr.null_eigenvalues("three_stage", ts, P_S, P_T)
    h = 0.2e-3 / 3
    assert np.abs(lam).max() * h < 2.0
    assert np.all(lam.real < 0)
    dur = 0.012
    runs = []
    for dt in (h, h / 8):
        n = round(dur / dt)
        t, _, x_m = vr.simulate("three_stage", ts, np.full(2 * n + 1, 0.5), dt, P_S, P_T)
        runs.append((t, x_m))
    (t1, x1), (t2, x2) = runs
    assert np.abs(x1 - np.interp(t1, t2, x2)).max() < 1e-3 * ts.rated_spool_stroke_m


def test_figures(ts, so):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUTPUT.mkdir(exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, amp in zip(axes, (0.05, 1.0), strict=True):
        for name, params, style in (("three_stage", ts, "-"), ("second_order", so, "--")):
            r = vr.step_response(name, params, amp, 0.02, 2e-5, P_S, P_T)
            ax.plot(r["t"] * 1e3, r["x_m_norm"], style, label=name)
        ax.set(xlabel="t (ms)", ylabel="x_m / x_max", title=f"step u_r = {amp}")
        ax.grid(True)
        ax.legend()
    fig.tight_layout()
    fig.savefig(OUTPUT / "valve_step.png", dpi=120)
    plt.close(fig)

    f = np.geomspace(1, 1000, 300)
    fs = np.array([20.0, 50.0, 100.0, 150.0, 300.0, 600.0])
    fig, (ax_g, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for name, params, style in (("three_stage", ts, "-"), ("second_order", so, "--")):
        h = vr.linear_frequency_response(name, params, f, P_S, P_T)
        ax_g.semilogx(f, 20 * np.log10(np.abs(h)), style, label=f"{name} (linearised)")
        ax_p.semilogx(f, np.degrees(np.unwrap(np.angle(h))), style)
    for amp, mark in ((1e-4, "o"), (0.05, "x")):
        hs = vr.simulated_frequency_response("three_stage", ts, fs, P_S, amp, P_T)
        ax_g.semilogx(fs, 20 * np.log10(np.abs(hs)), mark, label=f"three_stage sim, {amp:g}")
        ax_p.semilogx(fs, np.degrees(np.unwrap(np.angle(hs))), mark)
    ax_p.axhline(-90, color="k", lw=0.5)
    ax_g.set(ylabel="gain (dB)", title="x_m / (u_r x_max)")
    ax_p.set(xlabel="f (Hz)", ylabel="phase (deg)")
    for ax in (ax_g, ax_p):
        ax.grid(True, which="both")
    ax_g.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUTPUT / "valve_bode.png", dpi=120)
    plt.close(fig)
    assert (OUTPUT / "valve_bode.png").stat().st_size > 0
