"""Bad parameter files: every implausible, non-finite, mistyped, misshapen or missing value
and every unreadable file is refused with one line naming the file and the key (the
library's ParameterError; exit code 2 from the command line), and the shipped SRS set and
every variant the experiments build stay inside the plausible ranges."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hydrohex.parameters import ParameterError, load_parameters, parameters_from_dict
from hydrohex.parameters.plausibility import RANGES, WAIVER, check_machine
from tests.bad_inputs.helpers import (
    SRS_DICT,
    SRS_TEXT,
    assert_one_line_error,
    cli,
    srs_dict,
    with_value,
    without_key,
)

SRS = load_parameters("srs")
#: a section the SRS does not have is taken from the set that has it
OTHER_SETS = {"single_rod": load_parameters("single_rod")}
ARRAYS = {"cog_m", "upper_gimbals_m", "lower_gimbals_m", "modal_alpha", "modal_beta",
          "load_pressure_bias_pa", "spool_position_bias_m"}


def _srs_value(section: str, key: str):
    """The key's SRS value as TOML data (gimbals: the computed points)."""
    if key in ("upper_gimbals_m", "lower_gimbals_m"):
        pts = getattr(SRS.geometry, key[:-len("_m")])()
        return pts.tolist()
    if key in ("modal_alpha", "modal_beta"):
        return [1.0]
    machine = OTHER_SETS.get(section, SRS) if getattr(SRS, section) is None else SRS
    value = getattr(getattr(machine, section), key)
    return list(value) if isinstance(value, tuple) else value


def _beyond(r, side: str, old):
    """A value just outside the range ``r`` on ``side`` (an array: one entry outside)."""
    if side == "high":
        bad = r.high * 10 if r.high > 0 else r.high + 1.0
    else:
        bad = r.low / 10 if r.low > 0 else r.low - 1.0 if r.low == 0 else r.low * 10
    if isinstance(old, list):
        out = [list(v) if isinstance(v, list) else v for v in old]
        if isinstance(out[0], list):
            out[0][0] = bad
        else:
            out[0] = bad
        return out
    return bad


CASES = [(section, key, side) for section, keys in RANGES.items() for key, r in keys.items()
         for side in ("low", "high")
         if not (side == "low" and r.low == 0 and key in ("entrained_air_fraction",))
         and not (side == "low" and key == "polytropic_index")]


@pytest.mark.parametrize(("section", "key", "side"), CASES)
def test_an_implausible_value_is_refused_naming_key_range_and_waiver(section, key, side):
    data = srs_dict()
    r = RANGES[section][key]
    if section not in data:  # a section of another set, added to the SRS's
        data[section] = dataclasses.asdict(getattr(OTHER_SETS[section], section))
    data[section][key] = _beyond(r, side, _srs_value(section, key))
    with pytest.raises(ParameterError) as err:
        parameters_from_dict(data)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"[{section}] {key} = "), text
    assert "plausible range" in text and WAIVER in text, text


NUMERIC = sorted((s, k) for s, table in SRS_DICT.items() if isinstance(table, dict)
                 for k, v in table.items()
                 if isinstance(v, int | float) and not isinstance(v, bool))


@pytest.mark.parametrize(("section", "key"), NUMERIC)
def test_nan_is_refused_for_every_number(section, key):
    data = srs_dict()
    data[section][key] = float("nan")
    with pytest.raises(ParameterError, match=rf"^\[{section}\] {key} = nan: must be"):
        parameters_from_dict(data)


