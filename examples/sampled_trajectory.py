"""A take-off motion from a file: write it, load it, run it on the SRS and plot it.

Writes a motion log of a take-off cue as a motion-cueing computer would record it (100 Hz,
CSV, attitude in degrees, six decimals): a 0.3 m surge onset washed out over 5 s, a
tilt-coordination pitch-up to 7° at under 4°/s, runway rumble of about 1 mm in heave
(4.3 and 7.1 Hz) during the ground roll and the rotation to 12° at 8 s. Loads it with
:func:`hydrohex.trajectories.load_trajectory` (a cubic spline through the poses gives the
rates and accelerations), runs it on the SRS under feedforward + PD and plots the
reference against the achieved motion.

    uv run python examples/sampled_trajectory.py [--duration 12] [--actuator hydraulic]
        [--motion-file takeoff.csv] [--output sampled_trajectory.png]
"""

from __future__ import annotations

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from hydrohex.simulation import Scenario, pose_values, simulate
from hydrohex.trajectories import load_trajectory

SAMPLE_RATE_HZ = 100.0
LENGTH_S = 12.0


def _blend(t, start_s, length_s):
    """Minimum-jerk step 0 -> 1 from ``start_s`` over ``length_s`` (C2)."""
    u = np.clip((np.asarray(t) - start_s) / length_s, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def takeoff_motion(t) -> dict[str, np.ndarray]:
    """The take-off cue at the times ``t`` (s): surge, heave (m) and pitch (deg)."""
    t = np.asarray(t, dtype=float)
    surge_m = 0.3 * (_blend(t, 1.0, 1.5) - _blend(t, 2.5, 5.0))
    ground_roll = _blend(t, 1.0, 1.0) - _blend(t, 8.0, 1.0)
    rumble_m = 1e-3 * (0.6 * np.sin(2 * math.pi * 4.3 * t)
                       + 0.4 * np.sin(2 * math.pi * 7.1 * t + 1.0))
    pitch_deg = 7.0 * _blend(t, 1.5, 3.5) + 5.0 * _blend(t, 8.0, 2.0)
    return {"x_m": surge_m, "z_m": rumble_m * ground_roll, "pitch_deg": pitch_deg}


def write_motion_log(path) -> pd.DataFrame:
    """Write the take-off cue as a 100 Hz CSV log (six decimals) and return its table."""
    t = np.round(np.arange(0.0, LENGTH_S + 0.5 / SAMPLE_RATE_HZ, 1.0 / SAMPLE_RATE_HZ), 6)
    motion = takeoff_motion(t)
    zeros = np.zeros_like(t)
    table = pd.DataFrame({"t_s": t, "x_m": motion["x_m"], "y_m": zeros, "z_m": motion["z_m"],
                          "roll_deg": zeros, "pitch_deg": motion["pitch_deg"],
                          "yaw_deg": zeros})
    table.to_csv(path, index=False, float_format="%.6f")
    return table


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=LENGTH_S, help="simulated time (s)")
    parser.add_argument("--actuator", default="force_source", help="force_source | hydraulic")
    parser.add_argument("--motion-file", default="takeoff.csv", help="motion log written")
    parser.add_argument("--output", default="sampled_trajectory.png", help="figure file")
    args = parser.parse_args(argv)
    write_motion_log(args.motion_file)
    traj = load_trajectory(args.motion_file)
    print(f"loaded {traj.name!r}: {traj.time_s.size} samples over {traj.duration_s:.2f} s, "
          f"{traj.method}")
    inner = "passthrough" if args.actuator == "force_source" else "indi"
    ds = simulate(Scenario(trajectory=traj, duration_s=args.duration, actuator=args.actuator,
                           inner_controller=inner))
    time_s = ds.time.values
    pose, ref = pose_values(ds), pose_values(ds, reference=True)
    error = np.abs(pose - ref).max(axis=0)
    result = {"trajectory": traj, "time_s": time_s, "pose": pose, "pose_ref": ref,
              "max_error": dict(zip([*ds.axis.values, *ds.angle.values], error.tolist(),
                                    strict=True))}
    print(f"max tracking error: surge {1e3 * error[0]:.3f} mm, heave {1e3 * error[2]:.3f} "
          f"mm, pitch {math.degrees(error[4]):.4f}°")
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7), constrained_layout=True)
    for ax, (j, label, scale) in zip(axes, ((0, "surge x (mm)", 1e3), (2, "heave z (mm)", 1e3),
                                            (4, "pitch (deg)", 180 / math.pi)), strict=True):
        ax.plot(time_s, scale * ref[:, j], "k--", lw=1.2, label="reference (file)")
        ax.plot(time_s, scale * pose[:, j], lw=0.9, label="achieved")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"SRS ({args.actuator} legs, feedforward + PD) on {traj.name!r}")
    fig.savefig(args.output, dpi=120)
    plt.close(fig)
    print(f"wrote {args.motion_file} and {args.output}")
    return result


if __name__ == "__main__":
    main()
