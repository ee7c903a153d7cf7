"""Figures of a run's tracking errors (matplotlib, no screen needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import xarray as xr

from hydrohex.mechanics import forward_kinematics_series


def tracking_error_figure(ds: xr.Dataset, mech, path: str | Path) -> Path:
    """Plot leg, Cartesian position and attitude errors of a run against time; save PNG.

    The Cartesian pose is reconstructed from the jack lengths by forward kinematics (what a
    real SRS can measure), as in :func:`hydrohex.simulation.tracking_metrics`.
    """
    t = ds.time.values
    leg_err = (ds.jack_length - ds.jack_length_ref).values
    from hydrohex.simulation.result import pose_values

    cart_err = forward_kinematics_series(ds.jack_length.values, mech) - pose_values(ds, True)
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, constrained_layout=True)
    for i in range(6):
        axes[0].plot(t, 1e3 * leg_err[:, i], lw=0.8, label=f"leg {i + 1}")
    axes[0].set_ylabel("jack length error (mm)")
    axes[0].legend(ncol=6, fontsize=8, loc="upper left")
    for j, name in enumerate("xyz"):
        axes[1].plot(t, 1e3 * cart_err[:, j], lw=0.8, label=name)
    axes[1].set_ylabel("position error (mm)")
    axes[1].legend(ncol=3, fontsize=8, loc="upper left")
    for j, name in enumerate(("roll", "pitch", "yaw")):
        axes[2].plot(t, 1e3 * cart_err[:, 3 + j], lw=0.8, label=name)
    axes[2].set_ylabel("attitude error (mrad)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(ncol=3, fontsize=8, loc="upper left")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{ds.attrs.get('machine', '')} on {ds.attrs.get('trajectory', '')}: "
                 f"tracking errors ({ds.attrs.get('actuator', '')} legs, "
                 f"{ds.attrs.get('outer_controller', '')})")
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
