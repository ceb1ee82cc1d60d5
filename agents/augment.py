"""Load randomisation for training detectors: the same missions with their load edges re-timed.

The training families' transport mission changes its demand in 0.02 s edges, so a detector
trained on them has seen a healthy pump answer steps but never a ramp. Over a ramp of 0.05
to 0.3 s the compensator lags the demand and the outlet pressure sags by a few per cent
for the whole ramp (a steady error to a ramp input, where a step's dip recovers within a
few tens of milliseconds); a jam that leaves the pump open loop also lowers the pressure,
so a detector that has seen only steps takes the sag for a jam. :class:`RetimedEdges`
draws the scenarios of a split's distribution and gives every fast change of a mission's
load opening a rise time drawn from ``rise_range`` (default 0.02 .. 0.3 s, the range
of rise times the load generator uses for any mission: ``pump_env.loads.flight``), the
randomisation a detector meant for loads it has not seen needs (as the CNN baseline
randomises load, speed and temperature). Everything else of a scenario (faults, jam
times, speed, oil temperature, noise) is the draw of the same seed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from pump_env.sampler import SamplerConfig
from pump_env.scenarios import from_dict

#: Mix for the re-timing's random stream, beside the seed (the scenario's own draws are
#: left as they are).
_STREAM = 0xED6E5


def retimed_points(points, rng: np.random.Generator, rise_range: tuple[float, float]) -> list:
    """A piecewise opening's points [[t s, opening], ...] with each change faster than
    ``rise_range``'s upper end given a rise time drawn uniformly from ``rise_range`` [s]
    (the change starts where it did). It ends no later than the next point, so the points
    stay in time order, and where the next point begins a step (it shares its time with
    the point after it) halfway to it instead, so that no three points share a time (a
    signal's steps are pairs: :class:`dynamics.signals.Signal`)."""
    lo, hi = rise_range
    pts = [[float(t), float(v)] for t, v in points]
    for i in range(len(pts) - 1):
        (t0, v0), (t1, v1) = pts[i], pts[i + 1]
        if v1 == v0 or t1 - t0 >= hi:
            continue
        end = t0 + float(rng.uniform(lo, hi))
        if i + 2 < len(pts):
            following = pts[i + 2][0]
            step_there = i + 3 < len(pts) and pts[i + 3][0] == following
            end = min(end, 0.5 * (t0 + following) if step_there else following)
        pts[i + 1][0] = max(t0, end)
    return pts


@dataclasses.dataclass(frozen=True)
class RetimedEdges(SamplerConfig):
    """A :class:`SamplerConfig` whose piecewise (mission) load openings have their edges
    re-timed by :func:`retimed_points`, from a random stream of the seed's own;
    ``rise_range`` [s], within 0.001 .. 5 s."""

    rise_range: tuple[float, float] = (0.02, 0.3)

    def __post_init__(self) -> None:
        super().__post_init__()
        lo, hi = self.rise_range
        if not 0.001 <= lo <= hi <= 5.0:
            raise ValueError(f"rise_range = {self.rise_range!r} s: give 0.001 <= low <= high <= 5")

    def sample(self, seed: int):
        scenario = super().sample(seed)
        if scenario.load_opening.kind != "piecewise":
            return scenario
        data = scenario.model_dump(mode="json")
        rng = np.random.default_rng([int(seed), _STREAM])
        data["load_opening"]["points"] = retimed_points(data["load_opening"]["points"], rng, self.rise_range)
        return from_dict(data)


def retimed(config: SamplerConfig, rise_range: tuple[float, float] = (0.02, 0.3)) -> RetimedEdges:
    """``config``'s distribution with its missions' load edges re-timed."""
    return RetimedEdges(**dataclasses.asdict(config), rise_range=tuple(rise_range))
