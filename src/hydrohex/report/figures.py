"""Figures of runs: the flagship's comparison of motion controllers (matplotlib, no screen
needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex.mechanics import forward_kinematics_series

#: one colour per controller, the reference in black (the thesis's figures: one colour each)
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
NAMES = {"indi": "dual INDI", "feedforward_pd": "feedforward + PD",
         "computed_torque": "computed torque", "robust_sliding": "robust sliding mode",
         "adaptive": "adaptive"}
#: the force loops' names in a figure
FORCE_LOOPS = {"passthrough": "no force loop (ideal force sources)", "indi": "INDI force loop",
               "cdp": "CdP force loop", "pid": "PID force loop"}


def controller_name(outer: str, inner: str = "indi") -> str:
    """A motion controller's name in a figure: the INDI motion loop is "dual INDI" only on
    an INDI force loop."""
    if outer == "indi" and not str(inner).startswith("indi"):
        return "INDI motion loop"
    return NAMES.get(outer, outer)


def manoeuvre_start_s(trajectory) -> float:
    """When a trajectory's manoeuvre begins: after a §4.5 lead-in (rest, blend to the first
    pose, hold), else 0."""
    return float(getattr(trajectory, "start_s", 0.0)) if getattr(trajectory, "lead_in",
                                                                  False) else 0.0


def comparison_figure(runs: dict, mech, path: str | Path, start_s: float = 0.0) -> Path:
    """:func:`comparison` saved as a PNG at ``path``."""
    fig = comparison(runs, mech, start_s)
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def comparison(runs: dict, mech, start_s: float = 0.0):
    """The thesis's comparison of motion controllers (Fig. 5.12–5.15 style) for one or more
    runs of the same reference: the reference heave and pitch beside each run's (by forward
    kinematics of the jack lengths), and each run's largest leg error, Cartesian position
    error and attitude error over time. The lead-in before ``start_s`` is shaded (the
    manoeuvre the thesis shows begins there); one colour per controller."""
    from hydrohex.simulation.result import pose_values

    first = next(iter(runs.values()))
    t = first.time.values
    ref = pose_values(first, True)
    inner = first.attrs.get("inner_controller", "indi")
    fig, axes = plt.subplots(4, 1, figsize=(9.5, 10), sharex=True, constrained_layout=True)
    # the reference: the coordinates that move (> 1 mm or 1 mrad), translations in mm on the
    # left, rotations in degrees on the right; at rest, the heave with a note
    twin = axes[0].twinx()
    styles = iter(("-", "--", ":", "-."))
    moving = [j for j in range(6) if np.ptp(ref[:, j]) >= 1e-3]
    for j in moving or [2]:
        symbol = ("x", "y", "z", r"\phi", r"\theta", r"\psi")[j]
        ax, scale, unit = (axes[0], 1e3, "mm") if j < 3 else (twin, np.degrees(1.0), "deg")
        ax.plot(t, scale * ref[:, j], color="k", ls=next(styles), lw=1.1,
                label=f"reference ${symbol}_d$ ({unit})")
    if not moving:
        axes[0].text(0.5, 0.8, "the reference is at rest (no coordinate moves 1 mm or 1 mrad "
                     "in this record)", transform=axes[0].transAxes, ha="center", va="top",
                     fontsize=8, color="0.3")
    axes[0].set_ylabel("reference translation (mm)")
    if any(j >= 3 for j in moving):
        twin.set_ylabel("reference rotation (deg)")
    else:  # no rotation to show: no empty right axis
        twin.set_axis_off()
    for k, (name, ds) in enumerate(runs.items()):
        colour, label = COLOURS[k % len(COLOURS)], controller_name(name, inner)
        pose = forward_kinematics_series(ds.jack_length.values, mech)
        leg = np.abs((ds.jack_length - ds.jack_length_ref).values).max(axis=1)
        axes[1].plot(t, 1e3 * leg, color=colour, lw=0.8, label=label)
        e = pose - ref
        axes[2].plot(t, 1e3 * np.linalg.norm(e[:, :3], axis=1), color=colour, lw=0.8)
        axes[3].plot(t, 1e3 * np.abs(e[:, 3:]).max(axis=1), color=colour, lw=0.8)
    axes[1].set_ylabel(r"$\max_i |q_i - q_{d,i}|$ (mm)")
    axes[2].set_ylabel(r"$\|\mathbf{c} - \mathbf{c}_d\|$ (mm)")
    axes[3].set_ylabel(r"$\max |\Theta - \Theta_d|$ (mrad)")
    axes[3].set_xlabel("time $t$ (s)")
    shade_end = min(start_s, t[-1])  # a record that ends in the lead-in: shaded to its end
    for ax in axes:
        ax.grid(alpha=0.3)
        if start_s > 0:
            ax.axvspan(t[0], shade_end, color="0.92", zorder=0)
    axes[3].set_xlim(t[0], t[-1])
    if start_s > 0:
        note = ("lead-in (§4.5)" if start_s <= t[-1] else
                f"lead-in (§4.5): the manoeuvre starts at {start_s:g} s, after this record")
        axes[0].text(0.5 * (t[0] + shade_end), 0.95, note,
                     transform=axes[0].get_xaxis_transform(), ha="center", va="top",
                     fontsize=8, color="0.4")
    lines = [*axes[0].get_legend_handles_labels()[0], *twin.get_legend_handles_labels()[0],
             *axes[1].get_legend_handles_labels()[0]]
    fig.legend(lines, [line.get_label() for line in lines], loc="outside lower center",
               ncol=min(len(lines), 4), fontsize=8, frameon=False)
    scn = first.attrs
    loop = FORCE_LOOPS.get(inner, f"{inner} force loop")
    fig.suptitle(f"{scn.get('machine', '')}, {scn.get('trajectory', '')}: "
                 f"{' against '.join(controller_name(n, inner) for n in runs)}\n"
                 f"{scn.get('actuator', '')} legs, {loop}; "
                 "Cartesian pose by forward kinematics of the jack lengths (thesis §5.5.3)",
                 fontsize=10)
    return fig


#: the plain-text symbols of the experiments' titles and levels, as mathtext (longest
#: first, so that "Ĝ G⁻¹" is taken before "Ĝ")
MATH = (("Ĝ G⁻¹", r"$\hat G G^{-1}$"), ("Ĝ/G", r"$\hat G/G$"), ("Ĝ_A", r"$\hat G_A$"),
        ("Ĝ", r"$\hat G$"), ("Φ_n", r"$\Phi_n$"), ("P_L/P_s", r"$P_L/P_s$"),
        ("K_p", r"$K_p$"), ("K_d", r"$K_d$"), ("H_t", r"$H_t$"), ("α", r"$\alpha$"),
        ("λ", r"$\lambda$"), ("δ", r"$\delta$"))


def math_text(text: str) -> str:
    """``text`` with its thesis symbols (Φ_n, Ĝ_A, α, …) as mathtext, for a figure."""
    for plain, math in MATH:
        text = text.replace(plain, math)
    return text


def legend_outside(ax, handles=None, **kwargs):
    """The legend of ``ax`` to the right of its axes, outside the data (constrained
    layout makes room for it)."""
    options = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": 8,
               "frameon": False, "borderaxespad": 0.0, **kwargs}
    if handles is None:
        return ax.legend(**options)
    return ax.legend(handles, [h.get_label() for h in handles], **options)


def plain_log_ticks(axis, minor: bool = True) -> None:
    """Log-axis ticks as plain numbers (0.5, 1, 2, 5, 10), not powers of ten; ``minor``:
    the 2s and 5s labelled too."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    if minor:
        axis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
