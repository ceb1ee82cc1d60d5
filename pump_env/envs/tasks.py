"""Task logic shared by the scalar and vector environments, vectorised over sub-envs.

Rewards:

* Detect — action 1 raises the alarm and ends the episode: with a fault present it earns
  1 − 0.9·min(delay / 10 s, 1) (delay since the first onset of an active fault), without
  one it is a false alarm, −1. Reaching the end with a fault present and no alarm is a
  miss, −1.
* Diagnose — action k >= 1 declares class k − 1 (:data:`faults.CLASS_NAMES`) and ends the
  episode: +1 if right, −1 if wrong; every step spent monitoring (action 0) costs 0.001.
  A declaration is judged against the class of the whole episode
  (:func:`faults.episode_class`), not the label of the moment: "healthy" is right only if
  no fault appears in the episode, so declaring it before a fault's onset is wrong (a
  label-of-the-moment rule would pay a policy that declares healthy at once). Monitoring
  to the end without a declaration is the healthy call, judged the same way.
"""

from __future__ import annotations

import numpy as np

from faults import CLASS_NAMES

DETECT_DELAY_SCALE = 10.0  # s
MONITOR_COST = 0.001
MISS_PENALTY = -1.0


def detect(actions, fault_class, episode_class, delay, at_end):
    """(reward, terminated) for Detect. Arrays over sub-envs; ``fault_class`` is the label
    of the moment (``episode_class`` is not used)."""
    alarm = actions == 1
    faulty = fault_class > 0
    hit = 1.0 - 0.9 * np.minimum(np.nan_to_num(delay, nan=0.0) / DETECT_DELAY_SCALE, 1.0)
    reward = np.where(alarm, np.where(faulty, hit, -1.0), 0.0)
    reward = np.where(~alarm & at_end & faulty, MISS_PENALTY, reward)
    return reward, alarm


def diagnose(actions, fault_class, episode_class, delay, at_end):
    """(reward, terminated) for Diagnose. Arrays over sub-envs; judged on ``episode_class``."""
    declare = actions >= 1
    correct = (actions - 1) == episode_class
    reward = np.where(declare, np.where(correct, 1.0, -1.0), -MONITOR_COST)
    healthy_call = ~declare & at_end
    reward = np.where(healthy_call, reward + np.where(episode_class == 0, 1.0, -1.0), reward)
    return reward, declare


TASKS = {"detect": (2, detect), "diagnose": (1 + len(CLASS_NAMES), diagnose)}
