"""The ``hydrohex`` command line."""

from __future__ import annotations

import xarray as xr

from hydrohex.cli import main


def test_run_writes_dataset_figure_and_metrics(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", "--profile", "profile1", "--duration", "2", "--output", str(out),
                 "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "max leg position error" in printed
    assert str(out) in printed
    with xr.open_dataset(out / "run.nc") as ds:
        assert float(ds.time[-1]) > 1.9
    assert (out / "tracking_errors.png").stat().st_size > 10_000
    assert (out / "metrics.csv").read_text().startswith(",value")


def test_bad_parameter_file_is_one_line_error(tmp_path, capsys):
    from importlib.resources import files

    text = (files("hydrohex.parameters") / "srs.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("upper_radius_m =", "upper_radius ="))
    code = main(["run", "--params", str(bad), "--no-progress", "--output", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("hydrohex: error:")
    assert "upper_radius" in err and "upper_radius_m" in err and "\n" not in err


def test_unknown_actuator_lists_valid_names(tmp_path, capsys):
    assert main(["run", "--actuator", "magic", "--output", str(tmp_path)]) == 2
    assert "valid: force_source" in capsys.readouterr().err


def test_hydraulic_run_with_indi_reports_the_hydraulics(tmp_path, capsys):
    code = main(["run", "--profile", "profile1", "--duration", "1", "--actuator", "hydraulic",
                 "--inner", "indi", "--outer", "indi", "--output", str(tmp_path),
                 "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "max |load pressure|" in printed and "indi inner loop" in printed
    assert "indi at 1000 Hz" in " ".join(printed.split())  # rich wraps long lines
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.attrs["inner_controller"] == "indi"
        assert ds.attrs["outer_controller"] == "indi"
        assert "load_pressure" in ds


def test_unknown_outer_controller_lists_valid_names(tmp_path, capsys):
    assert main(["run", "--outer", "lqr", "--output", str(tmp_path)]) == 2
    assert "valid: computed_torque, feedforward_pd, indi" in capsys.readouterr().err
