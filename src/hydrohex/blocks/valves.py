"""The built-in servo-valve blocks: ``ideal``, ``second_order``, ``three_stage``."""

from __future__ import annotations

import numpy as np

from hydrohex.blocks.registry import Valve, register
from hydrohex.core import stable_identity
from hydrohex.hydraulics import valves as hv
from hydrohex.parameters.valves import pack_second_order, pack_three_stage


def _section(machine, name: str):
    from hydrohex.parameters import ParameterError

    value = getattr(machine, name, None)
    if value is None:
        raise ParameterError(f"[{name}]: missing section (the valve needs it)")
    return value


def _second_order_null(params, p_s: float, p_t: float) -> np.ndarray:
    x = np.zeros(hv.N_SECOND_ORDER)
    hv.second_order_null_state(params, x)
    return x


def _three_stage_null(params, p_s: float, p_t: float) -> np.ndarray:
    x = np.zeros(hv.N_THREE_STAGE)
    hv.three_stage_null_state(p_s, p_t, params, x)
    return x


IDEAL = register(Valve(
    name="ideal", description="x_m = clip(u) x_max, no dynamics",
    derivatives=hv.ideal_block_derivatives, spool_position=hv.ideal_block_spool_position,
    n_states=0,
    pack=lambda machine: hv.IdealParams(float(_section(machine, "main_spool").stroke_max_m)),
    null_state=lambda params, p_s, p_t: np.zeros(0), sections=("main_spool",),
    pack_section=lambda section: hv.IdealParams(float(section.rated_spool_stroke_m))))

SECOND_ORDER = register(Valve(
    name="second_order",
    description="second order with rate limit and stroke stop (150 Hz, −90°)",
    derivatives=hv.second_order_block_derivatives,
    spool_position=hv.second_order_spool_position, n_states=hv.N_SECOND_ORDER,
    pack=lambda machine: pack_second_order(_section(machine, "second_order_valve")),
    null_state=_second_order_null, sections=("second_order_valve",),
    pack_section=pack_second_order, advance=hv.second_order_advance))

THREE_STAGE = register(Valve(
    name="three_stage",
    description="the physical three-stage valve of thesis eq. 3.11–3.22",
    derivatives=hv.three_stage_block_derivatives,
    spool_position=hv.three_stage_spool_position, n_states=hv.N_THREE_STAGE,
    pack=lambda machine: pack_three_stage(_section(machine, "three_stage_valve")),
    null_state=_three_stage_null, sections=("three_stage_valve",),
    pack_section=pack_three_stage))

stable_identity(hv.tabulated_rates)  # its RK4 is built by analysis.valve_response
