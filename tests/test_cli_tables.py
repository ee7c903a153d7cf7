"""The console tables of ``hydrohex experiment`` / ``sweep``: within 80 columns, in
readable units, the spread in the means' row order."""

from __future__ import annotations

from hydrohex.cli import main
from hydrohex.experiments import EXPERIMENTS


def test_sweep_tables_fit_80_columns_and_the_spread_keeps_the_row_order(tmp_path, capsys):
    assert main(["sweep", "S4", "--repetitions", "2", "--workers", "1", "--no-progress",
                 "--output", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert max(map(len, lines)) <= 80, out
    levels = list(EXPERIMENTS["S4"].levels)  # α = 0.45, 0.55, 1.0, 2.0: not alphabetical
    means = lines.index(next(ln for ln in lines if ln.startswith("level")))
    spread = lines.index(next(ln for ln in lines if ln.startswith("standard deviation")))
    assert "% A_p P_s" in lines[means + 1]  # the force error in % of A_p P_s
    assert [ln.split("  ")[0] for ln in lines[means + 2:means + 2 + len(levels)]] == levels
    assert lines[spread + 1].split() == lines[means].split()[:-1]  # no status column
    assert [ln.split("  ")[0] for ln in lines[spread + 3:spread + 3 + len(levels)]] == levels
