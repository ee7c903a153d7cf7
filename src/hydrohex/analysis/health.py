"""Run health: what went wrong in a run that finished.

A run that does not diverge can still be a bad run: a jack in its end-stop buffer,
cavitating chambers, a supply below the return line, a valve at its stops most of the
time, a loop in a limit cycle. :func:`assess` finds these in a run's dataset (the engine's
counters and the record) and returns the events and counters as flat columns and a list
of warnings; :func:`hydrohex.simulation.simulate` stores both in every dataset
(``health_*`` attributes, ``health_warnings``), the metrics and the sweep rows carry the
columns, and the CLI prints the warnings (``--strict`` makes them an error).

Thresholds (each a property of the run, not of one experiment):

- **valve saturation**: the share of recorded samples with |u| ≥ 0.999 (the valve's rated
  opening), warned above :data:`SATURATION_WARN` = 5 % on any leg;
- **oscillation**: in the last :data:`WINDOW_S` = 1 s (at most half the run) the force
  error (F − F_ref)/(A_p P_s) is searched above :data:`OSCILLATION_MIN_HZ` = 5 Hz (above
  every reference of the thesis, whose fastest is 2 Hz) for a spectral line of amplitude
  ≥ :data:`OSCILLATION_WARN` = 2 % (ten times the thesis's nominal INDI force-tracking
  RMS of 0.2–0.35 %, Fig. 4.10) that the reference does not contain (the error's line at
  least twice the reference's at that frequency): a limit cycle. The same band's RMS
  (a zero-phase high-pass) growing by more than ×2 per second from the window's first to
  its last quarter, to ≥ 1 %, is a growing oscillation (``limit_cycle_growth``: the
  factor per second).
- end-stop contact, cavitation, supply below return and a supervisor trip are warned
  whenever they happen.
"""

from __future__ import annotations

import math

import numpy as np

SATURATION_LEVEL = 0.999
SATURATION_WARN = 0.05
WINDOW_S = 1.0
OSCILLATION_MIN_HZ = 5.0
OSCILLATION_WARN = 0.02
GROWTH_WARN = 2.0

#: the flat columns of :func:`assess`, in order (NaN: did not happen / not measured)
COLUMNS = ("health_warnings", "end_stop_legs", "end_stop_first_s", "end_stop_first_leg",
           "end_stop_impact_m_s", "end_stop_depth_max_m", "end_stop_time_max_s",
           "cavitation_count", "cavitation_first_s", "cavitation_first_leg",
           "supply_below_return_s", "valve_saturation_share_max", "limit_cycle_hz",
           "limit_cycle_amplitude", "limit_cycle_growth", "supervisor_trip_s",
           "supervisor_reason")


def _high_pass(x: np.ndarray, width: int) -> np.ndarray:
    """``x`` less its centred moving average over ``width`` samples applied twice (a
    triangular window whose first zero is at 1/(width T)); the samples where the window
    fits (``2 (width − 1)`` fewer)."""
    low, lag = x, 0
    for _ in range(2):
        c = np.cumsum(np.vstack([np.zeros((1, low.shape[1])), low]), axis=0)
        low = (c[width:] - c[:-width]) / width
        lag += (width - 1) / 2
    start = round(lag)
    return x[start:start + low.shape[0]] - low