@pytest.mark.parametrize(("section", "key", "value", "message"), [
    ("platform", "mass_kg", "inf", "must be a finite number"),
    ("supply", "supply_pressure_pa", "-inf", "must be a finite number"),
    ("oil", "bulk_modulus_pa", '"0.8e9"', "must be a number"),
    ("oil", "density_kg_m3", "true", "must be a number"),
    ("line", "n_modes", "1.5", "must be an integer"),
    ("line", "steady_state_correction", '"yes"', "must be true or false"),
    ("sensors", "pressure_sensor_location", "3", "must be a string"),
    ("sensors", "pressure_sensor_location", '"cylinder"', "must be one of 'valve', 'chamber'"),
    ("platform", "cog_m", "[0.05, [0.0], -0.6]", "must be an array of 3 numbers"),
    ("platform", "cog_m", "[0.05, 0.0]", "has 2 entries, must be an array of 3 numbers"),
    ("platform", "cog_m", "[0.05, 0.0, 0.0, 1.0]", "has 4 entries"),
    ("platform", "cog_m", "0.05", "must be an array of 3 numbers"),
    ("platform", "cog_m", '["a", 0, 0]', "must be an array of 3 numbers"),
    ("platform", "cog_m", "[nan, 0, 0]", "must be a finite number"),
    ("platform", "inertia_xz_kg_m2", "9000.0", "not positive definite"),
    ("platform", "inertia_zz_kg_m2", "20000.0", "triangle inequality"),
    ("geometry", "upper_gimbals_m", "[[1, 0, 0], [0, 1, 0]]", "must be six finite (x, y, z)"),
    ("geometry", "upper_gimbals_m", "[1, 2, 3, 4, 5, 6]", "arrays of 3 numbers"),
    ("geometry", "lower_gimbals_m", "[[1, 0], [0, 1], [1, 1], [2, 2], [3, 3], [4, 4]]",
     "has 2 entries"),
    ("geometry", "upper_chord_m", "3.3", "must be shorter than the diameter"),
    ("geometry", "neutral_height_m", "1.0", "outside the stroke [stroke] jack_length_min_m"),
    ("stroke", "jack_length_max_m", "2.0", "must exceed jack_length_min_m"),
    ("actuator", "half_stroke_m", "0.6", "must equal half the [stroke] range"),
    ("actuator", "dead_volume_1_m3", "1e-5", "must exceed the buffer's swept volume"),
    ("actuator", "end_stop_damping_ramp_m", "0.06", "must be shorter than buffer_length_m"),
    ("supply", "supply_pressure_pa", "1e5", "must be below supply_pressure_pa"),
    ("oil", "vapour_pressure_pa", "1e5", "must be above [oil] vapour_pressure_pa"),
    ("oil", "entrained_air_fraction", "0.2", "outside the plausible range"),
    ("oil", "vapour_pressure_pa", "2e5", "outside the plausible range"),
    ("main_spool", "underlap_1_m", "2e-3", "must be smaller than stroke_max_m"),
    ("main_spool", "discharge_coefficient", "1.5", "outside the plausible range"),
    ("second_order_valve", "spool_stop_m", "1e-3", "must be at least rated_spool_stroke_m"),
    ("second_order_valve", "rated_spool_stroke_m", "1.6e-3",
     "must equal [main_spool] stroke_max_m"),
    ("three_stage_valve", "magnetic_spring_n_m_per_rad", "9.0",
     "must be below flexure_stiffness_n_m_per_rad"),
    ("three_stage_valve", "oil_density_kg_m3", "880.0", "must equal [oil] density_kg_m3"),
    ("line", "n_modes", "0", "must be an integer from 1 to 20"),
    ("line", "modal_alpha", "[1.0]", "give modal_alpha and modal_beta together"),
    ("line", "length_m", "0.015", "a line must be much longer than wide"),
    ("line", "density_kg_m3", "900.0", "must equal [oil] density_kg_m3"),
    ("sensors", "load_pressure_bias_pa", "[1.0, 2.0]", "one number or six"),
    ("sensors", "spool_position_bias_m", "[[1e-5], 0, 0, 0, 0, 0]", "must be an array"),
])
def test_a_wrong_value_is_refused_in_one_line_naming_file_and_key(tmp_path, section, key,
                                                                  value, message):
    path = tmp_path / "machine.toml"
    path.write_text(with_value(section, key, value), encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_parameters(path)
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"{path}: "), text
    assert key in text and message in text, text


@pytest.mark.parametrize(("section", "key"), [
    ("geometry", "upper_radius_m"), ("stroke", "buffer_length_m"), ("platform", "mass_kg"),
    ("legs", "piston_mass_kg"), ("oil", "bulk_modulus_pa"), ("actuator", "piston_area_m2"),
    ("supply", "supply_pressure_pa"), ("second_order_valve", "damping_ratio"),
    ("three_stage_valve", "nozzle_diameter_m"), ("line", "sound_speed_m_s"),
])
def test_a_missing_key_is_named(tmp_path, section, key):
    path = tmp_path / "machine.toml"
    path.write_text(without_key(section, key), encoding="utf-8")
    with pytest.raises(ParameterError, match=rf"\[{section}\] {key}: missing"):
        load_parameters(path)


