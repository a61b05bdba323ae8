"""The README quotes its timings from the reports that measured them, never typed.

The paragraph of the README that cites ``docs/benchmarks/cli.md`` gives each of the report's
measured times (minutes, one decimal) and no other: a re-measured report with a README left
behind fails here, and so does a number typed by hand.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_MINUTES = re.compile(r"(\d+(?:\.\d)?) min\b")


def quoted_minutes(readme: str, report: str) -> list[str]:
    """The minute figures of each README paragraph that links ``report``."""
    out: list[str] = []
    for para in re.split(r"\n\s*\n", readme):
        if f"({report})" in para:
            out += _MINUTES.findall(para)
    return out


def test_quoted_minutes_reads_the_citing_paragraph_only():
    text = "a 3.0 min run\n\nsee [x](docs/x.md): 1.5 min cold, 0.4 min warm\n\n7.0 min"
    assert quoted_minutes(text, "docs/x.md") == ["1.5", "0.4"]


def test_readme_cli_times_are_the_reports():
    data = json.loads((ROOT / "docs" / "benchmarks" / "cli.json").read_text())
    measured = sorted(f"{r['wall_s'] / 60:.1f}" for r in data["runs"])
    quoted = sorted(quoted_minutes((ROOT / "README.md").read_text(), "docs/benchmarks/cli.md"))
    assert quoted == measured, (f"README quotes {quoted} min for docs/benchmarks/cli.md, which "
                                f"measured {measured}: copy the report's times")
