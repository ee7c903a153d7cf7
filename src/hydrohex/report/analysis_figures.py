"""Figures of the analyses (``hydrohex analyze``), in the thesis's style, also those of the
report's S4 and S5.

- :func:`bode`: the spool-to-load-pressure response with and without the transmission
  lines overlaid (thesis Fig. 4.6), magnitude in dB, phase in degrees, against Hz.
- :func:`indi_stability`: the SISO INDI loop of §4.3.2 (S4): the pole of
  H(z) = 1/(α + (1 − α) z⁻¹) against α, and the response of ẋ to a step of v (eq. 4.16).
- :func:`eigenvalue_sweep`: the eigenvalues of Ĝ G⁻¹ against the believed platform mass
  and centre of gravity (S5, §5.3.3, §5.5.4), with the bound 0.5 of Proposition 1.
- :func:`eigenvalue_map`: the smallest eigenvalue over workspace poses, Ĝ at the pose and
  constant at neutral (§5.3.3).
- :func:`inner_loop`: one leg's sampled inner loop L(e^{jωT}) with P_L sensed in the chamber
  and at the valve (:mod:`hydrohex.analysis.inner_loop`), and the two pressures' transfers.

The thesis has a figure of the first only; the others plot what its text states.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex.report.figures import legend_outside, plain_log_ticks

BOUND = 0.5  # Proposition 1 (and the SISO α > 0.5 of §4.3.2)
LINE_NAMES = {"modal": "with the transmission lines", "none": "without the lines"}
LINE_COLOURS = {"modal": "tab:blue", "none": "tab:orange"}


def _unstable_region(ax, text: str, vertical: bool = False) -> None:
    """Shade the side of the bound 0.5 where the loop is unstable; a dashed line at it."""
    if vertical:
        ax.axvspan(ax.get_xlim()[0], BOUND, color="tab:red", alpha=0.08, lw=0)
        ax.axvline(BOUND, color="tab:red", ls="--", lw=1, label=text)
    else:
        ax.axhspan(0.0, BOUND, color="tab:red", alpha=0.08, lw=0)
        ax.axhline(BOUND, color="tab:red", ls="--", lw=1, label=text)


def _one_legend(axes) -> None:
    """One legend of every panel's labelled lines, right of the last panel."""
    handles = {}
    for ax in axes:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(text, handle)
    legend_outside(axes[-1], list(handles.values()))


def bode(freqs_hz, responses: dict, peaks: dict | None = None):
    """Bode plot of ``responses`` ({line model: P_L/x_m of leg 1 in Pa/m at ``freqs_hz``}),
    overlaid; ``peaks`` ({line model: resonance in Hz or None}) marked."""
    freqs = np.asarray(freqs_hz, dtype=float)
    fig, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(9, 6.2),
                                     constrained_layout=True)
    for line, h in responses.items():
        h = np.asarray(h).reshape(freqs.size)
        style = {"color": LINE_COLOURS.get(line, "tab:green"), "lw": 1.4,
                 "label": LINE_NAMES.get(line, line)}
        mag.semilogx(freqs, 20 * np.log10(np.maximum(np.abs(h), 1e-300)), **style)
        phase.semilogx(freqs, np.degrees(np.unwrap(np.angle(h))), **style)
        peak = (peaks or {}).get(line)
        if peak is not None:
            mag.axvline(peak, color=style["color"], ls=":", lw=1,
                        label=f"resonance, {peak:.0f} Hz")
    mag.set_ylabel(r"$|P_L/x_m|$ (dB re 1 Pa/m)")
    phase.set_ylabel(r"$\angle P_L/x_m$ (deg)")
    phase.set_xlabel("frequency $f$ (Hz)")
    for ax in (mag, phase):
        ax.grid(True, which="both", alpha=0.3)
    plain_log_ticks(phase.xaxis, minor=False)
    legend_outside(mag)
    fig.suptitle(r"Spool position $x_m$ to load pressure $P_L$ of leg 1, linearised at "
                 "neutral — as thesis Fig. 4.6 (§4.4.2)", fontsize=10)
    return fig


