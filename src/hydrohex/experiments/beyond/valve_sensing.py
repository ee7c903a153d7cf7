"""Beyond the thesis: the pressure sensed at the valve (see :mod:`hydrohex.experiments.beyond`).

The thesis's sensors are in the valve (§2.4.2), the lines between them and the chambers
(§3.2.1). With them the model's INDI (the thesis's H_t) and CdP oscillate at the line mode
(:mod:`hydrohex.analysis.inner_loop` derives why), so the reproduction senses in the
chamber. ``indi_notch`` (:mod:`hydrohex.control.line_notch`) is the thesis's INDI with a
notch at each line mode on both measurements, synchronised as H_t is.

* B5a — the line band, M3's runs (§4.4.2: profile 2 into its circle, the last second
  analysed), P_L in the chamber or at the valve; an oscillation that starts in the lead-in,
  at rest, where the valve's port conductance is least
  (:func:`~hydrohex.analysis.inner_loop.inner_loop`'s ``opening``), carries on.
* B5b — F2 and F6 with the pressure at the valve: profile 2, Φ_n ×1.0 and ×1.5, INDI and
  CdP with the notch (``cdp_notch``) at the valve beside the thesis's INDI and CdP in the
  chamber.

Every run takes the frequency-dependent line friction (srs.toml ``[line]``:
``friction_model = "frequency_dependent"``, the exact laminar DC resistance): with the
pressure at the valve a force controller regulates the lines' flow-dependent drop into
the force, and the default pole-matched modes carry 9.3 × the laminar DC resistance (2 bar
at the rated flow instead of 0.21). B5b's last two levels show what that artefact does.

Oscillation amplitudes are of the chamber's P_L (M3's metric); the findings show beside
them the amplitude in the signal the inner loop measured (the port's, with the sensors at
the valve; ``oscillation_sensed_*``).

Claims (this project's, from the linear analysis and the synchronisation rule, stated
before the runs): the oscillation of the thesis's INDI and CdP at the valve above 5 bar at
200–260 Hz, and below 5 % of it with the notch (CdP's misses in the circle: 4.4 bar at
227 Hz — the moving jacks' open valves damp it, as the opening analysis says; at rest it
is above 5 bar, tests/hydraulics/test_line_sensing.py); at the valve, with the notch, INDI's force
error within 10 % of chamber-side INDI's and its growth at Φ_n ×1.5 within 10 % of
chamber-side INDI's growth (the notch's DC delay, 0.8 ms, adds about a tenth to H_t's and
the valve's 7.9 ms in the α τ ḋ leak, :mod:`hydrohex.control.estimators` eq. 1); the
thesis's own F2 and F6 criteria for the CdP, with both controllers notched at the valve.
"""

from __future__ import annotations

from hydrohex.experiments.definitions import (
    PROFILE2,
    QUICK2,
    Experiment,
    Finding,
    _m,
    _ratio,
    _values,
)

FDF = {"line.friction_model": "frequency_dependent"}


def _at(where: str, **line) -> dict:
    return {"params_set": {**FDF, **line, "sensors.pressure_sensor_location": where}}


#: M3's runs (§4.4.2): profile 2 into its circle, recorded at the inner rate
M3_RUNS = {**PROFILE2, "duration_s": 17.0, "metrics_start_s": 16.0, "record_period_s": 2e-4,
           "oscillation": True}

B5A = Experiment(
    "B5a", "Pressure sensed at the valve: the line band with and without the synchronised "
           "notch", "§4.4.2",
    M3_RUNS,
    {"INDI, chamber": {"inner_controller": "indi", **_at("chamber")},
     "INDI (H_t), valve": {"inner_controller": "indi", **_at("valve")},
     "CdP, valve": {"inner_controller": "cdp", **_at("valve")},
     "INDI + notch, valve": {"inner_controller": "indi_notch", **_at("valve")},
     "CdP + notch, valve": {"inner_controller": "cdp_notch", **_at("valve")}},
    (*(Finding(f"the thesis's {name} oscillates at the line mode with the pressure at the "
               "valve",
               f"{name}, valve above 5 bar at 200–260 Hz",
               lambda t, k=f"{name}, valve": f"{_m(t, k, 'oscillation_amplitude') / 1e5:.1f} "
                                             f"bar at {_m(t, k, 'oscillation_hz'):.0f} Hz "
                                             "(at the sensors "
                                             f"{_m(t, k, 'oscillation_sensed_amplitude') / 1e5:.1f}"
                                             " bar)",
               lambda t, k=f"{name}, valve": _m(t, k, "oscillation_amplitude") > 5e5
               and 200 <= _m(t, k, "oscillation_hz") <= 260,
               source="hydrohex.analysis.inner_loop: unstable at 230–255 Hz at null (the port "
                      "pressure is inertive below the line mode); the thesis (§4.4.2, l. 1404) "
                      "finds H_t enough on its machine, and ran CdP on these sensors")
       for name in ("INDI (H_t)", "CdP")),
     *(Finding(f"a notch at the line mode on the measurements, synchronised, removes it: "
               f"{name}",
               f"{name} + notch, valve below 5 % of INDI (H_t), valve",
               lambda t, k=f"{name} + notch, valve": ", ".join(
                   f"{lv} {_m(t, lv, 'oscillation_amplitude') / 1e5:.3g} bar"
                   for lv in (k, "INDI (H_t), valve")),
               lambda t, k=f"{name} + notch, valve": _m(t, k, "oscillation_amplitude")
               < 0.05 * _m(t, "INDI (H_t), valve", "oscillation_amplitude"),
               source="this project's claim: hydrohex.control.line_notch, the linearised loop "
                      "stable at every opening with 1 or 3 line modes")
       for name in ("INDI", "CdP"))),
    figure="load_pressure")

