"""Helpers shared by tests."""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]


def load_script(relative: str):
    """Import a script of the repository that is not in a package (``examples/``,
    ``benchmarks/``) by its path relative to the repository root."""
    path = ROOT / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def quotes(number: str, text: str) -> bool:
    """``number`` ("0.63") stands in ``text`` as a whole number, not inside a longer one
    ("10.634" does not quote "0.63")."""
    import re

    return re.search(rf"(?<![\d.]){re.escape(number)}(?![\d])", text) is not None


def assert_rule_file_refused(tmp_path, reader, suffix: str, text: str, match: str) -> None:
    """``reader`` (an agent's reader of a rule kept beside its model as ``MODEL`` +
    ``suffix``) finds none beside a model without one, and refuses the rule file ``text``
    with a message matching ``match`` that names the file."""
    import pytest

    model = tmp_path / "m.skops"
    assert reader(str(model)) is None  # none beside it: the module's rule
    (tmp_path / ("m.skops" + suffix)).write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        reader(str(model))
    assert f"m.skops{suffix}" in str(err.value)
