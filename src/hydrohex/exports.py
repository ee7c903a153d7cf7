"""A run's dataset as files: compressed NetCDF, MATLAB ``.mat``, time-series CSV, Parquet.

Every ``.nc`` hydrohex writes goes through :func:`write_netcdf` (zlib, level 4, with the
byte shuffle: lossless; a 36 s flagship run's 30.0 MB become 18.7 MB: the low mantissa
bits of simulated, noisy float64 signals are random to any lossless coder, and zlib's
level 9 gains less than 1 % more).

:func:`export` writes one of :data:`FORMATS`:

``nc``
    The dataset itself (every variable, coordinate and attribute), compressed.
``mat``
    For MATLAB (``scipy.io.savemat``, format 5): one struct per variable with the fields
    ``data`` (time down the rows), ``units``, ``long_name`` and ``dims`` (a cell array of
    the dimension names), one struct per coordinate (``leg``, ``axis``, ``angle`` as cell
    arrays of text) and ``attributes``, a struct of the dataset's attributes (the
    provenance: ``parameters_toml``, ``scenario_toml``, ``hydrohex_version``, …).
    ``s = load("run.mat"); plot(s.time.data, s.force.data(:, 1))``.
``csv``
    The time series, one column per variable and leg / axis / angle, the unit in the
    header: ``time [s]``, ``force_leg1 [N]``, ``position_z [m]``, ``attitude_pitch [rad]``
    …; floats written exactly (shortest round-trip text). The per-leg counters
    (``cavitation_count``, …) and the attributes are no time series: they are in the other
    formats.
``parquet``
    The same table, the columns named without the unit; each column's ``units`` and
    ``long_name`` in its field metadata, and the file's metadata ``hydrohex`` a JSON
    document of the attributes and the per-leg variables.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

FORMATS = ("nc", "mat", "csv", "parquet")
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}


def write_netcdf(ds, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` as NetCDF-4, every numeric variable zlib-compressed."""
    encoding = {name: dict(COMPRESSION) for name, v in ds.variables.items()
                if v.dtype.kind in "fiub" and v.ndim > 0}
    ds.to_netcdf(path, encoding=encoding)
    return Path(path)


def _columns(ds) -> list[tuple[str, str, np.ndarray, dict]]:
    """The time series of ``ds``: (column, variable, values, attributes) per column."""
    out = [("time", "time", ds.time.values, dict(ds.time.attrs))]
    for name, v in ds.data_vars.items():
        if not v.dims or v.dims[0] != "time" or v.ndim > 2:
            continue
        if v.ndim == 1:
            out.append((name, name, v.values, dict(v.attrs)))
            continue
        other = v.dims[1]
        for k, label in enumerate(ds[other].values):
            suffix = f"leg{label}" if other == "leg" else str(label)
            out.append((f"{name}_{suffix}", name, v.values[:, k], dict(v.attrs)))
    return out


def time_table(ds, units_in_names: bool = False):
    """The dataset's time series as a wide ``pandas.DataFrame`` (see the module's text)."""
    import pandas as pd

    columns = {}
    for column, _, values, attrs in _columns(ds):
        unit = attrs.get("units", "")
        columns[f"{column} [{unit}]" if units_in_names and unit else column] = values
    return pd.DataFrame(columns)


def _per_leg(ds) -> dict:
    return {name: {"dims": list(v.dims), "values": v.values.tolist(), **_text(v.attrs)}
            for name, v in ds.data_vars.items() if "time" not in v.dims}


def _text(attrs: dict) -> dict:
    """Attributes as JSON-able values."""
    out = {}
    for key, value in attrs.items():
        out[key] = value.item() if isinstance(value, np.generic) else (
            value.tolist() if isinstance(value, np.ndarray) else value)
    return out


def write_csv(ds, path: str | Path) -> Path:
    time_table(ds, units_in_names=True).to_csv(path, index=False)
    return Path(path)


def write_parquet(ds, path: str | Path) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = _columns(ds)
    table = pa.Table.from_pandas(time_table(ds), preserve_index=False)
    fields = [table.schema.field(i).with_metadata(
        {"units": attrs.get("units", ""), "long_name": attrs.get("long_name", ""),
         "variable": variable}) for i, (_, variable, _, attrs) in enumerate(cols)]
    meta = {"hydrohex": json.dumps({"attributes": _text(ds.attrs), "per_leg": _per_leg(ds)})}
    table = table.cast(pa.schema(fields, metadata=meta))
    pq.write_table(table, path, compression="zstd")
    return Path(path)


def _cell(values) -> np.ndarray:
    out = np.empty(len(values), dtype=object)
    out[:] = [str(v) for v in values]
    return out


def write_mat(ds, path: str | Path) -> Path:
    from scipy.io import savemat

    content: dict = {}
    for name, v in ds.coords.items():
        data = _cell(v.values) if v.dtype.kind in "OUS" else v.values
        content[name] = {"data": data, "units": v.attrs.get("units", ""),
                         "long_name": v.attrs.get("long_name", ""), "dims": _cell(v.dims)}
    for name, v in ds.data_vars.items():
        content[name] = {"data": v.values, "units": v.attrs.get("units", ""),
                         "long_name": v.attrs.get("long_name", ""), "dims": _cell(v.dims)}
    content["attributes"] = {k: (str(v) if isinstance(v, str) else v)
                             for k, v in _text(ds.attrs).items()}
    savemat(path, content, appendmat=False, long_field_names=True, oned_as="column",
            do_compression=True)
    return Path(path)


