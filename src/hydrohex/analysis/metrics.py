"""Metrics of a run, as the thesis reports them.

Every function takes a run's ``xarray.Dataset`` (from :func:`hydrohex.simulation.simulate`)
and returns plain floats. ``start_s`` leaves out the start (lead-in, transients).

What a metric needs beyond the signals comes from the dataset itself, or from the run's
scenario or machine when given: the force scale A_p P_s is the dataset's ``force_scale_n``
attribute (the scenario's machine's A_p (P_s − P_r) otherwise), and the Cartesian pose is
reconstructed from the jack lengths by forward kinematics with the machine's geometry —
or, without a machine, is the recorded pose, which is what the forward kinematics of the
recorded jack lengths returns (to 1e-15 m). :func:`tracking` gives them all at once::

    ds = simulate(scn)
    tracking(ds, start_s=2.0)        # or tracking(ds, scn, start_s=2.0)
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from hydrohex.mechanics import forward_kinematics_series


def _after(ds: xr.Dataset, name: str, start_s: float) -> np.ndarray:
    return ds[name].sel(time=slice(start_s, None)).values


def force_scale_n(ds: xr.Dataset | None = None, source=None) -> float:
    """A_p (P_s − P_r) (N), the thesis's force normalisation (§4.5.1): of ``source`` (a
    :class:`~hydrohex.simulation.Scenario` or its machine) when given, else the dataset's
    ``force_scale_n`` attribute."""
    machine = _machine_of(source)
    if machine is not None:
        if machine.actuator is None or machine.supply is None:
            raise ValueError(f"machine {machine.name!r}: has no [actuator] and [supply] "
                             "sections (no force scale A_p P_s)")
        return float(machine.actuator.piston_area_m2 * (machine.supply.supply_pressure_pa
                                                        - machine.supply.return_pressure_pa))
    if ds is not None and "force_scale_n" in ds.attrs:
        return float(ds.attrs["force_scale_n"])
    raise ValueError("the force scale A_p P_s: the dataset has no force_scale_n attribute "
                     "(force-source legs, or written by an older hydrohex); pass the "
                     "scenario or the machine")


def _machine_of(source):
    """The machine of a scenario, a machine itself, or None."""
    if source is None:
        return None
    if hasattr(source, "machine") and hasattr(source, "trajectory"):  # a Scenario
        return source.machine
    if hasattr(source, "geometry") and hasattr(source, "stroke"):  # MachineParameters
        return source
    raise TypeError(f"expected a Scenario or MachineParameters, got {type(source).__name__}")


def force_errors(ds: xr.Dataset, scale_n: float | None = None, start_s: float = 0.0, *,
                 scenario=None, machine=None) -> dict:
    """(F − F_ref) / ``scale_n``, ``scale_n`` = A_p P_s: the RMS per leg averaged over the
    legs (the thesis's "average RMS", §4.5.1), RMS and signed mean of leg 1, and the
    maximum over all legs.

    Without ``scale_n`` the scale is :func:`force_scale_n` of the ``scenario`` or
    ``machine``, or of the dataset."""
    if scale_n is None:
        scale_n = force_scale_n(ds, scenario if scenario is not None else machine)
    e = (_after(ds, "force", start_s) - _after(ds, "force_ref", start_s)) / scale_n
    rms = np.sqrt(np.mean(e ** 2, axis=0))
    return {"force_error_rms": float(rms.mean()), "force_error_rms_leg1": float(rms[0]),
            "force_error_max": float(np.abs(e).max()),
            "force_error_mean_leg1": float(e[:, 0].mean())}


def leg_errors(ds: xr.Dataset, start_s: float = 0.0) -> dict:
    """Jack position errors q − q_d (m): RMS over all legs and the maximum."""
    e = _after(ds, "jack_length", start_s) - _after(ds, "jack_length_ref", start_s)
    return {"leg_error_rms_m": float(np.sqrt(np.mean(e ** 2))),
            "leg_error_max_m": float(np.abs(e).max())}


def cartesian_errors(ds: xr.Dataset, mech=None, start_s: float = 0.0) -> dict:
    """Pose errors with the pose reconstructed from the jack lengths by forward kinematics,
    as on the SRS (§5.5.3): RMS and maximum z, maximum position (3-D) and horizontal (x-y)
    error, maximum pitch and maximum attitude error.

    ``mech``: the packed mechanics (:func:`~hydrohex.parameters.pack_mechanics`), the
    machine or the scenario; None takes the recorded pose (what the forward kinematics of
    the recorded jack lengths returns)."""
    pose = _pose(ds, mech, start_s)
    e = pose - np.hstack([_after(ds, "position_ref", start_s),
                          _after(ds, "attitude_ref", start_s)])
    return {"z_error_rms_m": float(np.sqrt(np.mean(e[:, 2] ** 2))),
            "z_error_max_m": float(np.abs(e[:, 2]).max()),
            "position_error_max_m": float(np.linalg.norm(e[:, :3], axis=1).max()),
            "horizontal_error_max_m": float(np.linalg.norm(e[:, :2], axis=1).max()),
            "pitch_error_max_rad": float(np.abs(e[:, 4]).max()),
            "attitude_error_max_rad": float(np.abs(e[:, 3:]).max())}


def _pose(ds: xr.Dataset, mech, start_s: float) -> np.ndarray:
    if mech is None:
        return np.hstack([_after(ds, "position", start_s), _after(ds, "attitude", start_s)])
    if not hasattr(mech, "upper"):  # a scenario or a machine, not a MechParams
        from hydrohex.parameters import pack_mechanics

        mech = pack_mechanics(_machine_of(mech))
    return forward_kinematics_series(_after(ds, "jack_length", start_s), mech)


def tracking(ds: xr.Dataset, scenario=None, *, machine=None, start_s: float = 0.0) -> dict:
    """Every tracking metric of a run at once, from ``start_s`` on: the force errors
    (:func:`force_errors`, hydraulic legs only), the leg errors (:func:`leg_errors`), the
    Cartesian errors (:func:`cartesian_errors`) and ρ (:func:`rho`).

    ``scenario`` (or ``machine``) is the run's, for the force scale and the forward
    kinematics; without it they come from the dataset (its ``force_scale_n``, its pose).
    """
    source = scenario if scenario is not None else machine
    _machine_of(source)  # a wrong kind of source, at once
    out = {}
    if "load_pressure" in ds:  # hydraulic legs
        out.update(force_errors(ds, start_s=start_s, machine=_machine_of(source)))
    out.update(leg_errors(ds, start_s))
    out.update(cartesian_errors(ds, source, start_s))
    out["rho_s"] = rho(ds, start_s)
    return out


def rho(ds: xr.Dataset, start_s: float = 0.0) -> float:
    """ρ = max |e| / max |q̇| (s) over all legs, thesis eq. 4.38 (Table 4.1): the position
    error relative to the speed, comparable between machines and manoeuvres. NaN for a
    manoeuvre without motion (the reference's jacks below 1 mm/s: a hold), where the ratio
    would be the error over the noise of q̇."""
    if np.abs(_after(ds, "jack_velocity_ref", start_s)).max() < 1e-3:
        return float("nan")
    e = _after(ds, "jack_length", start_s) - _after(ds, "jack_length_ref", start_s)
    return float(np.abs(e).max() / np.abs(_after(ds, "jack_velocity", start_s)).max())


def perturbation_ratio(ds: xr.Dataset, belief, neutral_length_m: float,
                       start_s: float = 0.0) -> dict:
    """F3 (§4.5.2): RMS of the perturbation δ of eq. 4.30 — the part of each one-sample
    change of Ṗ_L that Ĝ_A Δu (eq. 4.31, the controller's belief) does not explain — and of
    the pseudo-control v. Needs a run recorded at the inner-loop period."""
    period = float(ds.time[1] - ds.time[0])
    b = belief
    p_l = _after(ds, "load_pressure", start_s)
    u = _after(ds, "spool_position", start_s) / b.spool_stroke_m
    q = _after(ds, "jack_length", start_s) - neutral_length_m
    g = 2 * b.oil_stiffness(q) * b.flow_nominal_m3_s * np.sqrt(  # eq. 4.31
        np.clip(1 - np.sign(u) * p_l / b.supply_pressure_pa, 0, None))
    p_dot = np.diff(p_l, axis=0) / period  # over each sample interval
    # Ṗ_L over [k+1, k+2] minus over [k, k+1]; the spool moved by (u_{k+2} − u_k)/2 between
    # the two intervals' mid-points
    delta = np.diff(p_dot, axis=0) - g[1:-1] * 0.5 * (u[2:] - u[:-2])
    v = _after(ds, "pseudo_control", start_s)
    return {"delta_rms_pa_s": float(np.sqrt(np.mean(delta ** 2))),
            "pseudo_control_rms_pa_s": float(np.sqrt(np.mean(v ** 2)))}


def dominant_frequency(ds: xr.Dataset, name: str = "load_pressure", leg: int = 0,
                       start_s: float = 0.0, above_hz: float = 50.0) -> dict:
    """Frequency (Hz) and amplitude of the largest spectral line of ``name`` (leg ``leg``)
    above ``above_hz``: the self-sustained oscillation of M3 (§4.4.2)."""
    x = _after(ds, name, start_s)[:, leg]
    period = float(ds.time[1] - ds.time[0])
    freqs = np.fft.rfftfreq(x.size, period)
    amplitude = np.abs(np.fft.rfft(x - x.mean())) * 2 / x.size
    band = freqs > above_hz
    k = np.argmax(amplitude[band])
    return {"oscillation_hz": float(freqs[band][k]),
            "oscillation_amplitude": float(amplitude[band][k])}
