"""Beyond the thesis: online effectiveness adaptation (issue 13, item 1).

The inner block ``indi_adaptive`` (the practical INDI with a per-leg online scale θ̂ of Ĝ_A)
and the outer block ``indi_motion_adaptive`` (the joint-space INDI with an online estimate
of the platform mass), both from :mod:`hydrohex.control.adaptation`, against the thesis's
experiments they answer:

* B1a — F6 (believed Φ_n ×1.0 … ×1.5, profile 2): the target is INDI's force error at
  ×1.5 within 10 % of nominal, which the plain INDI misses (×1.29 in F6);
* B1b — INDI started at α = 0.3 (Ĝ_A = 0.3 G_A, unstable by eq. 4.16, which needs
  α > 0.5): converges and stays stable; the figure shows θ̂ of leg 1 over the run;
* B1c — O3 (believed platform mass −30 … +50 %, heave): within 10 % of nominal;
* B1d, B1e — F5's noise and bias and O5's pressure offsets and valve calibration with the
  adaptation on, judged by F5's and O5's criteria;
* B1f — F8 (heave, the identified Φ_n, believed Ĝ_A ×0.8 … ×1.5): the thesis's own claim
  (INDI equivalent at every level, ρ +3 %), which the plain INDI misses in our model
  (×0.81 / ×1.48, ρ ×0.88), judged with the adaptation on by F8's criteria (B1a's target
  carried to the experiment that states the same claim; stated after B1a, the runs made
  once to check the experiment).

Each finding states this project's target (issue 13) or the thesis's criterion it reuses;
a target that is not met stays a miss.
"""

from __future__ import annotations

from hydrohex.experiments.definitions import (
    HEAVE,
    PROFILE2,
    QUICK2,
    QUICK_HEAVE,
    Experiment,
    Finding,
    _m,
    _ratio,
    _values,
)

_ISSUE = "issue 13, item 1: "


def _inner(estimator: str = "rls", **settings) -> dict:
    return {"inner_controller": "indi_adaptive",
            "block_settings": {"indi_adaptive": {"estimator": estimator, **settings}}}


def _within(t, level: str, nominal: str, metric: str, fraction: float = 0.1) -> bool:
    return abs(_m(t, level, metric) / _m(t, nominal, metric) - 1) < fraction


_PHI = {"1.0": 1.0, "1.3": 1.3, "1.5": 1.5}
B1A = Experiment(
    "B1a", "F6 with online Ĝ_A adaptation: believed Φ_n ×1.0 … ×1.5", "§4.5.3",
    PROFILE2,
    {"INDI Φ_n ×1.0": {"inner_controller": "indi"},
     "INDI Φ_n ×1.5": {"inner_controller": "indi", "flow_belief_scale": 1.5},
     **{f"adaptive INDI (RLS) Φ_n ×{k}": {**_inner("rls"), "flow_belief_scale": v}
        for k, v in _PHI.items()},
     **{f"adaptive INDI (LMS) Φ_n ×{k}": {**_inner("lms"), "flow_belief_scale": v}
        for k, v in _PHI.items() if k != "1.3"},
     "adaptive INDI (RLS), load flow not removed, Φ_n ×1.5":
        {**_inner("rls", remove_load_flow=False), "flow_belief_scale": 1.5}},
    (Finding("the plain INDI misses F6's “equivalent to nominal” (×1.29 in the F6 run)",
             "plain INDI at ×1.5 over 10 % above nominal (the miss this item answers)",
             _ratio("INDI Φ_n ×1.5", "INDI Φ_n ×1.0", "force_error_rms"),
             lambda t: _m(t, "INDI Φ_n ×1.5", "force_error_rms")
             > 1.1 * _m(t, "INDI Φ_n ×1.0", "force_error_rms"),
             source="§4.5.3, l. 1530 (F6: “equivalent to the nominal case”)"),
     Finding("with RLS adaptation INDI's force error at Φ_n ×1.5 is within 10 % of nominal",
             "adaptive (RLS) ×1.5 within 10 % of adaptive (RLS) ×1.0",
             _ratio("adaptive INDI (RLS) Φ_n ×1.5", "adaptive INDI (RLS) Φ_n ×1.0",
                    "force_error_rms"),
             lambda t: _within(t, "adaptive INDI (RLS) Φ_n ×1.5",
                               "adaptive INDI (RLS) Φ_n ×1.0", "force_error_rms"),
             source=_ISSUE + "“F6 with adaptation within 10 % of nominal”"),
     Finding("… and with the normalised LMS", "adaptive (LMS) ×1.5 within 10 % of ×1.0",
             _ratio("adaptive INDI (LMS) Φ_n ×1.5", "adaptive INDI (LMS) Φ_n ×1.0",
                    "force_error_rms"),
             lambda t: _within(t, "adaptive INDI (LMS) Φ_n ×1.5",
                               "adaptive INDI (LMS) Φ_n ×1.0", "force_error_rms"),
             source=_ISSUE + "“bounded LMS and RLS with a forgetting factor”"),
     Finding("the adaptation costs nothing at nominal",
             "adaptive (RLS) ×1.0 within 10 % of the plain INDI ×1.0",
             _values("force_error_rms", ("INDI Φ_n ×1.0", "adaptive INDI (RLS) Φ_n ×1.0")),
             lambda t: _within(t, "adaptive INDI (RLS) Φ_n ×1.0", "INDI Φ_n ×1.0",
                               "force_error_rms"),
             source=_ISSUE + "a new block must not degrade the nominal case"),
     Finding("the load flow A_p q̇ must come out of the regression (module docstring of "
             "hydrohex.control.adaptation): Ṗ_L,f alone biases θ̂ low",
             "with the load flow kept, the error at ×1.5 over 1.1× the one with it removed",
             _ratio("adaptive INDI (RLS), load flow not removed, Φ_n ×1.5",
                    "adaptive INDI (RLS) Φ_n ×1.5", "force_error_rms"),
             lambda t: _m(t, "adaptive INDI (RLS), load flow not removed, Φ_n ×1.5",
                          "force_error_rms")
             > 1.1 * _m(t, "adaptive INDI (RLS) Φ_n ×1.5", "force_error_rms"),
             source=_ISSUE + "“the load-flow term A_p q̇ … as disturbance, which you can "
                    "remove with the model”")),
    quick=QUICK2, figure="force_error")

