"""Env cards: one section per registered PumpHealth id, in the manner of Gymnasium's
environment pages. Each card has the id's spaces, ``max_episode_steps`` and entry points
as registered, then its class's docstring: description, spaces, rewards with their prices,
cost, starting state, episode end, arguments, vectorisation, version history. The cards
are built from the code, and ``docs/envs.md`` is their page, so the docs follow the
code.

``python -m pump_env.envs.cards`` writes ``docs/envs.md``; ``--check`` only compares.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import os
import pathlib
import sys
import warnings

import gymnasium as gym

from . import LEGACY, TASK_NAMES, env_id

PAGE = pathlib.Path(__file__).resolve().parents[2] / "docs" / "envs.md"
#: The sections a current id's card must have (a legacy id's says how it differs).
SECTIONS = ("Description", "Action Space", "Observation Space", "Rewards", "Cost", "Starting State",
            "Episode End", "Arguments", "Vectorized environment", "Version History")


def ids() -> list[str]:
    """Every PumpHealth id a card is written for: the current ones, then the legacy ones."""
    return [env_id(task) for task in TASK_NAMES] + sorted(LEGACY, reverse=True)


def _entry(spec_entry: str):
    module, _, name = spec_entry.partition(":")
    return getattr(importlib.import_module(module), name)


def card(id_: str) -> str:
    """The Markdown card of ``id_``: its registration (spaces of a default instance,
    ``max_episode_steps``, classes) and its class's docstring, headings one level down."""
    import pump_env  # noqa: F401  (registers the ids)

    spec = gym.spec(id_)
    cls = _entry(spec.entry_point)
    with warnings.catch_warnings():  # Gymnasium warns that a legacy id is out of date: it knows
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make(id_).unwrapped
    try:
        obs, act = env.observation_space, env.action_space
    finally:
        env.close()
    doc = inspect.cleandoc(cls.__doc__ or "")
    summary, _, body = doc.partition("\n")
    if "\n## " not in doc:  # a legacy id's class: how it differs from its parent's card
        parent = next((i for i in ids() if _entry(gym.spec(i).entry_point) is cls.__mro__[1]), None)
        summary, body = " ".join(doc.split()), f"Otherwise as `{parent}`." if parent else ""
    lines = [f"## `{id_}`", "", summary.strip(), "",
             "| | |", "|---|---|",
             f"| class | `{cls.__module__}.{cls.__name__}` |",
             f"| vector class | `{spec.vector_entry_point}` |",
             f"| action space | `{act}` |",
             f"| observation space | `{type(obs).__name__}{tuple(obs.shape)}, {obs.dtype}` |",
             f"| `max_episode_steps` | {spec.max_episode_steps} (the env truncates itself at its scenario's end) |",
             ""]
    for line in body.strip("\n").splitlines():
        lines.append("#" + line if line.startswith("## ") else line)
    return "\n".join(lines).rstrip() + "\n"


def page() -> str:
    """``docs/envs.md``: every id's card."""
    head = ["# Environment cards", "",
            "One card per registered id, written from the code by `python -m pump_env.envs.cards` "
            "(a test holds this page to it). Current ids first, then the earlier ids still "
            "registered so that recorded results replay (`pump_env.envs.LEGACY`).", ""]
    return "\n".join(head) + "\n" + "\n".join(card(i) for i in ids())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare docs/envs.md with the code")
    args = parser.parse_args(argv)
    text = page()
    if args.check:
        same = PAGE.is_file() and PAGE.read_text(encoding="utf-8") == text
        print("docs/envs.md is up to date" if same else "docs/envs.md differs from the code: "
              "run python -m pump_env.envs.cards")
        return 0 if same else 1
    tmp = PAGE.with_name(f".{PAGE.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(PAGE)
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