_PHI = {"1.0": 1.0, "1.5": 1.5}


def _growth(t, prefix: str) -> float:
    return _m(t, f"{prefix} Φ_n ×1.5", "force_error_rms") / _m(t, f"{prefix} Φ_n ×1.0",
                                                             "force_error_rms")


_B5B_LEVELS = {
    **{f"INDI, chamber Φ_n ×{k}": {"inner_controller": "indi", "flow_belief_scale": v,
                                   **_at("chamber")} for k, v in _PHI.items()},
    **{f"INDI + notch, valve Φ_n ×{k}": {"inner_controller": "indi_notch",
                                         "flow_belief_scale": v, **_at("valve")}
       for k, v in _PHI.items()},
    **{f"CdP, chamber Φ_n ×{k}": {"inner_controller": "cdp", "flow_belief_scale": v,
                                  **_at("chamber")} for k, v in _PHI.items()},
    **{f"CdP + notch, valve Φ_n ×{k}": {"inner_controller": "cdp_notch",
                                        "flow_belief_scale": v, **_at("valve")}
       for k, v in _PHI.items()},
    **{f"INDI + notch, valve, pole-matched line Φ_n ×{k}": {
        "inner_controller": "indi_notch", "flow_belief_scale": v,
        "params_set": {"sensors.pressure_sensor_location": "valve"}}
       for k, v in _PHI.items()},
}

B5B = Experiment(
    "B5b", "Pressure sensed at the valve: F2 and F6 with the synchronised notch", "§4.5.3",
    PROFILE2, _B5B_LEVELS,
    (Finding("at the valve, with the notch, INDI tracks as the thesis's INDI in the chamber",
             "INDI + notch, valve within 10 % of INDI, chamber at Φ_n ×1.0",
             _values("force_error_rms", ("INDI + notch, valve Φ_n ×1.0",
                                         "INDI, chamber Φ_n ×1.0")),
             lambda t: _m(t, "INDI + notch, valve Φ_n ×1.0", "force_error_rms")
             < 1.1 * _m(t, "INDI, chamber Φ_n ×1.0", "force_error_rms"),
             source="this project's claim: the notch cancels from the closed loop in the "
                    "derivative and u_0 paths (eq. 4.35 with N H_t); the lines' laminar drop "
                    "is small"),
     Finding("its sensitivity to Φ_n is the chamber-side INDI's and the notch's lag",
             "growth at Φ_n ×1.5 within 10 % of INDI, chamber's",
             lambda t: f"valve + notch {_growth(t, 'INDI + notch, valve'):.2f}×, chamber "
                       f"{_growth(t, 'INDI, chamber'):.2f}×",
             lambda t: _growth(t, "INDI + notch, valve")
             < 1.1 * _growth(t, "INDI, chamber"),
             source="this project's claim: the α τ ḋ leak (hydrohex.control.estimators eq. "
                    "1) with τ 7.9 ms + the notch's 0.8 ms"),
     Finding("F2 with the sensors at the valve: CdP + notch over 3× INDI + notch",
             "CdP + notch, valve over 3× INDI + notch, valve at Φ_n ×1.0",
             _values("force_error_rms", ("CdP + notch, valve Φ_n ×1.0",
                                         "INDI + notch, valve Φ_n ×1.0")),
             lambda t: _m(t, "CdP + notch, valve Φ_n ×1.0", "force_error_rms")
             > 3 * _m(t, "INDI + notch, valve Φ_n ×1.0", "force_error_rms"),
             source="the thesis's F2 criterion (§4.5.1, l. 1455) with the sensors where the "
                    "thesis has them (§2.4.2)"),
     Finding("F6 with the sensors at the valve: CdP + notch deteriorates",
             "CdP + notch, valve at Φ_n ×1.5 over 5× nominal",
             lambda t: f"{_growth(t, 'CdP + notch, valve'):.2f}× (chamber-side CdP "
                       f"{_growth(t, 'CdP, chamber'):.2f}×)",
             lambda t: _growth(t, "CdP + notch, valve") > 5,
             source="the thesis's F6 criterion (§4.5.3, l. 1530) with the sensors where the "
                    "thesis has them (§2.4.2)"),
     Finding("the pole-matched line's DC resistance (9.3 R) would be regulated into the "
             "force: a larger valve-side error",
             "INDI + notch, valve, pole-matched line over the frequency-dependent line's",
             _ratio("INDI + notch, valve, pole-matched line Φ_n ×1.0",
                    "INDI + notch, valve Φ_n ×1.0", "force_error_rms"),
             lambda t: _m(t, "INDI + notch, valve, pole-matched line Φ_n ×1.0",
                          "force_error_rms")
             > _m(t, "INDI + notch, valve Φ_n ×1.0", "force_error_rms"),
             source="srs.toml [line]: the pole-matched modes' DC resistance 7.9e7 Pa s/m³ "
                    "against the laminar 8.5e6; at the valve 2 R A_p q̇ of it is in P_L")),
    quick=QUICK2, figure="force_error")

EXPERIMENTS: tuple = (B5A, B5B)