_THETA = {"diagnostic": "effectiveness_scale"}
B1B = Experiment(
    "B1b", "INDI started at α = 0.3 (Ĝ_A = 0.3 G_A), with and without adaptation", "§4.3.2",
    {**PROFILE2, "flow_belief_scale": 0.3},
    {"INDI α = 0.3": {"inner_controller": "indi"},
     "adaptive INDI (RLS) α = 0.3": _inner("rls", **_THETA),
     "adaptive INDI (LMS) α = 0.3": _inner("lms", **_THETA),
     "adaptive INDI (RLS) α = 1": {**_inner("rls", **_THETA), "flow_belief_scale": 1.0}},
    (Finding("α = 0.3 < 0.5 is unstable without adaptation (eq. 4.16): a limit cycle",
             "plain INDI at α = 0.3 over 10× the adaptive run at α = 1",
             _values("force_error_rms", ("INDI α = 0.3", "adaptive INDI (RLS) α = 1")),
             lambda t: _m(t, "INDI α = 0.3", "force_error_rms")
             > 10 * _m(t, "adaptive INDI (RLS) α = 1", "force_error_rms"),
             source="§4.3.2, l. 1255: “the stability condition … requires that α > 0.5”"),
     Finding("started at α = 0.3, the adaptive INDI converges and stays stable",
             "RLS and LMS at α = 0.3 within 10 % of the adaptive run at α = 1",
             _values("force_error_rms", ("adaptive INDI (RLS) α = 0.3",
                                         "adaptive INDI (LMS) α = 0.3",
                                         "adaptive INDI (RLS) α = 1")),
             lambda t: all(_within(t, f"adaptive INDI ({e}) α = 0.3",
                                   "adaptive INDI (RLS) α = 1", "force_error_rms")
                           for e in ("RLS", "LMS")),
             source=_ISSUE + "“INDI started at α = 0.3 … converges and stays stable”")),
    quick=QUICK2, figure="effectiveness_scale")

_MASS = {"−30 %": 0.7, "nominal": 1.0, "+50 %": 1.5}
_OUTER = {"plain": "indi", "adaptive (RLS)": "indi_motion_adaptive",
          "adaptive (LMS)": "indi_motion_adaptive"}


def _outer(kind: str) -> dict:
    out = {"outer_controller": _OUTER[kind]}
    if kind == "adaptive (LMS)":
        out["block_settings"] = {"indi_motion_adaptive": {"estimator": "lms"}}
    return out


