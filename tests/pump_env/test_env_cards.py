"""The env cards: docs/envs.md is what the code writes, and every current id's card has
the sections an RL user reads (spaces, rewards with their prices, cost, episode end,
arguments, version history)."""

import re

from pump_env.envs import LEGACY, TASK_NAMES, cards, env_id


def test_the_env_cards_page_is_the_codes():
    assert cards.PAGE.read_text(encoding="utf-8") == cards.page(), "run python -m pump_env.envs.cards"


def test_every_registered_id_has_a_card_and_each_current_card_every_section():
    page = cards.page()
    assert cards.ids() == [env_id(t) for t in TASK_NAMES] + sorted(LEGACY, reverse=True)
    for id_ in cards.ids():
        text = cards.card(id_)
        assert text.startswith(f"## `{id_}`") and f"## `{id_}`" in page
        assert "| action space |" in text and "| `max_episode_steps` |" in text
        if id_ in LEGACY:
            assert re.search(r"Otherwise as `PumpHealth/\w+-v\d`\.", text)
            continue
        headings = re.findall(r"^### (.+)$", text, re.M)
        assert headings == list(cards.SECTIONS), id_
    detect = cards.card(env_id("detect"))
    for price in ("false_alarm_cost", "miss_cost", "detection_reward", "| 220 |", 'info["cost"]'):
        assert price in detect


def test_the_check_mode_tells_a_stale_page(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(cards, "PAGE", tmp_path / "envs.md")
    assert cards.main(["--check"]) == 1 and "differs from the code" in capsys.readouterr().out
    assert cards.main([]) == 0 and cards.main(["--check"]) == 0
