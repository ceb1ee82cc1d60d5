"""Scenarios: validated, serialisable records of everything that makes a run.

``load(name_or_path)`` returns a :class:`Scenario` from a built-in name (see
``builtin_names()``) or a YAML/JSON file; a file may start from a built-in with
``base: NAME`` and override fields. See :mod:`pump_env.scenarios.schema` for the schema.
"""

from __future__ import annotations

import json
import pathlib

import yaml

from .schema import Scenario, ScenarioError, validate

_BUILTIN_DIR = pathlib.Path(__file__).parent / "builtin"

__all__ = ["Scenario", "ScenarioError", "builtin_names", "builtin", "load", "from_dict"]


#: Largest scenario file read [bytes]: a scenario is a few kilobytes.
MAX_FILE_BYTES = 10_000_000


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key given twice in one mapping (plain YAML keeps the
    last, silently)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


def _safe_yaml(text: str):
    """``text`` parsed by :class:`_UniqueKeyLoader` (a ``yaml.SafeLoader``: plain data only,
    no tags that construct objects)."""
    loader = _UniqueKeyLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def builtin_names() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(p.stem for p in _BUILTIN_DIR.glob("*.yaml"))


def _read_builtin(name: str) -> dict:
    if name not in builtin_names():  # a name, never a path: ``base: ../../x`` reads nothing outside
        raise ScenarioError(f"unknown built-in scenario {name!r}; built-ins: {', '.join(builtin_names())}")
    return yaml.safe_load((_BUILTIN_DIR / f"{name}.yaml").read_text())


def _merge(base: dict, top: dict) -> dict:
    out = dict(base)
    for key, value in top.items():
        if key in ("parameters",) and isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def _resolved(data: dict) -> dict:
    """``data`` merged over its ``base:`` built-in, that over its own base, and so on (a
    built-in such as ``paper-jamming`` starts from another)."""
    base = data.get("base")
    if base is None:
        return data
    if not isinstance(base, str):
        raise ScenarioError("invalid scenario:\n  field 'base': must be a built-in scenario name")
    parent = _resolved(_read_builtin(base))
    parent.pop("base", None)
    return _merge(parent, data)


def from_dict(data: dict) -> Scenario:
    """Validate a scenario mapping, resolving ``base:`` against the built-ins."""
    if not isinstance(data, dict):
        raise ScenarioError("invalid scenario: the top level must be a mapping of fields")
    return validate(_resolved(data))


def builtin(name: str) -> Scenario:
    """A built-in scenario by name."""
    return from_dict(_read_builtin(name))


def load(source: str | pathlib.Path) -> Scenario:
    """A built-in scenario name, or a path to a ``.yaml``/``.yml``/``.json`` scenario file."""
    text = str(source)
    if text in builtin_names():
        return builtin(text)
    path = pathlib.Path(text)
    if not path.is_file():
        raise ScenarioError(f"{text!r} is neither a built-in scenario ({', '.join(builtin_names())}) "
                            "nor a scenario file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: {path.stat().st_size} bytes; a scenario file may have at most {MAX_FILE_BYTES}")
    try:
        raw = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{path}: not UTF-8 text ({err.reason} at byte {err.start})") from None
    kind = "JSON" if path.suffix.lower() == ".json" else "YAML"
    try:
        data = json.loads(raw) if kind == "JSON" else _safe_yaml(raw)
    except (json.JSONDecodeError, yaml.YAMLError) as err:
        raise ScenarioError(f"{path}: not valid {kind}: {err}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: {kind} nested too deeply to be a scenario") from None
    return from_dict(data)
