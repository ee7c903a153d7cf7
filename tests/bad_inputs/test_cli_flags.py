"""Bad command-line flags: exit code 2 and one line naming the flag (argparse's usage
errors too), before any simulation starts; no output folder left behind."""

from __future__ import annotations

import pytest

from tests.bad_inputs.helpers import assert_one_line_error, cli

RUN = ["run", "--no-progress", "--compare-with", "none"]

CASES = [
    # argparse: one line too, naming the argument
    (["bogus"], ("argument command: invalid choice: 'bogus'",)),
    ([], ("the following arguments are required: command",)),
    (["run", "--profile", "profile9"], ("argument --profile: invalid choice: 'profile9'",)),
    (["run", "--duration", "five"], ("argument --duration: invalid float value: 'five'",)),
    (["run", "--seed", "1.5"], ("argument --seed: invalid int value: '1.5'",)),
    (["run", "--bogus"], ("unrecognized arguments: --bogus",)),
    (["run", "--output", ""], ("--output: an empty name",)),
    (["run", "--output", "  "], ("--output: an empty name",)),
    (["analyze", "spectrum"], ("argument what: invalid choice: 'spectrum'",)),
    (["analyze", "map", "--poses", "many"], ("argument --poses: invalid int value",)),
    (["params", "print"], ("argument action: invalid choice: 'print'",)),
    (["sweep"], ("the following arguments are required: key",)),
    (["sweep", "F1", "--repetitions", "two"], ("argument --repetitions: invalid int",)),
    # run: values
    ([*RUN, "--duration", "-1"], ("duration_s = -1.0: must be a positive number",)),
    ([*RUN, "--duration", "0"], ("duration_s = 0.0: must be a positive number",)),
    ([*RUN, "--duration", "nan"], ("duration_s = nan: must be a positive number",)),
    ([*RUN, "--duration", "inf"], ("duration_s = inf: must be a positive number",)),
    ([*RUN, "--duration", "1e-6"], ("duration_s = 1e-06: shorter than one outer-loop",)),
    ([*RUN, "--duration", "1e9"], ("needs about", "GiB")),
    ([*RUN, "--seed", "4294967296"], ("seed = 4294967296: must be 0 … 2³² − 1",)),
    ([*RUN, "--seed", "-1"], ("seed = -1: must be 0",)),
    # a block name: the option blamed, the closest name suggested, user blocks as in --help
    ([*RUN, "--actuator", "magic"], ("--actuator 'magic': unknown; valid: force_source",
                                     ", or a user's block 'file.py:NAME' / 'module:NAME'")),
    ([*RUN, "--valve", "magic"], ("--valve 'magic': unknown",)),
    ([*RUN, "--line", "magic"], ("--line 'magic': unknown",)),
    ([*RUN, "--inner", "magic"], ("--inner 'magic': unknown",)),
    ([*RUN, "--inner", "cdpp"], ("--inner 'cdpp': unknown (did you mean 'cdp'?); valid:",)),
    ([*RUN, "--outer", "lqr"], ("--outer 'lqr': unknown; valid: adaptive",)),
    ([*RUN, "--supervisor", "safe"], ("--supervisor 'safe': unknown (did you mean 'safety'?)",)),
    (["run", "--no-progress", "--compare-with", "lqr"], ("--compare-with 'lqr': unknown",)),
    (["run", "--no-progress", "--compare-with", "indy"],
     ("--compare-with 'indy': unknown (did you mean 'indi'?); valid: adaptive",
      "or a user's block 'file.py:NAME' / 'module:NAME'")),
    ([*RUN, "--inner", "missing.py:MINE"], ("--inner 'missing.py:MINE': no file", "missing.py")),
    ([*RUN, "--inner", "hydrohex.nomodule:MINE"],
     ("--inner 'hydrohex.nomodule:MINE': cannot import module 'hydrohex.nomodule'",)),
    ([*RUN, "--actuator", "hydraulic", "--inner", "passthrough"],
     ("inner_controller = 'passthrough' does not fit actuator = 'hydraulic'",)),
    ([*RUN, "--actuator", "force_source", "--inner", "indi"],
     ("inner_controller = 'indi' does not fit actuator = 'force_source'",)),
    ([*RUN, "--params", "missing.toml"], ("missing.toml: no such parameter file",)),
    ([*RUN, "--params", "."], (".: is a folder, not a parameter file",)),
    ([*RUN, "--scenario", "missing.toml"], ("--scenario missing.toml: no such file",)),
    ([*RUN, "--scenario", "."], (".: is a folder, not a scenario file",)),
    ([*RUN, "--output", "a_file"], ("--output a_file: exists and is not a folder",)),
    ([*RUN, "--set", "sensors.jack_velocity_source=bogus"],
     ("jack_velocity_source = 'bogus': must be one of 'true', 'estimated'",)),
    ([*RUN, "--set", "sensors.pressure_sensor_location=pipe"], ("must be one of 'valve', ",)),
    # analyze: plausible beliefs, counts, α
    (["analyze", "eigenvalues", "--mass-scale", "1e9"],
     ("--mass-scale 1000000000.0: outside the plausible range 0.1 … 10",)),
    (["analyze", "eigenvalues", "--mass-scale", "0"], ("--mass-scale 0.0: outside",)),
    (["analyze", "eigenvalues", "--mass-scale", "-1"], ("--mass-scale -1.0: outside",)),
    (["analyze", "eigenvalues", "--mass-scale", "nan"], ("--mass-scale nan: outside",)),
    (["analyze", "eigenvalues", "--cog-offset-x", "1e9"],
     ("--cog-offset-x 1000000000.0: outside the plausible range -50 … 50 m",)),
    (["analyze", "map", "--cog-offset-x=-inf"], ("--cog-offset-x -inf: outside",)),
    (["analyze", "map", "--poses", "0"], ("--poses 0: must be 1 … 100000",)),
    (["analyze", "map", "--poses", "-5"], ("--poses -5: must be 1",)),
    (["analyze", "map", "--poses", "10000000"], ("--poses 10000000: must be 1 … 100000",)),
    (["analyze", "indi", "--alpha", "0"], ("--alpha 0.0: must be positive",)),
    (["analyze", "indi", "--alpha", "-0.5"], ("--alpha -0.5: must be positive",)),
    (["analyze", "indi", "--alpha", "nan"], ("--alpha nan: must be positive",)),
    (["analyze", "indi", "--alpha", "1e9"], ("--alpha 1000000000.0: outside",)),
    (["analyze", "bode", "--line", "rigid"], ("line = 'rigid'", "valid: modal, none")),
    (["analyze", "bode", "--output", "a_file"], ("--output a_file: a_file exists and is not "
                                                 "a folder",)),
    (["analyze", "map", "--output", "a_file/x"], ("--output a_file/x: a_file exists",)),
    # analyze: an option the analysis does not read
    (["analyze", "eigenvalues", "--opening", "0.5"],
     ("--opening: only for analyze loop (not eigenvalues)",)),
    (["analyze", "eigenvalues", "--opening", "0"], ("--opening: only for analyze loop",)),
    (["analyze", "loop", "--mass-scale", "5", "--alpha", "3", "--poses", "7"],
     ("--mass-scale: only for analyze eigenvalues, map;", "--poses: only for analyze map;",
      "--alpha: only for analyze indi (not loop)")),
    (["analyze", "bode", "--no-filter"], ("--no-filter: only for analyze loop (not bode)",)),
    (["analyze", "map", "--line", "none"], ("--line: only for analyze bode (not map)",)),
    (["analyze", "indi", "--set", "platform.mass_kg=4000"],
     ("--set: only for analyze eigenvalues, map, bode, loop (not indi)",)),
    (["analyze", "indi", "--params", "srs"], ("--params: only for analyze eigenvalues",)),
    # sweeps, experiments, reproduce
    (["experiment", "X9"], ("experiment 'X9': unknown; valid: M1",)),
    (["experiment", "f6"], ("experiment 'f6': unknown",)),
    (["sweep", "F1", "--workers", "0"], ("--workers 0: must be at least 1",)),
    (["sweep", "F1", "--workers", "-1"], ("--workers -1: must be at least 1",)),
    (["sweep", "F1", "--repetitions", "0"], ("--repetitions 0: must be at least 1",)),
    (["sweep", "F1", "--repetitions", "-2"], ("--repetitions -2: must be at least 1",)),
    (["sweep", "F1", "--scheduler", "foo"], ("--scheduler foo: ",)),
    (["sweep", "F1", "--output", "a_file"], ("--output a_file: a_file exists and is not a "
                                             "folder",)),
    (["sweep", "F1", "--output", "a_file/below"], ("--output a_file/below: a_file exists",)),
    (["experiment", "S5", "--output", "a_file"], ("a_file exists and is not a folder",)),
    (["reproduce", "--workers", "0"], ("--workers 0: must be at least 1",)),
    (["reproduce", "--output", "a_file"], ("a_file exists and is not a folder",)),
    (["params", "check", "missing.toml"], ("missing.toml: no such parameter file",)),
    (["params", "show", "."], (".: is a folder, not a parameter file",)),
]


@pytest.mark.parametrize(("argv", "names"), CASES, ids=[f"f{i}" for i in range(len(CASES))])
def test_a_bad_flag_is_one_line_naming_it(tmp_path, capsys, monkeypatch, argv, names):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a_file").write_text("not a folder")
    if argv[:1] == ["run"] and "--output" not in argv:
        argv = [*argv, "--output", "out"]
    assert_one_line_error(*cli(argv, capsys), *names)
    assert not (tmp_path / "out").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