WRITERS = {"nc": write_netcdf, "mat": write_mat, "csv": write_csv, "parquet": write_parquet}


def check_formats(formats) -> list[str]:
    """The formats of ``--format`` (``nc,mat`` or a list), each known; in the given order,
    without repeats."""
    names = [formats] if isinstance(formats, str) else list(formats)
    out: list[str] = []
    for item in names:
        for name in (part.strip().lower().lstrip(".") for part in str(item).split(",")):
            if name not in FORMATS:
                raise ValueError(f"--format {name or item!r}: unknown format; valid: "
                                 f"{', '.join(FORMATS)}")
            if name not in out:
                out.append(name)
    return out


def export(ds, path: str | Path, fmt: str | None = None) -> Path:
    """Write ``ds`` to ``path`` in ``fmt`` (default: from the suffix: ``.nc``, ``.mat``,
    ``.csv``, ``.parquet``)."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".").lower()
    if fmt not in WRITERS:
        raise ValueError(f"{path}: unknown format {fmt!r}; valid: {', '.join(FORMATS)}")
    return WRITERS[fmt](ds, path)


#: The first bytes of a NetCDF file: classic (CDF-1, -2, -5) or NetCDF-4 (HDF5).
NETCDF_SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def check_netcdf(path: str | Path) -> Path:
    """``path``, refused in one line when it is not a NetCDF file (a run's ``.nc``): by its
    first bytes, before xarray tries every backend and answers with its installation
    advice."""
    path = Path(path)
    with open(path, "rb") as f:
        head = f.read(8)
    if not head.startswith(NETCDF_SIGNATURES):
        raise ValueError(f"{path}: not a result file written by hydrohex (not NetCDF"
                         f"{', empty' if not head else ''}; give a run's .nc, e.g. run.nc)")
    return path


def _one_reason(exc: BaseException) -> str:
    """An exception's text without xarray's backend advice (``Consider explicitly …``)."""
    text = " ".join(str(exc).split())
    return text.split(" Consider explicitly selecting")[0].rstrip(". ")


def load_result(path: str | Path):
    """A run's NetCDF result, loaded; a file that is not one is a one-line ``ValueError``
    naming it."""
    import xarray as xr

    path = check_netcdf(path)
    try:
        return xr.load_dataset(path)
    except Exception as exc:  # truncated, not hydrohex's, …: one line naming the file
        raise ValueError(f"{path}: not a readable NetCDF result ({type(exc).__name__}: "
                         f"{_one_reason(exc)})") from None


def output_formats(formats, output: str | Path | None) -> list[str]:
    """The formats of ``hydrohex export``: ``--format``'s, or, without it, the one the
    suffix of ``--output`` names; a suffix naming another format than ``--format`` is
    refused (a CSV in ``x.mat``)."""
    suffix = Path(output).suffix.lower().lstrip(".") if output is not None else ""
    if formats is None or formats == []:
        if output is None:
            raise ValueError("give --format (nc, mat, csv, parquet), or --output FILE with "
                             "one of their suffixes")
        if suffix not in FORMATS:
            raise ValueError(f"--output {output}: no --format, and the suffix "
                             f"{'.' + suffix if suffix else '(none)'} names no format; "
                             f"give --format or a suffix: {', '.join(FORMATS)}")
        return [suffix]
    formats = check_formats(formats)
    if output is not None and len(formats) > 1:
        raise ValueError(f"--output {output}: one file, but {len(formats)} formats; leave "
                         "--output out to write each beside the result")
    if output is not None and suffix in FORMATS and suffix != formats[0]:
        raise ValueError(f"--output {output}: the suffix .{suffix} contradicts --format "
                         f"{formats[0]}; name the file .{formats[0]}, or leave --format out "
                         "to write what the suffix says")
    return formats


def convert(result: str | Path, formats, output: str | Path | None = None) -> list[Path]:
    """``hydrohex export``: a result file (a run's ``.nc``) written in ``formats``, each
    beside it with the format's suffix (or to ``output``, for one format; without
    ``formats``, the one its suffix names); the files written. Every bad input is one
    ``ValueError`` naming it."""
    from hydrohex.output_folders import atomic_write

    result = Path(result)
    formats = output_formats(formats, output)
    if not result.is_file():
        raise ValueError(f"{result}: no such result file (a run's .nc)")
    ds = load_result(result)
    written = []
    for fmt in formats:
        path = Path(output) if output is not None else result.with_suffix(f".{fmt}")
        if path.resolve() == result.resolve():
            raise ValueError(f"{path}: is the result itself; give --output")
        if path.is_dir():
            raise ValueError(f"--output {path}: is a folder; give the file to write")
        atomic_write(path, lambda p, f=fmt: export(ds, p, f))
        written.append(path)
    return written
