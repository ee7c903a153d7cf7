"""``hydrohex animate``: the rendered frames are read back and checked for what they show.

The platform is found in a frame by its fill colour (:data:`PLATFORM_COLOUR`), the ghost
(the reference pose) by its outline colour; the checks are on where those pixels are.
"""

from __future__ import annotations

import math
from importlib.resources import files

import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import to_rgb
from PIL import Image

from hydrohex.cli import main
from hydrohex.report import animate as an
from hydrohex.report import scene as sc
from hydrohex.report import workspace as ws

DURATION_S = 1.5
RISE_M = 0.3  # heave up: z = -0.3 sin(θ) m over the first quarter period (z is down)


@pytest.fixture(scope="module")
def heave(tmp_path_factory):
    """1.5 s of heave upwards (a quarter period) with force-source legs, as run.nc."""
    from hydrohex import trajectories
    from hydrohex.simulation import Scenario, simulate

    traj = trajectories.profile1(amplitude_m=-RISE_M, period_s=4 * DURATION_S,
                                 lead_in=False, ramp_s=0.3, n_cycles=1)
    ds = simulate(Scenario(trajectory=traj, duration_s=DURATION_S))
    path = tmp_path_factory.mktemp("heave") / "run.nc"
    ds.to_netcdf(path)
    return path


@pytest.fixture(scope="module")
def animation(heave, tmp_path_factory):
    """The heave run as a 10 frames/s GIF (through the command line) and its frames."""
    out = tmp_path_factory.mktemp("gif") / "heave.gif"
    assert main(["animate", str(heave), "--fps", "10", "--output", str(out),
                 "--no-progress"]) == 0
    with Image.open(out) as gif:
        frames = []
        for n in range(gif.n_frames):
            gif.seek(n)
            frames.append(np.asarray(gif.convert("RGB")))
        duration = gif.info["duration"]
    return out, frames, duration, heave


def _mask(image: np.ndarray, colour: str, tolerance: int = 12) -> np.ndarray:
    target = np.round(255 * np.array(to_rgb(colour)))
    return np.all(np.abs(image.astype(int) - target) <= tolerance, axis=-1)


def _centroid(mask: np.ndarray) -> np.ndarray:
    """(column, row) of the pixels of ``mask``."""
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def _still(ds: xr.Dataset, tmp_path, name: str, time_s: float = 0.0) -> np.ndarray:
    nc, png = tmp_path / f"{name}.nc", tmp_path / f"{name}.png"
    ds.to_netcdf(nc)
    assert main(["animate", str(nc), "--still", str(time_s), "--output", str(png),
                 "--no-progress"]) == 0
    return np.asarray(Image.open(png).convert("RGB"))


def _posed(pose, reference=None, seconds: float = 1.0) -> xr.Dataset:
    """A result holding the platform at ``pose`` (and the reference at ``reference``);
    with a list of poses, the n-th at t = n s."""
    poses = np.atleast_2d(np.asarray(pose, float))
    t = np.linspace(0.0, seconds, 11) if len(poses) == 1 else np.arange(len(poses), dtype=float)
    data = {"pose": (("time", "dof"), np.resize(poses, (t.size, 6)))}
    if reference is not None:
        data["pose_ref"] = (("time", "dof"), np.tile(np.asarray(reference, float),
                                                     (t.size, 1)))
    return xr.Dataset(data, coords={"time": t, "dof": ["x", "y", "z", "roll", "pitch", "yaw"]})


def test_the_gif_has_one_frame_per_tenth_of_a_second_and_the_workspace_figure(animation):
    out, frames, duration, heave = animation
    with xr.open_dataset(heave) as ds:
        last = float(ds.time[-1])
    assert len(frames) == len(np.arange(0.0, last + 1e-9, 0.1))  # 0, 0.1, … ≤ 1.499 s
    assert duration == 100  # ms: 10 frames/s at 1× speed
    assert frames[0].shape == (an.SIZE_PX[1], an.SIZE_PX[0], 3)
    figure = out.with_name("heave_workspace.png")
    image = np.asarray(Image.open(figure).convert("RGB"))
    assert _mask(image, ws.REACHABLE_COLOUR, 3).sum() > 20_000  # the reachable sections
    assert _mask(image, an.PLATFORM_COLOUR, 30).sum() > 150  # the path of the origin


