"""Reading a recorded split back: the dataset file format's reader, for replay.

``pump-env dataset`` (:func:`pump_env.datasets.write_dataset`) writes a split's windows,
step info and scenarios into an HDF5 file; :class:`Recording` reads one back so that an
env replays it instead of simulating (``gym.make(id, episodes=PATH)``,
:class:`pump_env.envs.monitor.ReplayEpisodes`). Reading needs nothing of the writer, so
the envs depend on this module and never on :mod:`pump_env.datasets`.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import pathlib

import numpy as np

from ..sampler import SamplerConfig
from ..sensors import DEFAULT_CHANNELS
from ..versions import MODEL_VERSION

#: File format written today (5: each episode's ``checksums`` entry; 4: the model version,
#: :data:`pump_env.versions.MODEL_VERSION`, instead of a hash of the model's sources; 3
#: added the split's own channels; 2 ``cost``, ``solver_ok``, ``clipped``, ``sampler``).
FORMAT = 5
#: A split's per-window arrays, in the order an episode's checksum reads them.
COLUMNS = ("obs", "fault_class", "severity", "t", "episode", "cost", "solver_ok", "clipped")
#: A stored array may declare at most this many times the bytes the file holds for it
#: (plus a MiB): a crafted shape cannot make a reader allocate what is not there.
MAX_DECLARED_RATIO = 16


def episode_checksum(columns: dict, scenario: str) -> str:
    """SHA-256 (hex) of one episode's rows of every column of :data:`COLUMNS` (their
    bytes, in that order) and its scenario's JSON: what the writer stores and a reader
    checks, so that a changed window, label or scenario is found."""
    h = hashlib.sha256()
    for name in COLUMNS:
        h.update(np.ascontiguousarray(columns[name]).tobytes())
    h.update(scenario.encode())
    return h.hexdigest()


def json_attr(grp, name: str, path, kind=list):
    """The JSON attribute ``name`` of a recorded split, a ``kind`` (a ``ValueError``
    naming ``path`` for one that is not JSON text of that kind: opaque bytes, a number)."""
    raw = grp.attrs[name]
    try:
        value = json.loads(raw.decode() if isinstance(raw, bytes) else raw)
    except (TypeError, ValueError, UnicodeDecodeError, AttributeError):
        value = None
    if not isinstance(value, kind):
        raise ValueError(f"{path}: attribute {name!r} is not JSON of a {kind.__name__}: not a dataset pump-env wrote")
    return value


#: The dtype and the dimensions the writer gives each column.
_KINDS = {"obs": ("float32", 3), "fault_class": ("int64", 1), "severity": ("float64", 2), "t": ("float64", 1),
          "episode": ("int64", 1), "cost": ("float64", 1), "solver_ok": ("bool", 1), "clipped": ("int64", 1)}


def read_checked(grp, path) -> dict:
    """Every column of a recorded split, its ``scenarios`` and ``checksums``, refused with
    a ``ValueError`` naming ``path`` unless consistent: columns of one length whose
    declared size the file holds, episodes in order and each with its scenario, finite
    windows, and each episode's arrays matching its checksum."""
    for name in COLUMNS + ("scenarios", "checksums"):
        ds = grp[name]
        declared = int(np.prod(ds.shape, dtype=np.float64) * ds.dtype.itemsize) if ds.dtype.kind != "O" else 0
        if declared > MAX_DECLARED_RATIO * ds.id.get_storage_size() + 2**20:
            raise ValueError(f"{path}: array {name!r} declares {declared / 2**20:.0f} MiB but the file holds "
                             f"{ds.id.get_storage_size() / 2**20:.1f} MiB of it: not a dataset pump-env wrote")
    rows = {grp[name].shape[0] for name in COLUMNS}
    if len(rows) != 1:
        raise ValueError(f"{path}: its per-window arrays have different lengths ({sorted(rows)}): damaged")
    for name, (kind, ndim) in _KINDS.items():
        ds = grp[name]
        if ds.dtype != np.dtype(kind) or ds.ndim != ndim:
            raise ValueError(f"{path}: array {name!r} is {ds.dtype} of {ds.ndim} dimensions; pump-env writes "
                             f"{np.dtype(kind)} of {ndim}")
    data = {name: grp[name][:] for name in COLUMNS}
    for name, kind in (("channels", list), ("sampler", dict)):
        if name in grp.attrs:
            json_attr(grp, name, path, kind)
    classes = len(json_attr(grp, "class_names", path)) if "class_names" in grp.attrs else 6
    if data["fault_class"].size and (data["fault_class"].min() < 0 or data["fault_class"].max() >= classes):
        raise ValueError(f"{path}: fault classes {data['fault_class'].min()} .. {data['fault_class'].max()}: "
                         f"allowed 0 .. {classes - 1}")
    scenarios = [x.decode() if isinstance(x, bytes) else x for x in grp["scenarios"][:]]
    sums = [x.decode() if isinstance(x, bytes) else x for x in grp["checksums"][:]]
    episode = data["episode"]
    if len(sums) != len(scenarios) or np.any(np.diff(episode) < 0) or \
            (episode.size and (episode[0] < 0 or episode[-1] >= len(scenarios))):
        raise ValueError(f"{path}: its windows, scenarios and checksums do not line up by episode: damaged")
    if not np.all(np.isfinite(data["obs"])):
        raise ValueError(f"{path}: holds windows that are not finite (NaN or infinite): damaged or altered")
    starts = np.searchsorted(episode, np.arange(len(scenarios) + 1))
    for e, (scenario, digest) in enumerate(zip(scenarios, sums)):
        rows_of = slice(starts[e], starts[e + 1])
        if episode_checksum({k: v[rows_of] for k, v in data.items()}, scenario) != digest:
            raise ValueError(f"{path}: episode {e}'s stored windows, labels or scenario do not match its "
                             "checksum: damaged or altered")
    return {**data, "scenarios": scenarios}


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
            d = read_checked(grp, path)
            return cls(d["obs"], d["cost"], d["solver_ok"], d["clipped"], d["episode"],
                       d["scenarios"], json_attr(grp, "sampler", path, dict), f"{path}::{split}",
                       json_attr(grp, "channels", path),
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
