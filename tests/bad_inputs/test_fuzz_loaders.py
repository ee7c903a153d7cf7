"""Property-based fuzzing of the TOML loaders (hypothesis, derandomized: the same examples
on every run). Random mutations of the SRS file — a value's type changed, NaN, infinities,
huge, tiny, negative or rescaled numbers, removed keys and sections, unknown keys, arrays
of the wrong length or ragged, broken TOML text — must either load or raise the documented
error (:class:`ParameterError` for parameter files, ``ValueError`` for scenario settings)
whose one-line message names a mutated key or its section; never another exception."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydrohex.parameters import ParameterError, load_parameters, parameters_from_dict
from tests.bad_inputs.helpers import SRS_DICT, SRS_TEXT, srs_dict

FUZZ = settings(max_examples=150, derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow])

#: Every (section, key) of the SRS file, and the optional keys it leaves out.
LEAVES = sorted({(s, k) for s, table in SRS_DICT.items() if isinstance(table, dict)
                 for k in table}
                | {("geometry", "upper_gimbals_m"), ("geometry", "lower_gimbals_m"),
                   ("line", "modal_alpha"), ("line", "modal_beta"),
                   ("sensors", "spool_position_bias_m")})
SECTIONS = sorted(s for s, table in SRS_DICT.items() if isinstance(table, dict))

KINDS = ("nan", "inf", "-inf", "huge", "-huge", "tiny", "zero", "negative", "scale", "text",
         "bool", "table", "int", "array", "ragged", "nested", "remove")


def _mutated_value(kind: str, old, factor: float, length: int):
    number = old if isinstance(old, int | float) and not isinstance(old, bool) else 1.0
    return {
        "nan": math.nan, "inf": math.inf, "-inf": -math.inf, "huge": 1e300,
        "-huge": -1e300, "tiny": 1e-300, "zero": 0.0, "negative": -abs(number) - 1e-3,
        "scale": number * factor, "text": "abc", "bool": True, "table": {"a": 1.0},
        "int": 7, "array": [factor] * length, "ragged": [1.0, [2.0, 3.0], 4.0],
        "nested": [[factor] * 3] * length,
    }[kind]


mutation = st.one_of(
    st.tuples(st.just("leaf"), st.sampled_from(LEAVES), st.sampled_from(KINDS),
              st.floats(1e-12, 1e12), st.integers(0, 8)),
    st.tuples(st.just("section"), st.sampled_from(SECTIONS),
              st.sampled_from(("remove", "scalar", "unknown_key", "list")),
              st.just(1.0), st.just(0)),
    st.tuples(st.just("top"), st.just("name"), st.sampled_from(("number", "table")),
              st.just(1.0), st.just(0)),
)


def _apply(data: dict, m) -> set[str]:
    """Apply mutation ``m``; the names a message about it may give."""
    where, target, kind, factor, length = m
    if where == "top":
        data["name"] = 5 if kind == "number" else {"a": 1}
        return {"name"}
    if where == "section":
        if kind == "remove":
            data.pop(target, None)
        elif kind == "scalar":
            data[target] = 5.0
        elif kind == "list":
            data[target] = [1.0, 2.0]
        elif isinstance(data.get(target), dict):
            data[target]["bogus_key"] = 1.0
        return {f"[{target}]", "bogus_key"}
    section, key = target
    table = data.get(section)
    if not isinstance(table, dict):
        return {f"[{section}]"}
    if kind == "remove":
        table.pop(key, None)
    else:
        table[key] = _mutated_value(kind, table.get(key), factor, length)
    return {key, f"[{section}]"}


def _check(data: dict, names: set[str], plausibility: bool) -> None:
    try:
        parameters_from_dict(data, plausibility=plausibility)
    except ParameterError as exc:
        text = str(exc)
        assert "\n" not in text, text
        assert any(name in text for name in names), f"{names} not in: {text}"


@FUZZ
@given(st.lists(mutation, min_size=1, max_size=3))
def test_mutated_parameter_sets_load_or_name_a_mutated_key(mutations):
    data, names = srs_dict(), set()
    for m in mutations:
        names |= _apply(data, m)
    _check(data, names, plausibility=True)


@FUZZ
@given(st.lists(mutation, min_size=1, max_size=3))
def test_without_the_plausibility_checks_too(mutations):
    """``[checks] plausibility = false`` lets extremes through to the physical checks, which
    must still give the documented error (an overflow is named by its section)."""
    data, names = srs_dict(), set()
    for m in mutations:
        names |= _apply(data, m)
    data["checks"] = {"plausibility": False}
    _check(data, names, plausibility=True)


TOKENS = ("", "=", "[", "]", "nan", "inf", "1e999", "-1e999", "'x", '"x', "0x10", "1_000",
          "true", "[1,", "{a = 1}", "[[1], 2]", "1979-05-27", "\\u00e9", "# c", "1.0.0",
          "[1, 2, 3, 4, 5, 6, 7]")


@FUZZ
@given(st.integers(0, 10_000), st.sampled_from(TOKENS))
def test_broken_parameter_file_text_names_the_file(tmp_path_factory, position, token):
    """A value's text replaced by a random token: the file loads or its error is one line
    naming the file (TOML syntax) or the key."""
    lines = SRS_TEXT.splitlines()
    values = [i for i, line in enumerate(lines) if " = " in line and not line.startswith("#")]
    i = values[position % len(values)]
    key = lines[i].split(" = ")[0].strip()
    lines[i] = f"{key} = {token}"
    path = tmp_path_factory.mktemp("fuzz") / "machine.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    try:
        load_parameters(path)
    except ParameterError as exc:
        text = str(exc)
        assert "\n" not in text and text.startswith(str(path)), text
        assert key in text or "not valid TOML" in text, text


# ------------------------------------------------------------------ scenario settings

SCENARIO_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**40, 2**40),
    st.booleans(), st.sampled_from(("srs", "profile1", "hydraulic", "indi", "abc", "")),
    st.lists(st.floats(-1.0, 1.0), max_size=7), st.just({"a": 1}), st.just({}))


def _scenario_keys():
    from hydrohex.experiments.runs import SETTINGS

    skip = {"params", "trajectory", "block_settings", "kind"}  # files and user blocks
    return sorted(k for k in SETTINGS if k not in skip)


@settings(max_examples=120, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(_scenario_keys()), SCENARIO_VALUES, min_size=1,
                       max_size=3))
def test_random_scenario_settings_build_or_name_a_key(settings_):
    """Random settings (random types and values): the scenario builds, or the error is a
    ValueError naming one of the keys — never a TypeError, KeyError or numpy's message."""
    from hydrohex.experiments.runs import build_scenario

    try:
        build_scenario({"actuator": "hydraulic", "inner_controller": "indi", **settings_})
    except ValueError as exc:
        text = str(exc)
        assert "\n" not in text, text
        # the key, or an option of a table it gives (profile_kwargs = {a = 1}: 'a')
        names = {*settings_, *(k for v in settings_.values() if isinstance(v, dict)
                               for k in v)}
        assert any(k in text for k in names) or "trajectory refused" in text, \
            f"{sorted(names)} not in: {text}"


@pytest.mark.parametrize("key", [k for k in _scenario_keys() if k != "profile_kwargs"])
def test_every_scenario_key_refuses_a_table(key):
    from hydrohex.experiments.runs import check_settings

    with pytest.raises(ValueError, match=key):
        check_settings({key: {"a": 1}})