SENSING_NAMES = {"chamber": "P_L sensed in the chamber", "valve": "P_L sensed at the valve"}
SENSING_COLOURS = {"chamber": "tab:blue", "valve": "tab:red"}


def inner_loop(freqs_hz, responses: dict, verdicts: dict, title: str):
    """The loop gain |L| and phase ∠L (negative-feedback convention; ``responses``:
    {sensing: the dict of :func:`hydrohex.analysis.inner_loop.loop_response`}) and |P_L/u|
    for each sensing location, with 0 dB and −180° (mod 360°) marked — a loop whose |L|
    exceeds 0 dB where its phase crosses −180° is in danger; ``verdicts`` {sensing: legend
    text}, the eigenvalues' answer."""
    freqs = np.asarray(freqs_hz, dtype=float)
    fig, (mag, phase, plant) = plt.subplots(3, 1, sharex=True, figsize=(9, 8.2),
                                            constrained_layout=True)
    for where, r in responses.items():
        style = {"color": SENSING_COLOURS.get(where, "tab:green"), "lw": 1.4}
        label = f"{SENSING_NAMES.get(where, where)}: {verdicts.get(where, '')}"
        mag.semilogx(freqs, 20 * np.log10(np.abs(r["loop"])), label=label, **style)
        # wrapped to (−360°, 0°]: a crossing of −180° where |L| > 0 dB is the danger
        phase.semilogx(freqs, -np.mod(-np.degrees(np.angle(r["loop"])), 360.0), **style)
        plant.semilogx(freqs, 20 * np.log10(np.abs(r["pressure"])), **style)
    mag.axhline(0.0, color="k", lw=0.8, ls="--", label="|L| = 1")
    phase.axhline(-180.0, color="k", lw=0.8, ls="--")
    mag.set_ylabel(r"$|L|$ (dB)")
    phase.set_ylabel(r"$\angle L$ (deg, mod 360)")
    phase.set_ylim(-360, 0)
    phase.set_yticks([-360, -270, -180, -90, 0])
    plant.set_ylabel(r"$|P_L/u|$ (dB re 1 Pa)")
    plant.set_xlabel("frequency $f$ (Hz)")
    for ax in (mag, phase, plant):
        ax.grid(True, which="both", alpha=0.3)
    plain_log_ticks(plant.xaxis, minor=False)
    legend_outside(mag)
    fig.suptitle(title, fontsize=10)
    return fig


def indi_stability(alphas, period_s: float = 2e-4, kp_per_s: float = 80.0, samples: int = 20):
    """The SISO INDI loop of §4.3.2 for the mismatches ``alphas`` (α = Ĝ/G): the modulus of
    the pole of H(z) against α (stable below 1, i.e. α > 0.5) with each α marked, and ẋ
    after a unit step of v over ``samples`` samples."""
    from hydrohex.analysis import indi_stability as siso

    alphas = [float(a) for a in alphas]
    fig, (poles, steps) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    grid = np.geomspace(0.3, 3.0, 400)
    poles.semilogx(grid, np.abs(grid - 1.0) / grid, color="k", lw=1.2,
                   label=r"$|z_p| = |\alpha - 1|/\alpha$ of $H(z)$")
    poles.set_xlim(grid[0], grid[-1])
    plain_log_ticks(poles.xaxis)
    _unstable_region(poles, r"$\alpha = 0.5$: $H(z)$ stable iff $\alpha > 0.5$", vertical=True)
    closed = siso.stability_boundary(period_s, kp_per_s)
    poles.axvline(closed, color="tab:purple", ls=":", lw=1,
                  label=rf"closed loop, $K_p = {kp_per_s:g}$/s: $\alpha > {closed:.4f}$")
    poles.axhline(1.0, color="0.5", lw=0.8)
    colours = plt.get_cmap("tab10")
    t = np.arange(samples)
    for i, alpha in enumerate(alphas):
        colour = colours(i % 10)
        poles.plot(alpha, abs(alpha - 1) / alpha, "o", color=colour, ms=7,
                   label=rf"$\alpha = {alpha:g}$")
        run = siso.simulate_indi_siso(alpha, 0.0, period_s, np.zeros(samples),
                                      reference_rate=np.ones(samples))
        steps.plot(t, run.xdot, color=colour, lw=1.0, marker=".", ms=5)
    poles.set_xlabel(r"$\alpha = \hat G/G$")
    poles.set_ylabel(r"pole modulus $|z_p|$ (–)")
    poles.set_ylim(0, 2.5)
    steps.axhline(1.0, color="0.5", lw=0.8)
    steps.set_ylim(-1.5, 3.5)
    steps.set_xlabel(f"sample $k$ ($T_s$ = {period_s * 1e3:g} ms)")
    steps.set_ylabel(r"$\dot x_k$ per unit step of $v$ (–)")
    for ax in (poles, steps):
        ax.grid(True, which="both", alpha=0.3)
    _one_legend((poles, steps))
    fig.suptitle(r"SISO INDI: $H(z) = 1/(\alpha + (1 - \alpha) z^{-1})$, eq. 4.16 (§4.3.2; "
                 "no figure in the thesis, Fig. 4.4 is the loop)", fontsize=10)
    return fig


