"""A run's result as .nc (compressed), .mat (MATLAB), time-series .csv and .parquet: each
read back and compared with the dataset, value for value; ``hydrohex run --format`` and
``hydrohex export``."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import scipy.io
import xarray as xr

from hydrohex import exports, trajectories
from hydrohex.cli import main
from hydrohex.simulation import Scenario, simulate
from tests.bad_inputs.helpers import assert_one_line_error, cli


@pytest.fixture(scope="module")
def run():
    return simulate(Scenario(trajectory=trajectories.profile1(lead_in=False), duration_s=0.3,
                             actuator="hydraulic", inner_controller="indi"))


def _series(ds):
    """Every time series of ``ds``: (column, unit, values)."""
    out = [("time", "s", ds.time.values)]
    for name, v in ds.data_vars.items():
        if v.dims[:1] != ("time",):
            continue
        if v.ndim == 1:
            out.append((name, v.units, v.values))
            continue
        for k, label in enumerate(ds[v.dims[1]].values):
            suffix = f"leg{label}" if v.dims[1] == "leg" else label
            out.append((f"{name}_{suffix}", v.units, v.values[:, k]))
    return out


def test_netcdf_is_compressed_and_identical(run, tmp_path):
    path = exports.export(run, tmp_path / "run.nc")
    plain = tmp_path / "plain.nc"
    run.to_netcdf(plain)
    assert path.stat().st_size < plain.stat().st_size  # (0.3 s: mostly header; 36 s: −37 %)
    with xr.open_dataset(path) as back:
        xr.testing.assert_identical(back.load(), run)
    import netCDF4

    with netCDF4.Dataset(path) as nc:
        assert all(nc[name].filters()["zlib"] for name in (*run.data_vars, "time"))


def test_mat_has_one_struct_per_variable_with_units(run, tmp_path):
    path = exports.export(run, tmp_path / "run.mat")
    mat = scipy.io.loadmat(path, simplify_cells=True)
    for name, v in run.data_vars.items():
        s = mat[name]
        np.testing.assert_array_equal(np.reshape(s["data"], v.shape), v.values, err_msg=name)
        assert s["units"] == v.units and s["long_name"] == v.long_name
        assert list(np.atleast_1d(s["dims"])) == list(v.dims)
    np.testing.assert_array_equal(mat["time"]["data"], run.time.values)
    assert mat["time"]["units"] == "s"
    assert list(mat["axis"]["data"]) == ["x", "y", "z"]
    assert list(mat["leg"]["data"]) == [1, 2, 3, 4, 5, 6]
    for key, value in run.attrs.items():  # the provenance too, text exactly
        got = mat["attributes"][key]
        if isinstance(value, str):
            assert got == value if value else np.size(got) == 0, key  # MATLAB's '' is 0×0
        else:
            assert got == value, key
    assert mat["force"]["data"].shape == (run.sizes["time"], 6)  # time down the rows


def test_csv_has_a_column_per_variable_and_leg_with_units(run, tmp_path):
    path = exports.export(run, tmp_path / "run.csv")
    frame = pd.read_csv(path)
    expected = _series(run)
    assert list(frame.columns) == [f"{c} [{u}]" for c, u, _ in expected]
    for (column, _unit, values), name in zip(expected, frame.columns, strict=True):
        np.testing.assert_array_equal(frame[name].to_numpy(), values, err_msg=column)
    assert "force_leg6 [N]" in frame and "attitude_pitch [rad]" in frame
    assert "valve_command_leg1 [1]" in frame


def test_parquet_has_the_table_with_units_and_attributes(run, tmp_path):
    path = exports.export(run, tmp_path / "run.parquet")
    table = pq.read_table(path)
    expected = _series(run)
    assert table.column_names == [c for c, _, _ in expected]
    for column, unit, values in expected:
        np.testing.assert_array_equal(table[column].to_numpy(), values, err_msg=column)
        assert table.schema.field(column).metadata[b"units"].decode() == unit
    meta = json.loads(table.schema.metadata[b"hydrohex"])
    assert meta["attributes"]["parameters_toml"] == run.attrs["parameters_toml"]
    assert meta["attributes"]["machine"] == "SRS"
    np.testing.assert_array_equal(meta["per_leg"]["end_stop_depth"]["values"],
                                  run.end_stop_depth.values)
    assert pd.read_parquet(path).shape == (run.sizes["time"], len(expected))


def test_run_writes_the_chosen_formats_and_export_converts(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--profile", "profile1", "--duration", "0.2", "--compare-with",
                 "none", "--actuator", "force_source", "--no-progress", "--output", str(out),
                 "--format", "mat,csv", "--format", "parquet"]) == 0
    assert sorted(p.name for p in out.iterdir() if p.name.startswith("run.")) == [
        "run.csv", "run.mat", "run.parquet"]
    capsys.readouterr()
    assert main(["run", "--profile", "profile1", "--duration", "0.2", "--compare-with",
                 "none", "--actuator", "force_source", "--no-progress", "--output",
                 str(out)]) == 0  # the default: .nc only, the earlier formats removed
    assert sorted(p.name for p in out.iterdir() if p.name.startswith("run.")) == ["run.nc"]
    assert main(["export", str(out / "run.nc"), "--format", "csv,mat"]) == 0
    assert f"wrote {out / 'run.csv'}, {out / 'run.mat'}" in capsys.readouterr().out
    ds = xr.load_dataset(out / "run.nc")
    frame = pd.read_csv(out / "run.csv")
    np.testing.assert_array_equal(frame["position_z [m]"], ds.position.sel(axis="z"))
    assert main(["export", str(out / "run.nc"), "--format", "parquet", "--output",
                 str(tmp_path / "other.parquet")]) == 0
    assert pq.read_table(tmp_path / "other.parquet").num_rows == ds.sizes["time"]


@pytest.mark.parametrize(("argv", "names"), [
    (["export", "{out}/run.nc", "--format", "xlsx"], ("--format 'xlsx'", "nc, mat, csv")),
    (["export", "{out}/missing.nc", "--format", "csv"], ("missing.nc: no such result",)),
    (["export", "{out}/notes.nc", "--format", "csv"],
     ("notes.nc: not a result file written by hydrohex (not NetCDF; give a run's .nc",)),
    (["export", "{out}/metrics.csv", "--format", "mat"],
     ("metrics.csv: not a result file written by hydrohex (not NetCDF;",)),
    (["animate", "{out}/metrics.csv", "--no-progress"],
     ("metrics.csv: not a result file written by hydrohex (not NetCDF;",)),
    (["export", "{out}/run.nc", "--format", "csv", "--output", "{out}/x.mat"],
     ("--output", "x.mat: the suffix .mat contradicts --format csv",)),
    (["export", "{out}/run.nc", "--output", "{out}/x.xlsx"],
     ("x.xlsx: no --format, and the suffix .xlsx names no format",)),
    (["export", "{out}/run.nc"], ("give --format (nc, mat, csv, parquet), or --output",)),
    (["export", "{out}/run.nc", "--format", "csv,mat", "--output", "{out}/x"],
     ("--output", "one file, but 2 formats")),
    (["export", "{out}/run.nc", "--format", "nc"], ("is the result itself",)),
    (["run", "--format", "xlsx", "--output", "{out}/r"], ("--format 'xlsx'",)),
])
def test_bad_exports_are_one_line_errors(argv, names, tmp_path, capsys, run):
    run.to_netcdf(tmp_path / "run.nc")
    (tmp_path / "notes.nc").write_text("not netcdf")
    (tmp_path / "metrics.csv").write_text(",indi\nleg_error_max_m,0.001\n")
    code, err = cli([a.format(out=tmp_path) for a in argv], capsys)
    assert_one_line_error(code, err, *names)
    assert "engine" not in err and "http" not in err  # not xarray's backend advice
    assert not (tmp_path / "run.mat").exists() and not (tmp_path / "r").exists()
    assert not (tmp_path / "x.mat").exists() and not list(tmp_path.glob("*.gif"))


def test_export_takes_the_format_from_the_suffix_of_output(tmp_path, capsys, run):
    run.to_netcdf(tmp_path / "run.nc")
    assert main(["export", str(tmp_path / "run.nc"), "--output", str(tmp_path / "m.mat")]) == 0
    assert f"wrote {tmp_path / 'm.mat'}" in capsys.readouterr().out
    assert "time" in scipy.io.loadmat(tmp_path / "m.mat")
    # a suffix that names no format is the user's name, when --format says the format
    assert main(["export", str(tmp_path / "run.nc"), "--format", "csv", "--output",
                 str(tmp_path / "table.txt")]) == 0
    assert (tmp_path / "table.txt").read_text().startswith("time [s]")