B1C = Experiment(
    "B1c", "O3 with the adaptive outer INDI: believed platform mass −30 … +50 %", "§5.5.4",
    HEAVE,
    # O3's levels: offsets of the upper-platform model (3970 kg, §5.5.4, l. 1987)
    {f"dual INDI {c}, mass {k}": {**_outer(c), "mass_belief_scale": v * 3970 / 4000}
     for c in _OUTER for k, v in _MASS.items()},
    (*(Finding(f"with the {c} outer INDI the RMS z error at −30 % and +50 % is within "
               "10 % of nominal", "both ends within 10 % of its nominal",
               _values("z_error_rms_m", tuple(f"dual INDI {c}, mass {k}" for k in _MASS),
                       "{:.3f} mm", 1e3),
               lambda t, c=c: all(_within(t, f"dual INDI {c}, mass {k}",
                                          f"dual INDI {c}, mass nominal", "z_error_rms_m")
                                  for k in ("−30 %", "+50 %")),
               source=_ISSUE + "“O3's mass mismatch −30 … +50 % within 10 %”")
       for c in ("adaptive (RLS)", "adaptive (LMS)")),
     Finding("for comparison, the plain dual INDI (O3: within 30 %, thesis 0.42 → 0.56 mm)",
             "plain at both ends within 10 % of its nominal (not this item's target)",
             _values("z_error_rms_m", tuple(f"dual INDI plain, mass {k}" for k in _MASS),
                     "{:.3f} mm", 1e3),
             lambda t: all(_within(t, f"dual INDI plain, mass {k}",
                                   "dual INDI plain, mass nominal", "z_error_rms_m")
                           for k in ("−30 %", "+50 %")),
             source="§5.5.4, l. 1987")),
    quick=QUICK_HEAVE, figure="z_error")

B1D = Experiment(
    "B1d", "F5 with adaptation: pressure noise ×10 and a 0.01 bias", "§4.5.2",
    PROFILE2,
    {"adaptive INDI": _inner("rls"),
     "adaptive INDI, noise ×10": {**_inner("rls"), "noise_variance_scale": 10.0},
     "adaptive INDI, bias 0.01": {**_inner("rls"), "pressure_bias_fraction": 0.01},
     "adaptive INDI (LMS), noise ×10": {**_inner("lms"), "noise_variance_scale": 10.0},
     "CdP": {"inner_controller": "cdp"}},
    (Finding("a bias shifts INDI's error by a constant, with the adaptation on",
             "mean error of leg 1 shifted by −0.01 (±20 %), F5's criterion",
             lambda t: f"{_m(t, 'adaptive INDI, bias 0.01', 'force_error_mean_leg1') - _m(t, 'adaptive INDI', 'force_error_mean_leg1'):+.4f}",  # noqa: E501
             lambda t: abs((_m(t, "adaptive INDI, bias 0.01", "force_error_mean_leg1")
                            - _m(t, "adaptive INDI", "force_error_mean_leg1")) / -0.01 - 1)
             < 0.2,
             source="§4.5.2, l. 1498: “The influence of bias on the INDI control error is a "
                    "linear shift along the vertical axis.”"),
     Finding("with ten times the noise the adaptive INDI still tracks",
             "RLS and LMS with noise ×10 below CdP, F5's criterion",
             _values("force_error_rms", ("adaptive INDI, noise ×10",
                                         "adaptive INDI (LMS), noise ×10", "CdP")),
             lambda t: max(_m(t, "adaptive INDI, noise ×10", "force_error_rms"),
                           _m(t, "adaptive INDI (LMS), noise ×10", "force_error_rms"))
             < _m(t, "CdP", "force_error_rms"),
             source="§4.5.2, l. 1498 (Fig. 4.15: INDI still tracks)")),
    quick=QUICK2, figure="force_error")

_BOTH = {"outer_controller": "indi_motion_adaptive", "inner_controller": "indi_adaptive"}
_HOLD = {"profile": "hold", "profile_kwargs": {"duration_s": 5.0}, "duration_s": 5.0,
         "metrics_start_s": 3.0, "spool_bias_m": 2e-5}