def _eigenvalues(machine, mass_scale: float, cog_x_m: float,
                 belief_legs: bool = False) -> np.ndarray:
    from hydrohex.analysis import mimo
    from hydrohex.control.outer import believed_mechanics

    belief = believed_mechanics(machine, mass_scale=mass_scale, cog_offset_m=(cog_x_m, 0, 0))
    return np.sort(mimo.mismatch_eigenvalues(machine, belief, np.zeros(6),
                                             belief_legs=belief_legs).values.real)


def eigenvalue_sweep(machine, mass_scale: float = 1.0, cog_offset_x_m: float = 0.0,
                     marks=(), points: int = 41):
    """The six eigenvalues of Ĝ G⁻¹ at neutral against the believed mass (at
    ``cog_offset_x_m``) and against the believed centre of gravity along body x (at
    ``mass_scale``): solid, Ĝ and G of one model, both with the legs (the thesis's figure,
    §5.5.4, what S5 judges); dashed, Ĝ of the motion controller's legless belief against
    the legged plant (what the real controller sees). ``marks`` are (``"mass"`` or
    ``"cog"``, value, label) lines: the belief analysed, an experiment's levels."""
    masses = np.linspace(0.6, 1.6, points)
    offsets = np.linspace(-1.0, 1.0, points)
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.3), sharey=True, constrained_layout=True)
    top = 0.0
    for legs, style, width in ((True, "-", 1.4), (False, "--", 0.9)):
        by_mass = np.array([_eigenvalues(machine, m, cog_offset_x_m, legs) for m in masses])
        by_cog = np.array([_eigenvalues(machine, mass_scale, d, legs) for d in offsets])
        top = max(top, float(np.nanmax([by_mass.max(), by_cog.max()])))
        for ax, x, lam in ((axes[0], masses, by_mass), (axes[1], offsets, by_cog)):
            for i in range(lam.shape[1]):
                ax.plot(x, lam[:, i], color=plt.get_cmap("viridis")(i / 6), lw=width,
                        ls=style, alpha=1.0 if legs else 0.6,
                        label=rf"$\lambda_{i + 1}$" if legs and ax is axes[0] else None)
    for style, text in (("-", r"solid: $\hat G$ and $G$ of one model (§5.5.4)"),
                        ("--", r"dashed: the controller's legless $\hat G$")):
        axes[0].plot([], [], color="0.35", ls=style, lw=1.1, label=text)
    axes[0].fill_between([0.7, 1.5], 0.7, 1.5, color="k", alpha=0.07, lw=0,
                         label="thesis: about 0.7–1.5 for −30 … +50 % (§5.5.4)")
    axes[1].plot([-1.0, 1.0], [0.5, 0.5], "D", ms=9, mfc="none", mec="k", mew=1.3,
                 label="thesis: smallest about 0.5 at ±1 m (§5.3.3)")
    for panel, value, text in marks:
        ax = axes[0 if panel == "mass" else 1]
        ax.axvline(value, color="0.3", ls=":", lw=1)
        ax.text(value, 0.98, f" {text}", transform=ax.get_xaxis_transform(), rotation=90,
                ha="right", va="top", fontsize=7, color="0.3")
    axes[0].set_xlabel(fr"believed platform mass $\hat m/m$ (centre of gravity "
                       fr"{cog_offset_x_m:+g} m)")
    axes[1].set_xlabel(fr"believed centre of gravity offset along $x_b$ (m; mass "
                       fr"×{mass_scale:g})")
    axes[0].set_ylabel(r"eigenvalues of $\hat G G^{-1}$ at neutral (–)")
    axes[1].set_xticks(np.linspace(-1.0, 1.0, 5))
    for ax in axes:
        ax.set_ylim(0.0, max(2.0, top * 1.05))
        _unstable_region(ax, r"Proposition 1: stable iff all $\lambda > 0.5$")
        ax.grid(alpha=0.3)
    _one_legend(axes)
    fig.suptitle(r"MIMO INDI: eigenvalues of $\hat G G^{-1}$ of the SRS at neutral (solid: "
                 r"one model, as §5.5.4; dashed: the controller's legless $\hat G$) — "
                 "§5.3.2–5.3.3", fontsize=10)
    return fig


