"""Reading a recorded split back: the dataset file format's reader, for replay.

``pump-env dataset`` (:func:`pump_env.datasets.write_dataset`) writes a split's windows,
step info and scenarios into an HDF5 file; :class:`Recording` reads one back so that an
env replays it instead of simulating (``gym.make(id, episodes=PATH)``,
:class:`pump_env.envs.monitor.ReplayEpisodes`). Reading needs nothing of the writer, so
the envs depend on this module and never on :mod:`pump_env.datasets`.
"""

from __future__ import annotations

import contextlib
import json
import pathlib

import numpy as np

from ..sampler import SamplerConfig
from ..sensors import DEFAULT_CHANNELS
from ..versions import MODEL_VERSION

#: File format written today (4: the model version, :data:`pump_env.versions.MODEL_VERSION`,
#: instead of a hash of the model's sources; 3 added the split's own channels; 2 ``cost``,
#: ``solver_ok``, ``clipped``, ``sampler``).
FORMAT = 4


def stale_recording(attrs, path) -> str | None:
    """Why the split recorded in ``path`` (its group's ``attrs``) does not stand for today's
    model: an older file format, or another model version; None when it does."""
    written = int(attrs.get("format", 1))
    if written != FORMAT:
        return f"{path} is dataset format {written}; today's is {FORMAT}: write it again with pump-env dataset"
    if attrs.get("model_version") != MODEL_VERSION:
        return (f"{path} was computed by model version {attrs.get('model_version')}, not today's "
                f"{MODEL_VERSION} (pump_env.versions): write it again with pump-env dataset")
    return None


def scenario_key(record: dict) -> str:
    """The canonical JSON of a scenario record: how a file stores and finds an episode."""
    return json.dumps(record, sort_keys=True)


@contextlib.contextmanager
def open_dataset(path):
    """A dataset file opened for reading; a folder, a file that is not HDF5, or a split
    missing one of its arrays is a ``ValueError`` naming the file (never h5py's own)."""
    import h5py

    path = pathlib.Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a folder, not a dataset file")
    if not path.is_file():
        raise ValueError(f"{path}: no such dataset file")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise ValueError(f"{path}: not a pump-env dataset file (HDF5: {str(err).splitlines()[0]})") from None
    with f:
        try:
            yield f
        except KeyError as err:  # an array or attribute the format has is missing
            raise ValueError(f"{path}: incomplete dataset ({err.args[0] if err.args else err}): "
                             "write it again with pump-env dataset") from None


class Recording:
    """A split's recorded episodes in memory, for replay (``gym.make(id, episodes=PATH)``).

    ``Recording.open("data.h5")`` reads the file's only split, ``"data.h5::train"`` a named
    one. Holds every window (the train split of 2000 one-minute episodes is about 2 GB of
    float32), the step info, and an index from each scenario's JSON to its rows.
    """

    def __init__(self, obs, cost, solver_ok, clipped, episode, scenarios, sampler: dict,
                 source: str, channels=DEFAULT_CHANNELS, sampler_class: str = SamplerConfig.class_name(),
                 fidelity: str = "mean"):
        self.obs, self.cost, self.solver_ok, self.clipped = obs, cost, solver_ok, clipped
        starts = np.searchsorted(episode, np.arange(len(scenarios) + 1))
        self._rows = {key: (int(starts[e]), int(starts[e + 1])) for e, key in enumerate(scenarios)}
        self._seen: dict[int, tuple] = {}
        self.sampler = SamplerConfig.from_record(sampler_class, sampler)
        self.channels, self.obs_mode, self.sample_rate = tuple(channels), "scaled", None
        self.fidelity = fidelity  # the model fidelity the episodes were drawn and simulated at
        self.source = source

    @classmethod
    def open(cls, spec) -> "Recording":
        path, _, split = str(spec).partition("::")
        if not pathlib.Path(path).is_file():
            raise ValueError(f"episodes: no dataset file {path!r}")
        try:
            return cls._read(path, split)
        except ValueError as err:
            raise ValueError(f"episodes: {err}") from None

    @classmethod
    def _read(cls, path: str, split: str) -> "Recording":
        with open_dataset(path) as f:
            splits = list(f)
            if not split:
                if len(splits) != 1:
                    raise ValueError(f"{path} holds splits {splits}; name one as {path}::SPLIT")
                split = splits[0]
            if split not in f:
                raise ValueError(f"{path} has no split {split!r}; splits: {splits}")
            grp = f[split]
            if int(grp.attrs.get("format", 1)) != FORMAT:
                raise ValueError(f"{path} is dataset format {int(grp.attrs.get('format', 1))}; "
                                 f"replay needs format {FORMAT}: write it again with pump-env dataset")
            episode = grp["episode"][:]
            if np.any(np.diff(episode) < 0):
                raise ValueError(f"{path} has its windows out of episode order")
            scenarios = [x.decode() if isinstance(x, bytes) else x for x in grp["scenarios"][:]]
            return cls(grp["obs"][:], grp["cost"][:], grp["solver_ok"][:], grp["clipped"][:], episode,
                       scenarios, json.loads(grp.attrs["sampler"]), f"{path}::{split}",
                       json.loads(grp.attrs["channels"]),
                       # files written before the class was recorded hold plain samplers
                       str(grp.attrs.get("sampler_class", SamplerConfig.class_name())),
                       # and before the fidelity was, mean-value episodes
                       str(grp.attrs.get("fidelity", "mean")))

    def rows_of(self, scenario) -> tuple[int, int]:
        """The [first, end) rows of a scenario's episode; ``ValueError`` if not recorded."""
        if id(scenario) in self._seen:  # the same (frozen) scenario object as before
            return self._seen[id(scenario)][1]
        key = scenario_key(scenario.model_dump())
        if key not in self._rows:
            raise ValueError(f"episodes: scenario {scenario.name!r} is not recorded in {self.source} "
                             f"({len(self._rows)} episodes): replay serves only the recorded split")
        self._seen[id(scenario)] = (scenario, self._rows[key])  # holding it keeps its id unique
        return self._rows[key]
