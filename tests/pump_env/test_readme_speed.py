"""The README's speed section is what the committed benchmark results say (no timing here:
the numbers come from benchmarks/results/, written by the benchmark scripts)."""

from tests.helpers import ROOT, load_script


def test_readme_speed_section_is_written_from_the_committed_results():
    module = load_script("benchmarks/speed_section.py")
    readme = (ROOT / "README.md").read_text()
    inside = readme[readme.index(module.START) + len(module.START):readme.index(module.END)].strip()
    assert inside == module.section(*module.load()), \
        "README speed section is stale: run python benchmarks/speed_section.py --write"


def test_readme_scaleout_paragraph_is_written_from_the_committed_results():
    import json

    module = load_script("benchmarks/bench_scaleout.py")
    readme = (ROOT / "README.md").read_text()
    inside = readme[readme.index(module.START) + len(module.START):readme.index(module.END)].strip()
    results = json.loads(module.RESULTS.read_text())
    assert all(r["same_as_workers_1"] for r in results["runs"])
    assert inside == module.section(results), \
        "README scale-out paragraph is stale: run python benchmarks/bench_scaleout.py --write"