@pytest.mark.parametrize(("text", "message"), [
    (SRS_TEXT.replace("mass_kg = 4000.0", "mass_kgs = 4000.0"),
     "[platform] mass_kgs: unknown key (did you mean 'mass_kg'?)"),
    (SRS_TEXT.replace("[geometry]", "[geometry_]"), "geometry_: unknown section or key"),
    (SRS_TEXT.replace("[stroke]", "[strok]"), "did you mean 'stroke'"),
    ('name = "x"\n' + SRS_TEXT.split("[stroke]")[0].split('name = "SRS"')[1],
     "[stroke]: missing section"),
    (SRS_TEXT.replace('name = "SRS"', "name = 5"), "name = 5: must be a string"),
    (SRS_TEXT.replace('name = "SRS"', 'name = "SRS"\nplatform = 5').replace(
        "[platform]", "[platform_old]"), "unknown section or key"),
    (SRS_TEXT + "\n[checks]\nplausibility = \"no\"\n", "[checks] plausibility = 'no'"),
    (SRS_TEXT + "\n[checks]\nplausible = false\n", "[checks] plausible: unknown key"),
    (SRS_TEXT.replace('name = "SRS"', 'name = "SRS"\nchecks = 5'), "[checks]: must be a table"),
])
def test_unknown_missing_and_mistyped_sections_are_named(tmp_path, text, message):
    path = tmp_path / "machine.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_parameters(path)
    assert message in str(err.value) and str(path) in str(err.value)


# ------------------------------------------------------------------ unreadable files

def _latin1(path):
    path.write_bytes(SRS_TEXT.replace('name = "SRS"', 'name = "Café"').encode("latin-1"))


def _syntax(path):
    path.write_text(SRS_TEXT.replace("mass_kg = 4000.0", "mass_kg = = 4000.0"))


def _binary(path):
    path.write_bytes(bytes(range(256)))


def _folder(path):
    path.mkdir()


def _empty(path):
    path.write_text("")


def _missing(path):
    pass


def _duplicate(path):
    path.write_text(SRS_TEXT.replace("mass_kg = 4000.0", "mass_kg = 4000.0\nmass_kg = 1.0"))


FILES = [(_latin1, "not UTF-8 text (byte 0xe9 on line 9)"),
         (_syntax, "not valid TOML: Invalid value (at line"),
         (_binary, "not UTF-8 text"), (_folder, "is a folder, not a parameter file"),
         (_empty, "[geometry]: missing section"),
         (_missing, "no such parameter file (built-in sets: srs, single_rod)"),
         (_duplicate, "not valid TOML")]


@pytest.mark.parametrize(("make", "message"), FILES, ids=[f.__name__ for f, _ in FILES])
def test_an_unreadable_file_is_named_by_the_loader(tmp_path, make, message):
    path = tmp_path / "machine.toml"
    make(path)
    with pytest.raises(ParameterError) as err:
        load_parameters(path)
    text = str(err.value)
    assert text.startswith(str(path)) and message in text and "\n" not in text, text


@pytest.mark.parametrize(("make", "message"), FILES, ids=[f.__name__ for f, _ in FILES])
def test_an_unreadable_file_is_one_line_from_params_check(tmp_path, capsys, make, message):
    path = tmp_path / "machine.toml"
    make(path)
    assert_one_line_error(*cli(["params", "check", str(path)], capsys), str(path), message)


@pytest.mark.parametrize(("make", "message"), FILES[:4], ids=[f.__name__ for f, _ in FILES[:4]])
def test_an_unreadable_file_given_by_params_stops_the_run_before_it_starts(
        tmp_path, capsys, make, message):
    path = tmp_path / "machine.toml"
    make(path)
    out = tmp_path / "out"
    assert_one_line_error(*cli(["run", "--params", str(path), "--output", str(out),
                                "--no-progress"], capsys), str(path), message)
    assert not out.exists()


def test_a_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "machine.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SRS_TEXT.encode())
    assert load_parameters(path).platform.mass_kg == 4000.0


@pytest.mark.parametrize("source", [None, 5, 2.0, ["srs"]])
def test_a_source_that_is_no_name_nor_path(source):
    with pytest.raises(ParameterError, match="a built-in set's name"):
        load_parameters(source)


