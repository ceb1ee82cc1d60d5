"""The README's leaderboard tables are the committed results, and its analysis quotes them."""

import json
import re

from tests.helpers import ROOT, load_script


def _block(readme: str, split: str) -> str:
    start = f"<!-- leaderboard:{split} -->"
    return readme[readme.index(start) + len(start):readme.index(f"<!-- /leaderboard:{split} -->")]


def test_readme_result_tables_are_the_committed_results():
    lb = load_script("benchmarks/leaderboard.py")
    readme = (ROOT / "README.md").read_text()
    for split in ("test", "quick"):
        block = _block(readme, split)
        lines = lb.run(split, table_only=True)
        assert len(lines) == 2 + len(lb.ROWS)  # every row has a fresh result (its suite hash is today's)
        for line in lines:
            assert line in block, line


def test_readme_analysis_quotes_the_results():
    lb = load_script("benchmarks/leaderboard.py")
    readme = (ROOT / "README.md").read_text()
    start = readme.index("What the table says")
    analysis = readme[start:readme.index("The quick splits", start)]
    val = json.loads((ROOT / "benchmarks" / "leaderboard" / "diagnose-v2-cnn-val.json").read_text())
    assert lb._result_line(val["metrics"]) in " ".join(analysis.split())
    sources = _block(readme, "test") + (ROOT / "docs" / "fault-signatures.md").read_text()
    quoted = re.findall(r"\d+\.\d+|\d+ %", analysis)
    assert len(quoted) >= 20
    for number in quoted:
        if number not in lb._result_line(val["metrics"]):
            assert number in sources, number