def test_the_platform_rises_in_the_frames_as_the_run_heaves_up(animation):
    frames = animation[1]
    assert np.mean(np.any(frames[0] != frames[-1], axis=-1)) > 0.01  # frames differ
    masks = [_mask(f, an.PLATFORM_COLOUR) for f in frames]
    assert min(m.sum() for m in masks) > 3000  # the platform's fill is in every frame
    rows = np.array([_centroid(m)[1] for m in masks])
    cols = np.array([_centroid(m)[0] for m in masks])
    assert np.all(np.diff(rows) < 0.5)  # never sinks (rows count downwards) …
    assert rows[0] - rows[-1] > 15  # … and rises clearly: 0.3 m ≈ 30 px at this scale
    assert np.ptp(cols) < 3  # straight up: no sideways drift on the screen


def test_the_drawn_legs_are_the_engine_s(heave):
    """The jack lengths drawn (from the pose by the geometry) are those the run
    recorded; another geometry is told apart."""
    from hydrohex.parameters import load_parameters

    ds, _ = sc.read_result(heave)
    machine = load_parameters()
    assert sc.geometry_mismatch_m(ds, machine) < 1e-9
    scene = sc.build_scene(ds, machine, ds.time.values[::100])
    np.testing.assert_allclose(scene.lengths, ds.jack_length.values[::100], atol=1e-9)


def test_the_ghost_follows_the_reference(animation, tmp_path):
    frames = animation[1]
    for frame in frames:  # tracked closely: the ghost outline sits on the platform's edge
        ghost, platform = _mask(frame, an.GHOST_COLOUR, 30), _mask(frame, an.PLATFORM_COLOUR)
        assert ghost.sum() > 150
        assert np.linalg.norm(_centroid(ghost) - _centroid(platform)) < 12
    # a reference 0.4 m above the platform: the ghost above it on the screen
    above = _still(_posed([0] * 6, [0, 0, -0.4, 0, 0, 0]), tmp_path, "above")
    ghost, platform = _mask(above, an.GHOST_COLOUR, 30), _mask(above, an.PLATFORM_COLOUR)
    assert _centroid(platform)[1] - _centroid(ghost)[1] > 20
    # no reference in the result: no ghost
    alone = _still(_posed([0] * 6), tmp_path, "alone")
    assert _mask(alone, an.GHOST_COLOUR, 30).sum() == 0
    assert _mask(alone, an.PLATFORM_COLOUR).sum() > 3000


def test_the_view_is_turned_not_mirrored(tmp_path):
    """z is drawn up; seen from above, forward (x) to right (y) turns clockwise on the
    screen as on the machine (z down): a mirror image would turn the other way."""
    poses = {"neutral": [0] * 6, "forward": [0.3, 0, 0, 0, 0, 0],
             "right": [0, 0.3, 0, 0, 0, 0], "up": [0, 0, -0.3, 0, 0, 0]}
    ds = _posed(list(poses.values()))  # the n-th pose at n s: one framing for all
    centre = {name: _centroid(_mask(_still(ds, tmp_path, name, n), an.PLATFORM_COLOUR))
              for n, name in enumerate(poses)}
    fwd, right = centre["forward"] - centre["neutral"], centre["right"] - centre["neutral"]
    assert min(np.linalg.norm(fwd), np.linalg.norm(right)) > 10
    assert fwd[0] * right[1] - fwd[1] * right[0] > 0  # clockwise in (column, row ↓)
    assert centre["neutral"][1] - centre["up"][1] > 15  # up is up