def test_a_document_that_is_no_table():
    with pytest.raises(ParameterError, match="must be a table of sections"):
        parameters_from_dict([1, 2])


# ------------------------------------------------------------------ the waiver

EXTREME = with_value("supply", "supply_pressure_pa", "1e12")


def test_the_waiver_in_the_file_lets_a_deliberate_extreme_through(tmp_path):
    path = tmp_path / "extreme.toml"
    path.write_text(EXTREME + "\n[checks]\nplausibility = false\n")
    assert load_parameters(path).supply.supply_pressure_pa == 1e12
    path.write_text(EXTREME + "\n[checks]\nplausibility = true\n")
    with pytest.raises(ParameterError, match=r"supply_pressure_pa = 1000000000000\.0: outside"):
        load_parameters(path)


def test_the_loaders_keyword_is_the_waiver_too(tmp_path):
    path = tmp_path / "extreme.toml"
    path.write_text(EXTREME)
    with pytest.raises(ParameterError, match=r"1 … 1000 bar|100000 … 1e\+08 Pa"):
        load_parameters(path)
    assert load_parameters(path, plausibility=False).supply.supply_pressure_pa == 1e12


def test_the_waiver_keeps_the_physical_checks(tmp_path):
    path = tmp_path / "extreme.toml"
    path.write_text(with_value("platform", "mass_kg", "-1.0") + "\n[checks]\n"
                    "plausibility = false\n")
    with pytest.raises(ParameterError, match=r"\[platform\] mass_kg = -1.0: must be a "
                                             "positive number"):
        load_parameters(path)


def test_with_the_waiver_an_overflow_is_named_by_its_section():
    data = srs_dict()
    data["line"]["radius_m"], data["line"]["length_m"] = 1e200, 1e300
    with pytest.raises(ParameterError, match=r"^\[line\]"):
        parameters_from_dict(data, plausibility=False)


# ------------------------------------------------------------------ nothing shipped refused

def test_every_shipped_parameter_file_is_plausible():
    from pathlib import Path

    import hydrohex
    from hydrohex.cueing import load_cueing_parameters

    files = sorted(Path(hydrohex.__file__).parent.rglob("*.toml"))
    assert files
    for path in files:
        if path.name == "cueing.toml":  # the motion-cueing set, not a machine
            load_cueing_parameters(path)
        else:
            check_machine(load_parameters(path))


def test_every_variant_the_experiments_build_is_plausible():
    """Each run of every experiment (full and quick): its plant and its belief."""
    from hydrohex.experiments import EXPERIMENTS, build_scenario
    from hydrohex.simulation.rig import with_design_laps

    seen = set()
    for e in EXPERIMENTS.values():
        for quick in (False, True):
            for _, _, settings in e.runs(quick):
                if settings.get("kind", "engine") != "engine":
                    check_machine(with_design_laps(SRS))
                    continue
                key = repr(sorted(settings.items()))
                if key in seen:
                    continue
                seen.add(key)
                scn = build_scenario(settings)
                check_machine(scn.machine)
                check_machine(scn.belief)
    assert len(seen) > 50


@pytest.mark.parametrize(("path", "value"), [
    ("platform__mass_kg", 4000 * 0.7), ("platform__mass_kg", 4000 * 1.5),
    ("platform__mass_kg", 4000 + 410.0), ("oil__bulk_modulus_pa", 0.4e9),
    ("oil__bulk_modulus_pa", 1.8e9), ("sensors__load_pressure_noise_variance", 1e-6),
    ("second_order_valve__natural_frequency_hz", 75.0),
    ("second_order_valve__natural_frequency_hz", 225.0),
    ("sensors__spool_position_bias_m", (2e-5,) * 6),
])
def test_the_variants_a_study_makes_stay_plausible(path, value):
    """Mass −30 … +50 % and a payload, bulk modulus halved or pure oil, ten times the
    pressure noise, a valve half or 1.5 × as fast, a 20 µm spool bias."""
    check_machine(SRS.replace_path(**{path: value}))


def test_check_machine_names_a_variant_built_in_code():
    extreme = dataclasses.replace(SRS, second_order_valve=dataclasses.replace(
        SRS.second_order_valve, natural_frequency_hz=1e-6))
    with pytest.raises(ParameterError, match="natural_frequency_hz = 1e-06: outside"):
        check_machine(extreme)
    assert np.isfinite(SRS.platform.mass_kg)
