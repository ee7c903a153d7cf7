"""A user's block that breaks its protocol gets one line that names the block and what is
wrong — before the run where that can be known (arity, not compiled, does not type,
non-finite first output), and with the block, the leg and the time when a run goes
non-finite later."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hydrohex import trajectories
from hydrohex.blocks import BlockError, InnerController, OuterController
from hydrohex.parameters import load_parameters
from hydrohex.simulation import Scenario, SimulationError, simulate

SRS = load_parameters("srs")
AREA = SRS.actuator.piston_area_m2


@njit
def _init(state, measurement, force_ref, p):
    state[0] = 0.0


@njit
def _step(state, measurement, force_ref, qd_ref, p, out, diag):
    """A plain pressure loop (finite)."""
    for i in range(6):
        out[i] = 1e-7 * (force_ref[i] / AREA - measurement[i])
        diag[i] = 0.0


@njit
def _step_untyped(state, measurement, force_ref, qd_ref, p, out, diag):
    for i in range(6):
        out[i] = p.gain * measurement[i]  # the params (an empty tuple) have no gain


@njit
def _step_nan_at_once(state, measurement, force_ref, qd_ref, p, out, diag):
    for i in range(6):
        out[i] = np.nan if i == 3 else 0.0


@njit
def _step_nan_later(state, measurement, force_ref, qd_ref, p, out, diag):
    state[0] += 1.0
    for i in range(6):
        out[i] = np.nan if (state[0] > 100.0 and i == 4) else 0.0


@njit
def _init_untyped(state, measurement, force_ref, p):
    state[0] = measurement  # an array into a float


def _inner(step=_step, init=_init, name="broken"):
    return InnerController(name=name, init=init, step=step, pack=lambda scn, s: (),
                           make_state=lambda p: np.zeros(6))


def _run(inner, duration_s=0.05):
    return simulate(Scenario(machine=SRS, actuator="hydraulic", inner_controller=inner,
                             trajectory=trajectories.profile2(), duration_s=duration_s))


def test_a_well_formed_user_block_runs():
    """The control case: the same helpers with a correct step run to the end."""
    assert np.isfinite(_run(_inner()).force.values).all()


def test_a_function_that_is_not_compiled_is_refused():
    with pytest.raises(BlockError, match=r"inner_controller 'broken': step must be a "
                                         r"numba.njit function"):
        _inner(step=_step.py_func)


def test_a_step_with_the_wrong_arguments_is_refused():
    @njit
    def six(state, measurement, force_ref, qd_ref, p, out):
        pass

    with pytest.raises(BlockError, match=r"step must take 7 arguments \(state, measurement, "
                                         r"force_ref, qd_ref, params, out, diag\), got "
                                         r"\(state, measurement, force_ref, qd_ref, p, out\)"):
        _inner(step=six)


@pytest.mark.parametrize(("step", "init", "role"), [(_step_untyped, _init, "step"),
                                                    (_step, _init_untyped, "init")])
def test_a_function_that_does_not_type_is_named_in_one_line(step, init, role):
    with pytest.raises(BlockError) as err:
        _run(_inner(step=step, init=init))
    message = str(err.value)
    assert message.startswith(f"inner_controller 'broken': its {role} does not fit the "
                              "protocol")
    assert "\n" not in message


def test_a_non_finite_first_output_is_refused_before_the_run():
    with pytest.raises(BlockError, match=r"inner_controller 'broken': its first step gave a "
                                         r"non-finite valve command \(leg 4: nan\)"):
        _run(_inner(step=_step_nan_at_once))


def test_a_run_that_goes_non_finite_later_names_the_block_the_leg_and_the_time():
    with pytest.raises(SimulationError, match=r"at t = 0\.0200 s: inner_controller "
                                              r"'broken' \(leg 5\) gave a non-finite valve "
                                              r"command"):
        _run(_inner(step=_step_nan_later), duration_s=0.1)


def test_an_outer_block_that_does_not_type_is_named():
    @njit
    def outer_step(state, measurement, reference, p, work, out):
        for i in range(6):
            out[i] = p[0] * measurement[i]  # indexing an empty tuple

    outer = OuterController(name="broken_outer", init=njit(lambda s, m, r, p: None),
                            step=outer_step, pack=lambda scn, s: (),
                            make_state=lambda p: np.zeros(1))
    with pytest.raises(BlockError, match=r"^outer_controller 'broken_outer': its step does "
                                         r"not fit the protocol"):
        simulate(Scenario(machine=SRS, duration_s=0.05, outer_controller=outer))
