"""Ground-truth labels on a simulation's output grid, sample for sample.

For each fault group — the physical kinds of :data:`faults.kinds.PHYSICAL` and one
``sensor`` group for all sensor faults — at every sample time: ``active`` (bool),
``severity`` (float; 1 for an active sensor fault), ``onset_time`` (the first onset of that
group [s], NaN before it), and one ``fault_class`` (int): 0 healthy, else the lowest
class label among the active groups (:data:`faults.kinds.CLASS_NAMES`; jamming first;
slipper and piston wear are one class, internal leakage, or, while every wear event begun
is on one and the same piston (:func:`one_piston_until`, piston fidelity), one-piston
leakage, :data:`faults.kinds.ONE_PISTON_LABEL`).
A sample at time t is active when start <= t < end for one of the group's intervals.
:func:`episode_class` is the class a whole episode carries, by the same rule over every
group active at any time of it (what Diagnose scores a declaration against).
"""

from __future__ import annotations

import numpy as np

from .kinds import CLASS_NAMES, CLASS_OF, ONE_PISTON_LABEL, PER_PISTON, PHYSICAL
from .schedules import FaultEvent

#: Label groups in column order of the arrays returned by :func:`labels`.
GROUPS = tuple(PHYSICAL) + ("sensor",)
#: Class label of each group, in column order (slipper and piston wear share one class).
GROUP_CLASS = np.array([CLASS_OF[name] for name in GROUPS], dtype=np.int64)


LEAKAGE = CLASS_OF["slipper-wear"]


def group_of(event: FaultEvent) -> str:
    """The label group of ``event`` (:data:`GROUPS`): its kind if physical, else "sensor"."""
    return event.kind if event.physical else "sensor"


def one_piston_until(events: list[FaultEvent]) -> float:
    """Until when [s] the internal leakage of ``events`` is one piston's: from the first
    slipper- or piston-wear onset, while every wear event begun names that first event's
    piston; the onset of the first that does not (another piston, or all of them) ends
    it (inf if none does, -inf if the first names no piston or there is no wear)."""
    wear = sorted((min(a for a, _ in ev.intervals()), ev.piston) for ev in events
                  if ev.kind in PER_PISTON and ev.intervals())
    if not wear or wear[0][1] is None:
        return -np.inf
    return next((onset for onset, piston in wear if piston != wear[0][1]), np.inf)


def _leakage_as(cls, one) -> np.ndarray:
    """Classes ``cls`` with internal leakage renamed one-piston leakage where ``one``."""
    return np.where(np.asarray(one) & (np.asarray(cls) == LEAKAGE), ONE_PISTON_LABEL, cls).astype(np.int64)


def labels(events: list[FaultEvent], t: np.ndarray) -> dict[str, np.ndarray]:
    """Per-sample labels for ``events`` at times ``t`` [s].

    Returns ``active`` (T, G) bool, ``severity`` (T, G) float64, ``onset_time`` (T, G)
    float64, ``fault_class`` (T,) int64, with G = len(GROUPS).
    """
    t = np.asarray(t, dtype=np.float64)
    n, g = t.size, len(GROUPS)
    active = np.zeros((n, g), dtype=bool)
    severity = np.zeros((n, g))
    first = first_onsets(events)
    for ev in events:
        j = GROUPS.index(group_of(ev))
        on = np.zeros(n, dtype=bool)
        for a, b in ev.intervals():
            on |= (t >= a) & (t < b)
        active[:, j] |= on
        severity[:, j] += np.where(on, ev.label_severity(t) if ev.physical else 1.0, 0.0)
    onset = np.where(t[:, None] >= first[None, :], first[None, :], np.nan)
    ranked = np.where(active, GROUP_CLASS[None, :], np.iinfo(np.int64).max)
    cls = ranked.min(axis=1) if g else np.zeros(n, dtype=np.int64)
    cls = _leakage_as(np.where(active.any(axis=1), cls, 0), t < one_piston_until(events))
    return {"active": active, "severity": severity, "onset_time": onset, "fault_class": cls}


def first_onsets(events: list[FaultEvent]) -> np.ndarray:
    """The first onset [s] of each label group (G,), in :data:`GROUPS` order; inf for a
    group that never appears."""
    first = np.full(len(GROUPS), np.inf)
    for ev in events:
        j = GROUPS.index(group_of(ev))
        for a, _ in ev.intervals():
            first[j] = min(first[j], a)
    return first


def class_up_to(onsets: np.ndarray, t, one_until=-np.inf) -> np.ndarray:
    """The class present up to time ``t`` [s] from first onsets (N, G) per group (inf: none,
    as :func:`first_onsets` gives them): the lowest class among the groups begun at or
    before t, 0 if none. A fault that has cleared still counts: it was there. ``one_until``
    (N,) [s]: until when each episode's leakage is one piston's (:func:`one_piston_until`)."""
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    started = onsets <= t[:, None]
    ranked = np.where(started, GROUP_CLASS[None, :], np.iinfo(np.int64).max)
    return _leakage_as(np.where(started.any(axis=1), ranked.min(axis=1), 0), t < np.asarray(one_until))


def episode_class(events: list[FaultEvent], duration: float) -> int:
    """The class of an episode of ``duration`` [s]: 0 if no fault is active at any time in
    [0, duration), else the lowest class label among the groups that are."""
    present = [CLASS_OF[group_of(ev)] for ev in events
               if any(a < min(b, duration) for a, b in ev.intervals())]
    return int(_leakage_as(min(present, default=0), one_piston_until(events) >= duration))


__all__ = ["GROUPS", "GROUP_CLASS", "CLASS_NAMES", "labels", "first_onsets", "class_up_to", "episode_class",
           "one_piston_until"]
