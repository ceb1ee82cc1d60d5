"""The committed fault-signature table is what the code computes, and the README quotes it."""

import re

import pytest

from tests.helpers import ROOT, load_script


def _cells(markdown: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in markdown.splitlines()
            if line.startswith("| ") and not line.startswith("|---")]


@pytest.fixture(scope="module")
def tables():
    ex = load_script("examples/fault_signatures.py")
    table, envelope, healthy = ex.run()
    fresh = ex.markdown(table, envelope, ex.sensor_rows(healthy))
    return fresh, (ROOT / "docs" / "fault-signatures.md").read_text()


def test_committed_table_is_what_the_code_computes(tables):
    fresh, committed = tables
    a, b = _cells(fresh), _cells(committed)
    assert len(a) == len(b)
    for row_a, row_b in zip(a, b):
        assert len(row_a) == len(row_b) and row_a[0] == row_b[0]
        for x, y in zip(row_a, row_b):
            try:
                fx, fy = float(x.strip("*%")), float(y.strip("*%"))
            except ValueError:
                assert x == y
                continue
            digits = len(y.strip("*%").partition(".")[2])
            # the last digit shown, or the integrator's own accuracy (its default rtol over a run)
            tol = max(1.5 * 10.0 ** -digits, 2e-3 * abs(fy))
            assert fx == pytest.approx(fy, abs=tol, nan_ok=True), (row_b[0], y)
            assert x.startswith("**") == y.startswith("**"), (row_b[0], y)  # same verdict on temperature


def test_readme_faults_paragraph_quotes_the_table(tables):
    readme = (ROOT / "README.md").read_text()
    start = readme.index("The signature table")
    paragraph = readme[start:readme.index("\n\n", start)]
    cells = {c.strip("*") for row in _cells(tables[1]) for c in row}
    quoted = re.findall(r"\d+\.\d+", paragraph)
    assert len(quoted) >= 10
    for number in quoted:
        assert number in cells, number