B1E = Experiment(
    "B1e", "O5 with both loops adaptive: pressure offsets and the valve calibration",
    "§5.4.1, §5.5.2",
    {**HEAVE, **_BOTH},
    {"adaptive dual INDI": {},
     "adaptive dual INDI, pressure offsets ≤ 30 %": {"pressure_offsets_random_fraction": 0.3},
     "spool offset 20 µm": _HOLD,
     "spool offset 20 µm, calibrated": {**_HOLD, "calibrate_valves": True}},
    (Finding("random constant pressure offsets up to 30 %: no response, adaptation on",
             "leg error within 5 %, O5's criterion",
             _ratio("adaptive dual INDI, pressure offsets ≤ 30 %", "adaptive dual INDI",
                    "leg_error_rms_m"),
             lambda t: _within(t, "adaptive dual INDI, pressure offsets ≤ 30 %",
                               "adaptive dual INDI", "leg_error_rms_m", 0.05),
             source="§5.5.2, l. 1957: “the proposed control system has no response to the "
                    "pressure measurement bias”"),
     Finding("a valve offset gives a stationary error; calibrated, about 1e-5 m",
             "over 1 mm before, below 1e-4 m after, O5's criterion",
             _values("leg_error_max_m", ("spool offset 20 µm",
                                         "spool offset 20 µm, calibrated"), "{:.2e} m"),
             lambda t: _m(t, "spool offset 20 µm", "leg_error_max_m") > 1e-3
             and _m(t, "spool offset 20 µm, calibrated", "leg_error_max_m") < 1e-4,
             source="§5.5.2, l. 1957: “… immediately minimized to the magnitude of 10⁻⁵ m "
                    "when the calibration is finished properly.”")),
    quick={"duration_s": 10.0, "metrics_start_s": 4.0}, figure="leg_error")

_G = {"0.8": 0.8, "1.0": 1.0, "1.5": 1.5}
_F8_SOURCE = ("§4.6.2, l. 1576: “The INDI shows equivalent performance at each condition, "
              "with an RMS of around 0.003”")
B1F = Experiment(
    "B1f", "F8 with online Ĝ_A adaptation: heave, believed Ĝ_A −20 … +50 %", "§4.6.2",
    # as F8: the SRS's Φ_n identified off-line (§4.6.1, l. 1546), the scales on top of it
    {**HEAVE, "hydraulic_belief": "identified"},
    {**{f"INDI Ĝ ×{k}": {"inner_controller": "indi", "flow_belief_scale": v}
        for k, v in _G.items()},
     **{f"adaptive INDI (RLS) Ĝ ×{k}": {**_inner("rls"), "flow_belief_scale": v}
        for k, v in _G.items()}},
    (Finding("the plain INDI misses F8's “equivalent performance at each condition” (×0.81 "
             "and ×1.48 in the F8 run)",
             "plain INDI at −20 % or +50 % over 10 % off nominal (the miss answered here)",
             lambda t: f"{_ratio('INDI Ĝ ×0.8', 'INDI Ĝ ×1.0', 'force_error_rms')(t)} and "
                       f"{_ratio('INDI Ĝ ×1.5', 'INDI Ĝ ×1.0', 'force_error_rms')(t)}",
             lambda t: not all(_within(t, f"INDI Ĝ ×{k}", "INDI Ĝ ×1.0", "force_error_rms")
                               for k in ("0.8", "1.5")),
             source=_F8_SOURCE),
     Finding("with RLS adaptation INDI's force error at −20 % and +50 % is within 10 % of "
             "nominal (F8's criterion)",
             "adaptive (RLS) ×0.8 and ×1.5 within 10 % of adaptive (RLS) ×1.0",
             lambda t: " and ".join(
                 _ratio(f"adaptive INDI (RLS) Ĝ ×{k}", "adaptive INDI (RLS) Ĝ ×1.0",
                        "force_error_rms")(t) for k in ("0.8", "1.5"))
             + f" ({_values('force_error_rms', ('adaptive INDI (RLS) Ĝ ×1.0',))(t)})",
             lambda t: all(_within(t, f"adaptive INDI (RLS) Ĝ ×{k}",
                                   "adaptive INDI (RLS) Ĝ ×1.0", "force_error_rms")
                           for k in ("0.8", "1.5")),
             source=_F8_SOURCE),
     Finding("… and ρ = max|e|/max|q̇| at +50 % within 10 % of nominal (Table 4.1's +3 %)",
             "adaptive (RLS) ρ at ×1.5 within 10 % of ×1.0",
             lambda t: f"{_values('rho_s', ('adaptive INDI (RLS) Ĝ ×1.0', 'adaptive INDI (RLS) Ĝ ×1.5'), '{:.5f} s')(t)} "  # noqa: E501
                       f"({_ratio('adaptive INDI (RLS) Ĝ ×1.5', 'adaptive INDI (RLS) Ĝ ×1.0', 'rho_s')(t)})",  # noqa: E501
             lambda t: _within(t, "adaptive INDI (RLS) Ĝ ×1.5", "adaptive INDI (RLS) Ĝ ×1.0",
                               "rho_s"),
             source="§4.6.2, Table 4.1, l. 1573–1574: “INDI nominal 0.0035 …; INDI 50% "
                    "mismatch 0.0036”")),
    quick=QUICK_HEAVE, figure="force_error")

EXPERIMENTS: tuple = (B1A, B1B, B1C, B1D, B1E, B1F)
