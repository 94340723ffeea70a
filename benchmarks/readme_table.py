"""The README's benchmark table, cut from the committed leaderboard (never typed by hand).

    .venv/bin/python benchmarks/readme_table.py           # rewrite README.md's table
    .venv/bin/python benchmarks/readme_table.py --check   # exit 1 if README.md's differs

The table between :data:`START` and :data:`END` in ``README.md`` is the ranked
table of the paper's arm in ``benchmarks/results/benchmark/leaderboard.md``
with the columns :data:`COLUMNS` (the ripple, cost and knowledge columns are
left to the leaderboard), each cell as the leaderboard writes it (escaped).
``tests/test_readme_table.py`` parses both and compares them cell for cell.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
LEADERBOARD = ROOT / "benchmarks" / "results" / "benchmark" / "leaderboard.md"
START = ("<!-- benchmark table: written by benchmarks/readme_table.py from "
         "benchmarks/results/benchmark/leaderboard.md; do not edit -->")
END = "<!-- end of benchmark table -->"
#: The leaderboard's columns the README shows, in its order.
COLUMNS = ("rank", "controller", "gains", "robustness", "median RMS error (mm) [95 % CI]",
           "success", "peak torque / limit (runs at limit)")
_PIPE = re.compile(r"(?<!\\)\|")


def cells(line: str) -> list:
    """The cells of a Markdown table row (escaped pipes ``\\|`` stay inside their cell)."""
    return [c.strip() for c in _PIPE.split(line.strip())[1:-1]]


def ranked_table(text: str, robot: str = "paper") -> list:
    """The first table after the ``## robot`` heading of a leaderboard: header, then rows.

    Raises
    ------
    ValueError
        No heading ``## robot``, or no table after it.
    """
    lines = text.splitlines()
    try:
        at = lines.index(f"## {robot}")
    except ValueError:
        raise ValueError(f"the leaderboard has no heading '## {robot}'") from None
    rows = []
    for line in lines[at + 1:]:
        if line.startswith("|"):
            rows.append(cells(line))
        elif rows:
            break
    if len(rows) < 2:
        raise ValueError(f"the leaderboard has no table under '## {robot}'")
    return [rows[0], *rows[2:]]  # the separator row dropped


def readme_rows(leaderboard: str) -> list:
    """The README's table: :data:`COLUMNS` of each row of the paper's ranked table."""
    header, *rows = ranked_table(leaderboard)
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise ValueError(f"the leaderboard's table has no columns {missing}; it has {header}")
    keep = [header.index(c) for c in COLUMNS]
    return [list(COLUMNS), *([r[k] for k in keep] for r in rows)]


def render(rows: list) -> str:
    """Markdown lines of a table (header, separator, rows)."""
    header, *body = rows
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def block(readme: str) -> str:
    """The text between :data:`START` and :data:`END` of the README (stripped)."""
    if readme.count(START) != 1 or readme.count(END) != 1:
        raise ValueError(f"README.md must hold {START!r} and {END!r} once each")
    return readme.split(START, 1)[1].split(END, 1)[0].strip()


def with_table(readme: str, leaderboard: str) -> str:
    """The README with its table rewritten from the leaderboard."""
    block(readme)  # both markers, once each
    head, rest = readme.split(START, 1)
    tail = rest.split(END, 1)[1]
    return f"{head}{START}\n\n{render(readme_rows(leaderboard))}\n\n{END}{tail}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if README.md's table is not the leaderboard's")
    args = parser.parse_args(argv)
    readme = README.read_text(encoding="utf-8")
    new = with_table(readme, LEADERBOARD.read_text(encoding="utf-8"))
    if args.check:
        if new != readme:
            print(f"README.md's benchmark table differs from {LEADERBOARD.relative_to(ROOT)}; "
                  "run benchmarks/readme_table.py", file=sys.stderr)
            return 1
        print("README.md's benchmark table is the leaderboard's")
        return 0
    if new != readme:
        from cartesian_smc.io.files import write_text

        write_text(README, new)
    print(f"README.md's benchmark table written from {LEADERBOARD.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
