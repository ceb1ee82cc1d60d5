"""Fault models for pump-env: each fault is a signal that modulates the parameter of the
physical element it degrades (the seed paper's method).

* :mod:`faults.kinds` — fault kinds and their severity scales;
* :mod:`faults.schedules` — step, window, ramp and intermittent schedules, fault events;
* :mod:`faults.onset` — seeded stochastic onset (Poisson episodes, gamma degradation);
* :mod:`faults.labels` — per-sample ground truth;
* :mod:`faults.sensor` — sensor faults applied to a reading.
"""

from .kinds import CLASS_NAMES, CLASS_OF, KIND_NAMES, ONE_PISTON_LABEL, PHYSICAL, PISTON_CLASS_NAMES, SENSOR
from .labels import (GROUP_CLASS, GROUPS, class_up_to, episode_class, first_onsets, group_of, labels,
                     one_piston_until)
from .onset import GammaDegradation, PoissonEpisodes
from .schedules import Episode, FaultEvent, FaultSet
from .sensor import apply_sensor_fault

__all__ = ["CLASS_NAMES", "CLASS_OF", "KIND_NAMES", "ONE_PISTON_LABEL", "PHYSICAL", "PISTON_CLASS_NAMES", "SENSOR",
           "GROUPS", "GROUP_CLASS", "group_of", "labels", "first_onsets", "class_up_to", "episode_class", "one_piston_until",
           "GammaDegradation", "PoissonEpisodes", "Episode", "FaultEvent", "FaultSet",
           "apply_sensor_fault"]