def _oscillation(t: np.ndarray, error: np.ndarray, reference: np.ndarray) -> dict:
    """The strongest self-generated spectral line of ``error`` (time × legs) above
    :data:`OSCILLATION_MIN_HZ` in the run's last window, and the growth of that band."""
    out = {"limit_cycle_hz": math.nan, "limit_cycle_amplitude": 0.0,
           "limit_cycle_growth": math.nan}
    if t.size < 64:
        return out
    period = float(t[1] - t[0])
    n = min(round(WINDOW_S / period), t.size // 2)
    if n < 64 or 1.0 / (2 * period) <= OSCILLATION_MIN_HZ:
        return out
    e, r = error[-n:], reference[-n:]
    e = e - e.mean(axis=0)
    r = r - r.mean(axis=0)
    window = np.hanning(n)[:, None]
    freqs = np.fft.rfftfreq(n, period)
    amp_e = np.abs(np.fft.rfft(e * window, axis=0)) * 2 / window.sum()
    amp_r = np.abs(np.fft.rfft(r * window, axis=0)) * 2 / window.sum()
    band = freqs >= OSCILLATION_MIN_HZ
    # a line: a local maximum of the error's spectrum (not the slope of a slow error's
    # spectrum at the band's lower edge) that the reference does not have
    peak = np.zeros_like(amp_e, dtype=bool)
    peak[1:-1] = (amp_e[1:-1] > amp_e[:-2]) & (amp_e[1:-1] >= amp_e[2:])
    peak[-1] = amp_e[-1] > amp_e[-2]  # at the Nyquist frequency: a sample-rate cycle
    own = np.where(peak & (amp_e > 2 * amp_r) & band[:, None], amp_e, 0.0)
    k, leg = np.unravel_index(np.argmax(own), own.shape)
    if own[k, leg] > 0:
        out["limit_cycle_hz"] = float(freqs[k])
        out["limit_cycle_amplitude"] = float(own[k, leg])
    # growth of the band's RMS over the window, first vs last quarter of a zero-phase
    # high-pass (FFT masking would wrap the growing end onto the start; scipy.signal would
    # cost every run 0.75 s of import)
    high = _high_pass(e, max(2, round(1.0 / (OSCILLATION_MIN_HZ * period))))
    q = high.shape[0] // 4
    if q < 16:  # a window too short for the high-pass: no growth to speak of
        return out
    first, last = np.sqrt(np.mean(high[:q] ** 2)), np.sqrt(np.mean(high[-q:] ** 2))
    spacing = (high.shape[0] - q) * period  # between the two quarters' centres
    out["limit_cycle_growth"] = float((last / first) ** (1.0 / spacing)) if first > 0 \
        else math.nan
    out["_band_rms_last"] = float(last)
    return out


def assess(ds, force_scale_n: float, trip: dict | None = None,
           return_pressure_pa: float | None = None) -> tuple[dict, list[str]]:
    """The run's health columns (:data:`COLUMNS`) and its warnings.

    ``ds`` a run's dataset (the hexapod's, time × leg, or the rig's, time only);
    ``force_scale_n`` A_p P_s for the force error; ``trip`` the supervisor's event;
    ``return_pressure_pa`` the return line's pressure (for the supply check).
    """
    nan = math.nan
    cols: dict = dict.fromkeys(COLUMNS, nan)
    cols.update(health_warnings=0, supervisor_reason="")
    warnings: list[str] = []
    legs = "leg" in ds.dims
    if "end_stop_first_contact" in ds:
        first = ds["end_stop_first_contact"].values
        hit = np.flatnonzero(first >= 0)
        cols["end_stop_legs"] = int(hit.size)
        cols["end_stop_depth_max_m"] = float(ds["end_stop_depth"].max())
        cols["end_stop_time_max_s"] = float(ds["end_stop_time"].max())
        if hit.size:
            k = hit[np.argmin(first[hit])]
            v = float(ds["end_stop_impact_velocity"].values[k])
            cols.update(end_stop_first_s=float(first[k]), end_stop_first_leg=int(k + 1),
                        end_stop_impact_m_s=v)
            times = ", ".join(f"leg {j + 1} {ds['end_stop_time'].values[j]:.3g} s"
                              for j in hit)
            warnings.append(
                f"end stop: leg {k + 1} entered its buffer at t = {first[k]:.3f} s at "
                f"{abs(v):.3g} m/s; {hit.size} leg(s) reached a buffer, deepest "
                f"{cols['end_stop_depth_max_m'] * 1e3:.1f} mm; time in buffer {times}")
    if "cavitation_count" in ds:
        count = ds["cavitation_count"].values
        cols["cavitation_count"] = int(count.sum())
        if count.sum() > 0:
            first = ds["cavitation_first"].values
            hit = np.flatnonzero(first >= 0)
            k = hit[np.argmin(first[hit])] if hit.size else int(np.argmax(count))
            cols.update(cavitation_first_s=float(first[k]) if hit.size else nan,
                        cavitation_first_leg=int(k + 1))
            warnings.append(
                f"cavitation: {int(count.sum()):,} chamber pressures floored at the vapour "
                f"pressure, first on leg {k + 1} at t = {cols['cavitation_first_s']:.3f} s")
    if "supply_pressure" in ds and return_pressure_pa is not None:
        below = np.flatnonzero(ds["supply_pressure"].values < return_pressure_pa)
        if below.size:
            cols["supply_below_return_s"] = float(ds.time.values[below[0]])
            warnings.append(f"supply: below the return pressure ({return_pressure_pa / 1e5:g} "
                            f"bar) from t = {cols['supply_below_return_s']:.3f} s")
    if "valve_command" in ds:
        u = np.abs(ds["valve_command"].values)
        share = np.mean(u >= SATURATION_LEVEL, axis=0)
        share = np.atleast_1d(share)
        cols["valve_saturation_share_max"] = float(share.max())
        if share.max() > SATURATION_WARN:
            k = int(np.argmax(share))
            where = f" on leg {k + 1}" if legs else ""
            warnings.append(f"valve saturation: at its stops {share.max():.0%} of the "
                            f"time{where} (warned above {SATURATION_WARN:.0%})")
    if "force" in ds and "force_ref" in ds and force_scale_n > 0:
        f = ds["force"].values
        f_ref = ds["force_ref"].values
        ok = np.all(np.isfinite(f), axis=tuple(range(1, f.ndim))) & \
            np.all(np.isfinite(f_ref), axis=tuple(range(1, f.ndim)))
        t = ds.time.values[ok]
        error = ((f - f_ref) / force_scale_n)[ok].reshape(t.size, -1)
        osc = _oscillation(t, error, (f_ref / force_scale_n)[ok].reshape(t.size, -1))
        last = osc.pop("_band_rms_last", 0.0)
        cols.update(osc)
        if osc["limit_cycle_amplitude"] >= OSCILLATION_WARN:
            warnings.append(f"oscillation: a limit cycle at {osc['limit_cycle_hz']:.1f} Hz "
                            f"of {osc['limit_cycle_amplitude']:.1%} of A_p P_s in the "
                            "force error at the end of the run")
        elif osc["limit_cycle_growth"] > GROWTH_WARN and last >= OSCILLATION_WARN / 2:
            warnings.append(f"oscillation: growing ×{osc['limit_cycle_growth']:.1f} per "
                            "second at the end of the run (force error above "
                            f"{OSCILLATION_MIN_HZ:g} Hz)")
    if trip is not None:
        cols.update(supervisor_trip_s=trip["time_s"], supervisor_reason=trip["reason"])
        leg = f" on leg {trip['leg']}" if trip.get("leg") else ""
        signal = f" ({trip['signal']})" if trip.get("signal") else ""
        warnings.append(f"supervisor: tripped at t = {trip['time_s']:.4f} s on "
                        f"{trip['reason']}{leg}{signal}; it settled the platform")
    cols["health_warnings"] = len(warnings)
    return cols, warnings


def store(ds, cols: dict, warnings: list[str]) -> None:
    """Write the health columns and warnings into the dataset's attributes (netCDF-safe)."""
    for key, value in cols.items():
        name = key if key.startswith("health_") else f"health_{key}"
        if isinstance(value, str):
            ds.attrs[name] = value
        elif value is not None and not (isinstance(value, float) and math.isnan(value)):
            ds.attrs[name] = value
    ds.attrs["health_warning_text"] = "\n".join(warnings)


def of(ds) -> tuple[dict, list[str]]:
    """The health columns and warnings stored in a dataset (NaN for what did not happen)."""
    cols = {}
    for key in COLUMNS:
        name = key if key.startswith("health_") else f"health_{key}"
        cols[key] = ds.attrs.get(name, math.nan)
    text = ds.attrs.get("health_warning_text", "")
    return cols, [w for w in text.split("\n") if w]
