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