def test_blitted_gif_frames_match_a_full_redraw(animation, tmp_path):
    """The GIF's frames draw only the moving parts over a cached background; the still
    is a full draw. They agree but for the palette's rounding of anti-aliased edges."""
    _, frames, _, heave = animation
    png = tmp_path / "full.png"
    assert main(["animate", str(heave), "--still", "1.0", "--output", str(png),
                 "--no-progress"]) == 0
    full = np.asarray(Image.open(png).convert("RGB"), dtype=int)
    diff = np.abs(frames[10].astype(int) - full).max(axis=-1)
    assert np.mean(diff > 40) < 0.003


def test_split_pose_variables_read_as_the_pose(tmp_path):
    """A result with ``position`` (mm) and ``attitude`` (degrees) instead of ``pose``."""
    pose = np.array([0.1, -0.2, -0.15, 0.05, -0.04, 0.1])
    joined = _posed(pose, pose + np.array([0, 0, -0.1, 0, 0, 0]))
    t = joined.time.values
    split = xr.Dataset({
        "position": (("time", "axis"), np.tile(1e3 * pose[:3], (t.size, 1)),
                     {"units": "mm"}),
        "attitude": (("time", "angle"), np.tile(np.degrees(pose[3:])[::-1], (t.size, 1)),
                     {"units": "degree"}),
        "position_ref": (("time", "axis"), joined.pose_ref.values[:, :3], {"units": "m"}),
        "attitude_ref": (("time", "angle"), joined.pose_ref.values[:, 5:2:-1],
                         {"units": "rad"})},
        coords={"time": t, "axis": ["x", "y", "z"], "angle": ["yaw", "pitch", "roll"]})
    np.testing.assert_allclose(sc.platform_pose(split), joined.pose.values)
    np.testing.assert_allclose(sc.platform_pose(split, reference=True),
                               joined.pose_ref.values)
    assert np.array_equal(_still(split, tmp_path, "split"), _still(joined, tmp_path, "joined"))


def test_frame_times_follow_fps_speed_and_window():
    ds = _posed([0] * 6, seconds=10.0)
    np.testing.assert_allclose(sc.frame_times(ds, 20, 1, None, None), np.arange(201) / 20)
    np.testing.assert_allclose(sc.frame_times(ds, 20, 2, 2.0, 4.0), 2 + np.arange(21) / 10)
    assert an.gif_fps(20) == 20 and an.gif_fps(15) == pytest.approx(100 / 7)


def test_the_reachable_heave_range_is_the_analytic_one():
    """At zero attitude over the centre every leg has one length, sqrt(d² + (H - z)²):
    the section's z extent is where that length meets the stroke's limits."""
    from hydrohex.parameters import load_parameters

    machine = load_parameters()
    scene = sc.build_scene(_posed([0] * 6), machine, np.array([0.0]))
    ha, vb, ok = ws.reachable(scene, 0, 2)
    column = np.argmin(np.abs(ha[0]))
    z = vb[ok[:, column], column]
    d = np.linalg.norm((scene.upper_local - scene.lower)[0, :2])
    height = machine.geometry.neutral_height_m
    s = machine.stroke
    step = vb[1, 0] - vb[0, 0]
    assert z.min() == pytest.approx(height - math.sqrt(s.jack_length_max_m ** 2 - d * d),
                                    abs=step)
    assert z.max() == pytest.approx(height - math.sqrt(s.jack_length_min_m ** 2 - d * d),
                                    abs=step)


