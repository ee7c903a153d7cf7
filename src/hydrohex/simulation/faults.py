"""Injected faults: what breaks, on which leg, from when to when.

A scenario's ``faults`` is a tuple of :class:`Fault`; a scenario file gives them as
``[[faults]]`` tables with the same keys. The engine applies them as the machine would
suffer them (:mod:`hydrohex.simulation.kernels`):

=======================  ==============================================================
kind                     what happens (``value``)
=======================  ==============================================================
``sensor_dropout``       the reading of ``signal`` on ``leg`` is 0 in its own units (an
                         absolute jack length of 0 m, 0 Pa, a centred spool)
``sensor_stuck``         the reading holds the value it had when the fault began
``sensor_drift``         the reading drifts by ``value`` per second (Pa/s or m/s)
``sensor_noise``         Gaussian noise of standard deviation ``value`` is added (Pa or m)
``valve_stuck``          the valve's input holds the command it had when the fault began (a
                         jammed pilot stage: the spool settles at that opening), whatever
                         the controllers or the supervisor command
``valve_offset``         ``value`` (normalised command) is added to the valve's input
``torque_motor_failure`` the valve's input is 0 (no current: the valve goes to its null)
``supply_drop``          the supply falls to ``value`` × nominal over ``ramp_s``
``supply_loss``          the supply falls to the return pressure over ``ramp_s`` (default
                         0.05 s: the pump stops, the accumulators empty)
``line_burst``           chamber ``chamber`` of ``leg`` leaks to the return through a laminar
                         restriction of ``value`` m³/(s Pa) (1e-10: 6 l/min at 10 bar)
=======================  ==============================================================

``signal`` is ``pressure`` (the load-pressure transducer: the inner loop's P_L, and the
outer loop's force reading A_p P_L), ``spool`` (the main-spool position) or ``length``
(the jack-length transducer, both loops). Each fault acts from ``at_s`` until ``until_s``
(default: the end of the run). :func:`~hydrohex.simulation.simulate` applies them all; the
steppable :class:`~hydrohex.simulation.Plant` (whose sensors and valve inputs are the
caller's) applies the supply faults and the line bursts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydrohex.simulation import kernels as sk

SENSOR_KINDS = {"sensor_dropout": sk.FAULT_DROPOUT, "sensor_stuck": sk.FAULT_STUCK,
                "sensor_drift": sk.FAULT_DRIFT, "sensor_noise": sk.FAULT_NOISE}
VALVE_KINDS = {"valve_stuck": sk.FAULT_VALVE_STUCK, "valve_offset": sk.FAULT_VALVE_OFFSET,
               "torque_motor_failure": sk.FAULT_TORQUE_MOTOR}
SUPPLY_KINDS = ("supply_drop", "supply_loss")
KINDS = (*SENSOR_KINDS, *VALVE_KINDS, *SUPPLY_KINDS, "line_burst")
SIGNALS = {"pressure": sk.SIGNAL_PRESSURE, "spool": sk.SIGNAL_SPOOL,
           "length": sk.SIGNAL_LENGTH}
#: the keys a ``[[faults]]`` table may hold
KEYS = ("kind", "at_s", "until_s", "leg", "signal", "value", "chamber", "ramp_s")


@dataclass(frozen=True)
class Fault:
    """One injected fault (see the module's table)."""

    kind: str
    at_s: float
    leg: int | None = None
    signal: str | None = None
    value: float | None = None
    until_s: float = math.inf
    chamber: int = 1
    ramp_s: float | None = None

    def __post_init__(self) -> None:
        where = f"fault {self.kind!r}"
        if self.kind not in KINDS:
            raise ValueError(f"fault kind = {self.kind!r}: unknown; valid: {', '.join(KINDS)}")
        for name in ("at_s", "until_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or math.isnan(value) or value < 0 or (name == "at_s" and value == math.inf):
                raise ValueError(f"{where}: {name} = {value!r}: must be a time ≥ 0 s")
        if self.until_s <= self.at_s:
            raise ValueError(f"{where}: until_s = {self.until_s!r} must be after at_s = "
                             f"{self.at_s!r}")
        needs_leg = self.kind not in SUPPLY_KINDS
        if needs_leg != (self.leg is not None):
            raise ValueError(f"{where}: leg = {self.leg!r}: " + (
                "give the leg, 1 … 6" if needs_leg else "the supply is common to all legs"))
        if needs_leg and (isinstance(self.leg, bool) or self.leg not in range(1, 7)):
            raise ValueError(f"{where}: leg = {self.leg!r}: must be 1 … 6")
        if (self.kind in SENSOR_KINDS) != (self.signal is not None):
            raise ValueError(f"{where}: signal = {self.signal!r}: " + (
                f"give the sensor: {' | '.join(SIGNALS)}" if self.kind in SENSOR_KINDS
                else "only sensor faults take a signal"))
        if self.signal is not None and self.signal not in SIGNALS:
            raise ValueError(f"{where}: signal = {self.signal!r}: must be "
                             f"{' | '.join(SIGNALS)}")
        wants_value = {"sensor_drift": "a rate per second", "sensor_noise": "a std ≥ 0",
                       "valve_offset": "a normalised command",
                       "supply_drop": "a factor of the nominal supply in (0, 1]",
                       "line_burst": "a conductance > 0 in m³/(s Pa)"}
        if (self.kind in wants_value) != (self.value is not None):
            raise ValueError(f"{where}: value = {self.value!r}: " + (
                f"give {wants_value[self.kind]}" if self.kind in wants_value
                else "this fault takes no value"))
        if self.value is not None:
            v = self.value
            ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            ok = ok and {"sensor_noise": v >= 0, "supply_drop": 0 < v <= 1,
                         "line_burst": v > 0, "valve_offset": abs(v) < 2}.get(self.kind, True)
            if not ok:
                raise ValueError(f"{where}: value = {v!r}: must be {wants_value[self.kind]}")
        if self.chamber not in (1, 2) or isinstance(self.chamber, bool):
            raise ValueError(f"{where}: chamber = {self.chamber!r}: must be 1 or 2")
        if self.ramp_s is not None:
            if self.kind not in SUPPLY_KINDS:
                raise ValueError(f"{where}: ramp_s: only supply faults take a ramp")
            if not (isinstance(self.ramp_s, int | float) and 0 <= self.ramp_s < math.inf):
                raise ValueError(f"{where}: ramp_s = {self.ramp_s!r}: must be a time ≥ 0 s")

    @classmethod
    def from_table(cls, table: dict, where: str = "faults") -> Fault:
        """A fault from a scenario file's ``[[faults]]`` table (unknown keys refused)."""
        if not isinstance(table, dict):
            raise ValueError(f"{where}: {table!r}: each fault is a table (kind, at_s, …)")
        unknown = set(table) - set(KEYS)
        if unknown:
            raise ValueError(f"{where}: unknown key {sorted(unknown)[0]!r}; valid keys: "
                             f"{', '.join(KEYS)}")
        missing = [k for k in ("kind", "at_s") if k not in table]
        if missing:
            raise ValueError(f"{where}: {table!r} needs {' and '.join(missing)}")
        try:
            return cls(**table)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None

    @property
    def hydraulic_only(self) -> bool:
        """Whether the fault needs hydraulic legs (all but the jack-length sensor's)."""
        return not (self.kind in SENSOR_KINDS and self.signal == "length")

    def describe(self) -> str:
        what = self.kind.replace("_", " ")
        if self.signal:
            what += f" ({self.signal} sensor)"
        if self.leg:
            what += f" on leg {self.leg}"
        if self.kind == "line_burst":
            what += f", chamber {self.chamber}"
        end = "" if self.until_s == math.inf else f" until {self.until_s:g} s"
        return f"{what} at {self.at_s:g} s{end}"


def pack_faults(faults: tuple[Fault, ...]) -> np.ndarray:
    """The engine's fault table (:data:`~hydrohex.simulation.kernels.FAULT_SIZE` columns);
    the supply faults are not in it (they shape the supply profile,
    :func:`supply_profile`)."""
    rows = []
    for f in faults:
        if f.kind in SUPPLY_KINDS:
            continue
        row = np.zeros(sk.FAULT_SIZE)
        if f.kind in SENSOR_KINDS:
            row[sk.FLT_KIND] = SENSOR_KINDS[f.kind]
            row[sk.FLT_SIGNAL] = SIGNALS[f.signal]
        elif f.kind in VALVE_KINDS:
            row[sk.FLT_KIND] = VALVE_KINDS[f.kind]
        else:
            row[sk.FLT_KIND] = sk.FAULT_CHAMBER_LEAK
            row[sk.FLT_SIGNAL] = f.chamber - 1
        row[sk.FLT_LEG] = f.leg - 1
        row[sk.FLT_ON] = f.at_s
        row[sk.FLT_OFF] = f.until_s
        row[sk.FLT_VALUE] = f.value or 0.0
        rows.append(row)
    return np.array(rows).reshape(len(rows), sk.FAULT_SIZE)


def supply_profile(faults: tuple[Fault, ...], given, machine):
    """The supply profile with the supply faults (``given`` the scenario's own, which must
    then be the nominal one: one description of the supply, not two)."""
    from hydrohex.simulation.plant import SupplyProfile

    supply = [f for f in faults if f.kind in SUPPLY_KINDS]
    if not supply:
        return given
    if machine.supply is None:
        raise ValueError(f"faults: {supply[0].describe()}: the machine has no [supply] "
                         "section")
    p_s, p_t = machine.supply.supply_pressure_pa, machine.supply.return_pressure_pa
    if len(supply) > 1 or given != SupplyProfile():
        raise ValueError("faults: one supply fault per run, and not beside a supply profile "
                         "(supply_drop_at_s / supply_drop_factor or Scenario.supply)")
    f = supply[0]
    level = f.value if f.kind == "supply_drop" else p_t / p_s
    ramp = (0.05 if f.kind == "supply_loss" else 0.0) if f.ramp_s is None else f.ramp_s
    times, factors = [0.0, f.at_s, f.at_s + ramp], [1.0, 1.0, level]
    if f.until_s < math.inf:
        times += [max(f.until_s, f.at_s + ramp)] * 2
        factors += [level, 1.0]
    return SupplyProfile(tuple(times), tuple(factors))