def eigenvalue_map(poses, at_pose, constant_at_neutral, title: str = ""):
    """The smallest eigenvalue of Ĝ G⁻¹ at each of ``poses`` (n, 6), Ĝ at the pose and Ĝ
    constant at neutral, against the pose's distance from neutral in translation and in
    rotation, with the bound 0.5."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    translation = 1e3 * np.linalg.norm(poses[:, :3], axis=1)
    rotation = np.degrees(np.linalg.norm(poses[:, 3:], axis=1))
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.2), sharey=True, constrained_layout=True)
    for ax, x, label in ((axes[0], translation, r"$\|\mathbf{c}\|$, translation from "
                                                r"neutral (mm)"),
                         (axes[1], rotation, r"$\|\Theta\|$, rotation from neutral (deg)")):
        ax.plot(x, at_pose, "o", ms=3.5, color="tab:blue", alpha=0.7,
                label=r"$\hat G$ at the pose")
        ax.plot(x, constant_at_neutral, "s", ms=3.5, color="tab:orange", alpha=0.7,
                label=r"$\hat G$ constant at neutral (§5.3.3)")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
        _unstable_region(ax, r"Proposition 1: stable iff all $\lambda > 0.5$")
    low = min(float(np.min(at_pose)), float(np.min(constant_at_neutral)))
    axes[0].set_ylim(min(0.4, low - 0.05), max(1.2, float(np.max(at_pose)) + 0.05,
                                               float(np.max(constant_at_neutral)) + 0.05))
    axes[0].set_ylabel(r"smallest eigenvalue of $\hat G G^{-1}$ (–)")
    legend_outside(axes[1])
    fig.suptitle(f"Smallest eigenvalue of $\\hat G G^{{-1}}$ over {len(poses)} workspace "
                 f"poses{title} — §5.3.3; no figure in the thesis", fontsize=10)
    return fig


def for_experiment(experiment, machine=None):
    """The analysis figure of S4 (``figure = "indi_stability"``: its levels' α marked) or
    S5 (``"eigenvalues"``: its levels' beliefs marked)."""
    if experiment.figure == "indi_stability":
        return indi_stability([lv["alpha"] for lv in experiment.levels.values()
                               if "alpha" in lv])
    if experiment.figure == "eigenvalues":
        from hydrohex.parameters import load_parameters

        marks = []
        for name, lv in experiment.levels.items():
            if lv.get("kind", experiment.base.get("kind")) != "mimo":
                continue
            if "mass_belief_scale" in lv:
                marks.append(("mass", lv["mass_belief_scale"], f"S5: {name}"))
            if "cog_belief_offset_x_m" in lv:
                marks.append(("cog", lv["cog_belief_offset_x_m"], f"S5: {name}"))
        return eigenvalue_sweep(machine or load_parameters(), marks=marks)
    raise ValueError(f"{experiment.key}: no analysis figure {experiment.figure!r}; valid: "
                     f"{', '.join(ANALYSES)}")


ANALYSES = ("indi_stability", "eigenvalues")
