"""The README's comparison table is the committed benchmark's leaderboard, cell for cell."""

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "readme_table.py"
_spec = importlib.util.spec_from_file_location("readme_table", SCRIPT)
readme_table = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(readme_table)


def _readme_rows():
    lines = readme_table.block(readme_table.README.read_text(encoding="utf-8")).splitlines()
    rows = [readme_table.cells(line) for line in lines if line.startswith("|")]
    return [rows[0], *rows[2:]]


def test_the_readmes_table_is_the_leaderboards_parsed_from_both():
    header, *rows = readme_table.ranked_table(
        readme_table.LEADERBOARD.read_text(encoding="utf-8"))
    readme_header, *readme = _readme_rows()
    assert readme_header == list(readme_table.COLUMNS)
    assert len(readme) == len(rows) >= 8  # every ranked row, none dropped or added
    for mine, theirs in zip(readme, rows, strict=True):
        assert mine == [theirs[header.index(c)] for c in readme_header]
    assert readme_table.main(["--check"]) == 0


def test_a_hand_edited_cell_is_caught(tmp_path, monkeypatch, capsys):
    text = readme_table.README.read_text(encoding="utf-8")
    first = _readme_rows()[1]
    edited = text.replace("| " + " | ".join(first) + " |",
                          "| " + " | ".join([*first[:3], "0.99", *first[4:]]) + " |", 1)
    assert edited != text
    readme = tmp_path / "README.md"
    readme.write_text(edited, encoding="utf-8")
    monkeypatch.setattr(readme_table, "README", readme)
    assert readme_table.main(["--check"]) == 1
    assert "differs from benchmarks/results/benchmark/leaderboard.md" in capsys.readouterr().err
    assert readme_table.main([]) == 0 and readme.read_text(encoding="utf-8") == text


def test_a_leaderboard_without_the_robot_or_its_columns_is_named():
    with pytest.raises(ValueError, match="no heading '## ur5'"):
        readme_table.ranked_table("# Benchmark\n\n## paper\n\n| a |\n|---|\n| 1 |\n", "ur5")
    with pytest.raises(ValueError, match="has no columns"):
        readme_table.readme_rows("## paper\n\n| rank | controller |\n|---|---|\n| 1 | osc |\n")