@pytest.mark.parametrize("case", ["missing", "not_netcdf", "no_pose", "empty_folder"])
def test_a_bad_result_is_a_one_line_error_naming_it(case, tmp_path, capsys):
    path = tmp_path / "result.nc"
    if case == "not_netcdf":
        path.write_text("time,pose\n0,0\n")
    elif case == "no_pose":
        xr.Dataset({"jack_length": (("time", "leg"), np.full((3, 6), 2.7))},
                   coords={"time": [0.0, 0.1, 0.2]}).to_netcdf(path)
    elif case == "empty_folder":
        path = tmp_path
    assert main(["animate", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hydrohex: error: ")
    assert str(path) in err
    assert {"missing": "no such file", "not_netcdf": "not a result file",
            "no_pose": "no platform pose", "empty_folder": "without run.nc"}[case] in err
    assert not list(tmp_path.glob("*.gif"))


@pytest.mark.parametrize("flags, message", [
    (["--start", "5"], "--start 5: outside the record"),
    (["--start", "0.8", "--end", "0.5"], "--end 0.5 must be after --start 0.8"),
    (["--fps", "0"], "--fps 0: must be a positive number"),
    (["--fps", "60"], "--fps 60: a GIF plays at most 50 frames per second"),
    (["--speed", "nan"], "--speed nan: must be a positive number"),
    (["--output", "x.avi"], "must end in .gif or .mp4"),
    (["--still", "0.5", "--output", "x.gif"], "must end in .png, .pdf or .svg"),
])
def test_bad_options_are_one_line_errors(flags, message, tmp_path, capsys):
    nc = tmp_path / "run.nc"
    _posed([0] * 6).to_netcdf(nc)
    flags = [str(tmp_path / f) if f.startswith("x.") else f for f in flags]
    assert main(["animate", str(nc), *flags, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_mp4_without_ffmpeg_suggests_a_gif(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(an.animation.writers, "is_available", lambda name: False)
    nc = tmp_path / "run.nc"
    _posed([0] * 6).to_netcdf(nc)
    assert main(["animate", str(nc), "--output", str(tmp_path / "a.mp4")]) == 2
    err = capsys.readouterr().err
    assert "MP4 needs ffmpeg" in err and str(tmp_path / "a.gif") in err


def test_another_machine_than_the_run_s_is_named(heave, tmp_path, capsys):
    text = (files("hydrohex.parameters") / "srs.toml").read_text()
    other = tmp_path / "other.toml"
    other.write_text(text.replace("upper_radius_m = 1.600", "upper_radius_m = 1.500"))
    assert main(["animate", str(heave), "--workspace", "--params", str(other),
                 "--output", str(tmp_path / "w.png"), "--no-progress"]) == 0
    printed = " ".join(capsys.readouterr().out.split())
    assert "jack lengths differ by up to" in printed and "--params" in printed
    assert (tmp_path / "w.png").stat().st_size > 20_000


def test_the_title_reads_as_words_and_the_run_s_end_is_accepted_as_given(tmp_path):
    title = an.title_of({"machine": "SRS", "trajectory": "profile2_roll_pitch",
                         "outer_controller": "feedforward_pd", "actuator": "hydraulic",
                         "inner_controller": "indi"})
    assert title == ("SRS · profile 2 with roll and pitch · feedforward + PD motion loop · "
                     "hydraulic legs, INDI force loop")
    ds = _posed([0] * 6, seconds=1.0)
    ds = ds.isel(time=slice(0, -1))  # recorded to 0.9 s, one step short of "1 s"
    assert sc.frame_times(ds, 10, 1, None, 1.0)[-1] == pytest.approx(0.9)
    with pytest.raises(ValueError, match=r"--end 1\.2: outside the record"):
        sc.frame_times(ds, 10, 1, None, 1.2)


def test_a_failed_animation_leaves_the_folder_as_it_was(tmp_path, monkeypatch, capsys):
    nc = tmp_path / "run.nc"
    _posed([[0] * 6, [0, 0, -0.2, 0, 0, 0]]).to_netcdf(nc)
    assert main(["animate", str(nc), "--fps", "5", "--no-progress"]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert {"run.gif", "run_workspace.png"} <= set(before)

    def breaks(self, n):
        if n == 3:
            raise RuntimeError("the renderer broke at frame 3")

    monkeypatch.setattr(an._View, "show", breaks)
    assert main(["animate", str(nc), "--fps", "5", "--no-progress"]) == 2
    assert "broke at frame 3" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing left
