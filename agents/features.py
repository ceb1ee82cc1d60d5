"""A classical feature baseline for Detect and Diagnose: window features, evidence
accumulated over the episode, residuals against a healthy map, and gradient boosting.

The approach of condition-monitoring practice (for instance MathWorks' triplex-pump
fault-diagnosis example): compute per-window statistics of each reading, compare the
case-drain flow and pressure with what a healthy pump would show at the measured outlet
pressure, shaft speed and oil temperature (a least-squares *healthy map* fitted on the
healthy windows of the training split), accumulate evidence with moving averages and
running extremes, and let a classifier (scikit-learn's ``HistGradientBoostingClassifier``)
learn the rest. Two classifiers share the features: one for "a fault is active now"
(Detect), one for "the class present so far" (Diagnose, as Diagnose-v3 judges it).

Features of one window (:class:`FeatureState`), from the suites' five channels (outlet
pressure, case pressure, case drain, speed, oil temperature; scaled by nominal): channel
means; log10 of the standard deviations (a frozen or lost reading has none); outlet,
case-pressure and case-drain peak-to-peak; the outlet-pressure spectrum in three bands
(10-40, 50-190, 200-500 Hz, log energy); the outlet-pressure change across the window;
the case-drain and case-pressure residuals against the healthy map; then, per episode,
1 s and 10 s exponential moving averages of the residuals, of the outlet peak-to-peak and
of the outlet and speed offsets, maxima of the outlet peak-to-peak and offset, and minima
of the log standard deviations. The extremes are kept two ways, one per question: for
Detect ("is a fault active now?") they are leaky, relaxing with a 10 s time constant, so
every accumulator forgets and the features of an hour-long flight are distributed as
those of the one-minute training episodes; for Diagnose ("which fault has been present
so far?") they run over the whole episode, since a jam that has cleared still counts.

Training (:func:`train_features`, ``pump-env train features``): the split's windows, and
with ``--retimed N`` also N episodes of its mission family whose load edges are re-timed
(:mod:`agents.augment`: a detector that has seen only step-like demand takes a healthy
ramp's pressure sag for a jam); ``--detect-seeds N`` makes the Detect classifier the
mean of N fits (:class:`SeedEnsemble`).

Model file (``.skops``, written with skops, read back with only the types listed in
:data:`TRUSTED` allowed, so a crafted file cannot run code): a dict of the two
classifiers, the healthy-map coefficients and the suite it was trained on.
"""

from __future__ import annotations

import numpy as np

from faults import CLASS_NAMES, GROUP_CLASS
from pump_env.envs import task_of

from ._args import number_arg
from .alarms import Persistence, episode_starts
from .healthy_map import P_CASE, P_OUT, Q_CASE, SPEED, TEMP, fit_healthy_map, map_basis

ALPHAS = (0.1, 0.01)  # EMA weights per 0.1 s step: time constants 1 s and 10 s
LEAK = 0.01  # leaky extremes relax toward the current value with a 10 s time constant
N_FEATURES = 35
#: The only types a features model file may hold (checked by skops before anything loads).
TRUSTED = [
    "sklearn.ensemble._hist_gradient_boosting.gradient_boosting.HistGradientBoostingClassifier",
    "sklearn.ensemble._hist_gradient_boosting.binning._BinMapper",
    "sklearn.ensemble._hist_gradient_boosting.predictor.TreePredictor",
    "sklearn._loss.loss.HalfBinomialLoss", "sklearn._loss.loss.HalfMultinomialLoss",
    "sklearn._loss.link.LogitLink", "sklearn._loss.link.MultinomialLogit", "sklearn._loss.link.Interval",
    "sklearn._loss._loss.CyHalfBinomialLoss", "sklearn._loss._loss.CyHalfMultinomialLoss",
    "sklearn.preprocessing._label.LabelEncoder", "numpy.float64", "numpy.int64", "numpy.dtype",
    "builtins.slice", "agents.features.SeedEnsemble",
]


def window_stats(obs: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Per-window features (N, 19) of windows (N, samples, 5) (see the module docstring)."""
    mean = obs.mean(axis=1)
    logstd = np.log10(obs.std(axis=1) + 1e-9)
    ptp = np.ptp(obs[:, :, [P_OUT, P_CASE, Q_CASE]], axis=1)
    spec = np.abs(np.fft.rfft(obs[:, :, P_OUT] - mean[:, None, P_OUT], axis=1)) ** 2
    bands = np.log10(np.stack([spec[:, 1:5].sum(1), spec[:, 5:20].sum(1), spec[:, 20:].sum(1)], 1) + 1e-12)
    k = max(1, obs.shape[1] // 10)
    change = obs[:, -k:, P_OUT].mean(1) - obs[:, :k, P_OUT].mean(1)
    basis = map_basis(mean[:, P_OUT], mean[:, SPEED], mean[:, TEMP])
    resid = mean[:, [Q_CASE, P_CASE]] - basis @ coef
    return np.concatenate([mean, logstd, ptp, bands, change[:, None], resid], axis=1)


class FeatureState:
    """Window features plus evidence accumulated over each sub-env's episode; ``running``:
    extremes over the whole episode (Diagnose) instead of leaky ones (Detect)."""

    def __init__(self, coef: np.ndarray, running: bool = False):
        self.coef = coef
        self.leak = 0.0 if running else LEAK
        self.ema = None
        self.high = None  # leaky maxima
        self.low = None  # leaky minima

    def snapshot(self):
        """The accumulators, to :meth:`restore` after a look-ahead update."""
        return None if self.ema is None else (self.ema.copy(), self.high.copy(), self.low.copy())

    def restore(self, saved) -> None:
        if saved is not None:
            self.ema, self.high, self.low = saved

    def update(self, obs: np.ndarray, first: np.ndarray) -> np.ndarray:
        """Features (N, 35) of this step's windows; ``first`` marks sub-envs whose episode
        starts with this window (their accumulators restart)."""
        w = window_stats(obs, self.coef)
        tracked = np.stack([w[:, 17], w[:, 18], w[:, 10], w[:, P_OUT] - 1.0, w[:, SPEED] - 1.0], 1)
        extreme = np.stack([w[:, 10], np.abs(w[:, P_OUT] - 1.0)], 1)
        lows = w[:, 5:9]
        if self.ema is None or self.ema.shape[1] != obs.shape[0]:
            self.ema = np.repeat(tracked[None], len(ALPHAS), 0)
            self.high, self.low = extreme.copy(), lows.copy()
        f = np.asarray(first, dtype=bool)[:, None]
        for j, a in enumerate(ALPHAS):
            self.ema[j] = np.where(f, tracked, (1 - a) * self.ema[j] + a * tracked)
        k = self.leak
        self.high = np.where(f, extreme, np.maximum(extreme, (1 - k) * self.high + k * extreme))
        self.low = np.where(f, lows, np.minimum(lows, (1 - k) * self.low + k * lows))
        return np.concatenate([w, self.ema[0], self.ema[1], self.high, self.low], axis=1)


_THREADS = None


def one_thread():
    """A context in which OpenMP runs one thread: the classifiers' predictions for a few
    sub-envs per step are too small to share, and spinning OpenMP teams beside the
    simulator's or torch's threads slow everything down many times over."""
    global _THREADS
    if _THREADS is None:
        from threadpoolctl import ThreadpoolController

        _THREADS = ThreadpoolController()
    return _THREADS.limit(limits=1, user_api="openmp")


def present_class(severity: np.ndarray) -> np.ndarray:
    """Per window of one episode (T, groups severities), the class present so far."""
    seen = np.maximum.accumulate(severity != 0.0, axis=0)
    ranked = np.where(seen, GROUP_CLASS[None, :], np.iinfo(np.int64).max)
    return np.where(seen.any(axis=1), ranked.min(axis=1), 0)


def episode_features(obs, fault_class, severity, episode, coef, running: bool = False):
    """Features (:class:`FeatureState`, ``running`` as there) and labels of a dataset's
    windows, episode by episode in time order: (X, y_now, y_present, episode)."""
    starts = np.flatnonzero(np.r_[True, np.diff(episode) != 0])
    lengths = np.diff(np.r_[starts, episode.size])
    steps = int(lengths.max())
    state = FeatureState(coef, running)
    feats = np.zeros((episode.size, N_FEATURES))
    for k in range(steps):  # step k of every episode at once (ended ones repeat their last)
        alive = lengths > k
        rows = starts + np.minimum(k, lengths - 1)
        out = state.update(obs[rows], np.full(rows.size, k == 0))
        feats[rows[alive]] = out[alive]
    present = np.concatenate([present_class(severity[a:a + n]) for a, n in zip(starts, lengths)])
    return feats, (fault_class > 0).astype(np.int64), present, episode


class SeedEnsemble:
    """Classifiers of one recipe fitted with different seeds, as one: ``predict_proba`` is
    the mean of theirs (gradient boosting's early-stopping split depends on its seed, and a
    single fit's false alarms on an unseen load profile vary from seed to seed several
    times over; the mean of three varies far less)."""

    def __init__(self, members):
        self.members = list(members)
        self.classes_ = self.members[0].classes_

    def predict_proba(self, x: np.ndarray) -> np.ndarray:
        return np.mean([m.predict_proba(x) for m in self.members], axis=0)


def train_features(obs, fault_class, severity, episode, stride: int = 3, seed: int = 0,
                   progress: bool = True, extra=None, detect_seeds: int = 1) -> dict:
    """Fit the healthy map and both classifiers; the model dict. ``extra``: more episodes'
    (obs, fault_class, severity, episode) arrays that the classifiers learn from too (every
    ``stride``-th window), but not the healthy map (the split's healthy windows alone).
    ``detect_seeds`` > 1: the Detect classifier is a :class:`SeedEnsemble` of that many fits
    (seeds ``seed``, ``seed + 1``, ...)."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    coef = fit_healthy_map(obs, fault_class, episode)
    sets = [(obs, fault_class, severity, episode)] + ([tuple(extra)] if extra is not None else [])
    models = {}
    for name in ("detect", "diagnose"):
        xs, ys = [], []
        for o, fc, sev, ep in sets:
            x, y_now, y_present, _ = episode_features(o, fc, sev, ep, coef, running=name == "diagnose")
            pick = np.arange(0, o.shape[0], stride)
            xs.append(x[pick])
            ys.append((y_now if name == "detect" else y_present)[pick])
        x, y = np.concatenate(xs), np.concatenate(ys)
        fits = detect_seeds if name == "detect" else 1
        if progress:
            print(f"fitting the {name} classifier on {len(y)} windows" + (f", seeds {seed}..{seed + fits - 1}"
                                                                           if fits > 1 else ""))
        clfs = [HistGradientBoostingClassifier(max_iter=200, learning_rate=0.1, class_weight="balanced",
                                               random_state=seed + k).fit(x, y) for k in range(fits)]
        models[name] = SeedEnsemble(clfs) if fits > 1 else clfs[0]
    return {"detect": models["detect"], "diagnose": models["diagnose"], "coef": coef}


#: First seed of the episodes ``pump-env train features --retimed N`` adds: N seeds from
#: here, in no suite split (those lie below 500 000; the Detect operating point's
#: calibration flights use 600 000 and 610 000 onwards).
RETIMED_FIRST_SEED = 900_000


def retimed_windows(split, env_id: str, count: int, workers: int = 1, progress: bool = True):
    """``count`` episodes of ``split``'s distribution on its mission families only, their
    load edges re-timed (:class:`agents.augment.RetimedEdges`), seeds from
    :data:`RETIMED_FIRST_SEED`, simulated in ``workers`` processes: dataset arrays
    (obs, fault_class, severity, episode)."""
    import contextlib
    import dataclasses
    import multiprocessing as mp

    from tqdm import tqdm

    from pump_env.loads import MISSIONS

    from .augment import retimed

    missions = tuple(f for f in split.config.families if f in MISSIONS)
    if not missions:
        raise ValueError(f"--retimed: the split's families ({', '.join(split.config.families)}) hold no "
                         f"mission ({', '.join(MISSIONS)}) whose load edges could be re-timed")
    kwargs = {**split.env_kwargs(), "sampler": retimed(dataclasses.replace(split.config, families=missions))}
    seeds = [RETIMED_FIRST_SEED + k for k in range(count)]
    jobs = [(env_id, kwargs, seeds[k:k + 20]) for k in range(0, count, 20)]  # 20 stepped together
    runs = []
    with mp.get_context("spawn").Pool(workers, initializer=_one_compiled_thread) if workers > 1 \
            else contextlib.nullcontext() as pool, \
            tqdm(total=count, desc="re-timed episodes", unit="episode", disable=not progress) as bar:
        for batch in (pool.imap if pool else map)(_episode_batch, jobs):
            runs += batch
            bar.update(len(batch))
    return (np.concatenate([r["obs"] for r in runs]), np.concatenate([r["fault_class"] for r in runs]),
            np.concatenate([r["severity"] for r in runs]),
            np.concatenate([np.full(len(r["obs"]), k) for k, r in enumerate(runs)]))


def _episode_batch(job):
    """:func:`pump_env.datasets.episode_batch` of one (env id, env kwargs, seeds) job: the
    episodes the scalar env would give, bit for bit, at a fraction of its cost."""
    from pump_env.datasets import episode_batch

    return episode_batch(*job)


def _one_compiled_thread():
    """Worker initialiser: the workers already use every core, so one compiled thread each."""
    import numba

    numba.set_num_threads(1)


def save_model(model: dict, path, suite: str, suite_hash: str) -> None:
    """Write the model atomically with skops, its zip members LZMA-compressed (the trees'
    arrays shrink about threefold, a few per cent more than deflated: a committed model
    stays under 4 MiB)."""
    import os
    import pathlib
    import zipfile

    import skops.io as sio

    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    sio.dump({**model, "suite": suite, "suite_hash": suite_hash}, tmp, compression=zipfile.ZIP_LZMA)
    os.replace(tmp, path)


def load_model(path) -> dict:
    """A features model file, refused unless it holds only :data:`TRUSTED` types."""
    import pathlib

    import skops.io as sio

    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"features model {str(path)!r}: no such file")
    try:
        untrusted = set(sio.get_untrusted_types(file=path)) - set(TRUSTED)
    except Exception as err:  # skops raises many kinds for a file that is not its format
        raise ValueError(f"features model {str(path)!r}: not a skops file ({type(err).__name__})") from None
    if untrusted:
        raise ValueError(f"features model {str(path)!r} holds types outside the allowed list: "
                         f"{sorted(untrusted)}; refused")
    try:
        model = sio.load(path, trusted=TRUSTED)
    except Exception as err:  # allowed types with arguments the file chose, a malformed node
        raise ValueError(f"features model {str(path)!r}: its contents do not build a model "
                         f"({type(err).__name__}: {str(err)[:200]}); refused") from None
    if not isinstance(model, dict) or not {"detect", "diagnose", "coef"} <= set(model):
        raise ValueError(f"features model {str(path)!r}: not a pump-env features model")
    return model


class AlarmRule:
    """Detect's alarm from a fault probability per window, with hysteresis: it goes up
    once the probability has been at least ``confidence`` for ``persistence`` windows in a
    row and comes down only after ``persistence`` windows in a row below ``release`` (one
    alarm per episode of evidence, not one per flicker). ``confidence`` must exceed 0.5
    (above the classifier's own decision) and ``release`` must not."""

    def __init__(self, confidence: float, persistence: int, release: float):
        confidence = number_arg(confidence, "features confidence", "(a probability)")
        release = number_arg(release, "features release", "(a probability)")
        if not 0.5 < confidence < 1.0:
            raise ValueError(f"features confidence = {confidence:g}: must lie in (0.5, 1)")
        if not 0.0 < release <= 0.5:
            raise ValueError(f"features release = {release:g}: must lie in (0, 0.5]")
        persistence = number_arg(persistence, "features persistence", "windows", low=1.0)
        if persistence != int(persistence):
            raise ValueError(f"features persistence = {persistence:g}: give a whole number of windows")
        self.confidence, self.persistence, self.release = confidence, int(persistence), release
        self._runs = Persistence()
        self._up = None
        self._quiet = None

    def update(self, p_fault: np.ndarray, first: np.ndarray) -> np.ndarray:
        """The alarm state (bool per sub-env) after this window's ``p_fault``; ``first``
        where an episode begins (:func:`agents.alarms.episode_starts`)."""
        n = p_fault.size
        first = np.asarray(first, dtype=bool)
        ones = np.ones(n, dtype=np.int64)
        sure = self._runs.update(ones, p_fault >= self.confidence, first) >= self.persistence
        if self._up is None or self._up.size != n:
            self._up, self._quiet = np.zeros(n, dtype=bool), np.zeros(n, dtype=np.int64)
        self._quiet = np.where(p_fault < self.release, np.where(first, 0, self._quiet) + 1, 0)
        self._up = (np.where(first, False, self._up) | sure) & (self._quiet < self.persistence)
        return self._up.copy()


#: Detect's operating point, chosen for the leaderboard's Detect model
#: (``benchmarks/models/features-retimed-v2.skops``) without the test splits by
#: ``benchmarks/detect_operating_point.py`` (:func:`choose` there; results in
#: ``benchmarks/results/detect-operating-point.json``): the highest val event detection
#: whose false alarms over val's and 40 healthy calibration flight hours (20 of them
#: re-timed) stay within the aim's 0.1 per flight hour, of confidence 0.80..0.96 and
#: persistence 1..8.
DETECT_CONFIDENCE, DETECT_PERSISTENCE, DETECT_RELEASE = 0.96, 1, 0.5
#: A Detect operating point chosen for one model file travels beside it as
#: ``MODEL`` + this suffix (JSON: ``{"detect": {"confidence": .., "persistence": ..,
#: "release": ..}, "chosen_on": ..}``, written by ``benchmarks/detect_operating_point_v3.py``
#: for benchmark v3's model); the agent takes it in place of :data:`DETECT_CONFIDENCE` ...
#: A model without one keeps those.
ALARM_RULE_SUFFIX = ".alarm.json"
#: Diagnose's declaration rule chosen for one model file, beside it as ``MODEL`` + this
#: suffix (JSON: ``{"diagnose": {"confidence": .., "persistence": ..}, "chosen_on": ..}``,
#: written by ``benchmarks/diagnose_rule_v3.py``); the agent takes it in place of
#: :data:`DIAGNOSE_CONFIDENCE` and :data:`DIAGNOSE_PERSISTENCE`.
DECLARE_RULE_SUFFIX = ".declare.json"


def _rule_file(model_path: str, suffix: str, task: str, names: tuple[str, ...], what: str) -> dict | None:
    """The fields ``names`` of the ``task`` rule (``what``, in messages) kept beside
    ``model_path`` in ``MODEL + suffix``, or None if there is none; a file that is not
    such a rule is refused, naming the file and the field."""
    import json
    import pathlib

    path = pathlib.Path(str(model_path) + suffix)
    if not path.is_file():
        return None
    try:
        rule = json.loads(path.read_text(encoding="utf-8"))[task]
        fields = {name: rule[name] for name in names}
    except (ValueError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: not a JSON {what} ({err})") from None
    except (KeyError, TypeError) as err:
        listed = [f"{task}.{n}" for n in names]
        raise ValueError(f"{path}: {'an' if what[0] in 'aeiou' else 'a'} {what} needs {', '.join(listed[:-1])} and "
                         f"{listed[-1]} (missing or misplaced: {err})") from None
    if any(isinstance(v, bool) for v in fields.values()):
        raise ValueError(f"{path}: {task}.{', '.join(names[:-1])} and {names[-1]} must be numbers")
    return fields


def read_alarm_rule(model_path: str) -> AlarmRule | None:
    """The Detect rule kept beside ``model_path`` (:data:`ALARM_RULE_SUFFIX`), or None if
    there is none. A file that is not such a rule is refused, naming the file and the field."""
    fields = _rule_file(model_path, ALARM_RULE_SUFFIX, "detect", ("confidence", "persistence", "release"),
                        "alarm rule")
    try:
        return None if fields is None else AlarmRule(**fields)
    except ValueError as err:
        raise ValueError(f"{model_path}{ALARM_RULE_SUFFIX}: {err}") from None


#: Diagnose's default: a class is declared once it has been the most probable, at least
#: 0.94, for 3 windows in a row.
DIAGNOSE_CONFIDENCE, DIAGNOSE_PERSISTENCE = 0.94, 3


class DeclareRule:
    """Diagnose's declaration from class probabilities per window: a fault class is
    declared once it has been the most probable, with probability at least
    ``confidence``, for ``persistence`` windows in a row (restarting with each episode)."""

    def __init__(self, confidence: float, persistence: int):
        confidence = number_arg(confidence, "features confidence", "(a probability)")
        if not 0.0 < confidence < 1.0:
            raise ValueError(f"features confidence = {confidence:g}: must lie in (0, 1)")
        persistence = number_arg(persistence, "features persistence", "windows", low=1.0)
        if persistence != int(persistence):
            raise ValueError(f"features persistence = {persistence:g}: give a whole number of windows")
        self.confidence, self.persistence = confidence, int(persistence)
        self._runs = Persistence()

    def update(self, p: np.ndarray, classes, first: np.ndarray) -> np.ndarray:
        """The class declared now per sub-env (0: none yet) from this window's class
        probabilities ``p`` (N, classes) over ``classes``; ``first`` where an episode begins."""
        cls = np.asarray(classes)[p.argmax(axis=1)]
        sure = (p.max(axis=1) >= self.confidence) & (cls > 0)
        return np.where(self._runs.update(cls, sure, first) >= self.persistence, cls, 0).astype(np.int64)


def read_declare_rule(model_path: str) -> DeclareRule | None:
    """The Diagnose rule kept beside ``model_path`` (:data:`DECLARE_RULE_SUFFIX`), or None
    if there is none. A file that is not such a rule is refused, naming the file and the field."""
    fields = _rule_file(model_path, DECLARE_RULE_SUFFIX, "diagnose", ("confidence", "persistence"), "declaration rule")
    try:
        return None if fields is None else DeclareRule(**fields)
    except ValueError as err:
        raise ValueError(f"{model_path}{DECLARE_RULE_SUFFIX}: {err}") from None


class FeatureAgent:
    """``features=MODEL.skops`` on Detect or Diagnose. Detect: the alarm of an
    :class:`AlarmRule` on the probability of a fault now (operating point: the rule kept
    beside the model, :func:`read_alarm_rule`, else :data:`DETECT_CONFIDENCE` ...; given
    ``confidence`` or ``persistence`` override both). Diagnose: declares the class present so far once its
    probability has been at least ``confidence`` for ``persistence`` windows in a row
    (:class:`DeclareRule`; the rule kept beside the model, :func:`read_declare_rule`, else
    :data:`DIAGNOSE_CONFIDENCE` and :data:`DIAGNOSE_PERSISTENCE`)."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, path: str, confidence: float | None = None,
                 persistence: int | None = None, release: float = DETECT_RELEASE):
        self.task = task_of(env_id)
        if self.task == "maintain":
            raise ValueError("the features agent is a Detect and Diagnose baseline")
        model = load_model(path)
        self.clf = model[self.task]
        self.state = FeatureState(np.asarray(model["coef"]), running=self.task == "diagnose")
        if self.task == "detect":
            kept = read_alarm_rule(path) if confidence is None and persistence is None else None
            self.rule = kept or AlarmRule(DETECT_CONFIDENCE if confidence is None else confidence,
                                          DETECT_PERSISTENCE if persistence is None else persistence, release)
            self.declare = None
        else:
            self.rule = None
            kept = read_declare_rule(path) if confidence is None and persistence is None else None
            self.declare = kept or DeclareRule(DIAGNOSE_CONFIDENCE if confidence is None else confidence,
                                               DIAGNOSE_PERSISTENCE if persistence is None else persistence)

    def probabilities(self, obs: np.ndarray, info: dict) -> np.ndarray:
        """The classifier's class probabilities (N, classes) for this step's windows
        (the episode accumulators advance)."""
        if obs.shape[2] < 5:
            raise ValueError("the features agent needs the suites' five channels (oil temperature last)")
        x = self.state.update(obs.astype(np.float64), episode_starts(info))
        with one_thread():
            return self.clf.predict_proba(x)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        p = self.probabilities(obs, info)
        if self.rule is not None:
            self.alarm_score = fault_probability(p, self.clf.classes_)
            return self.rule.update(self.alarm_score, episode_starts(info)).astype(np.int64)
        return self.declare.update(p, self.clf.classes_, episode_starts(info))


def fault_probability(p: np.ndarray, classes) -> np.ndarray:
    """The probability of any fault (1 - that of class 0) from class probabilities."""
    return 1.0 - p[:, list(classes).index(0)]


def train_command(args) -> str:
    """``pump-env train features``: the split's dataset (written to a temporary file, or
    ``--data``), the model fitted and saved to ``--out``; the line to print."""
    import pathlib
    import tempfile

    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.datasets import write_dataset
    from pump_env.envs.replay import open_dataset, read_checked, stale_recording

    def read(path):  # what replay accepts, and only that
        with open_dataset(path) as f:
            if args.split not in f:
                raise ValueError(f"--data {path} has no split {args.split!r}; splits: {list(f)}")
            grp = f[args.split]
            stale = stale_recording(grp.attrs, path)
            if stale:
                raise ValueError(f"--data {stale}")
            d = read_checked(grp, path)
            return (d["obs"], d["fault_class"], d["severity"], d["episode"],
                    str(grp.attrs["suite"]), str(grp.attrs["suite_hash"]))

    if args.data:
        data = read(args.data)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            data = read(write_dataset(args.suite, args.split, pathlib.Path(tmp) / "train.h5",
                                      workers=args.workers, limit=args.limit))
    obs, fault_class, severity, episode, suite, suite_hash = data
    spec = get_suite(suite)  # a retired suite is refused here
    extra = None
    if args.retimed:
        print(f"simulating {args.retimed} re-timed episodes (seeds {RETIMED_FIRST_SEED}..)")
        extra = retimed_windows(spec.split(args.split), spec.env_id, args.retimed, args.workers)
    model = train_features(obs, fault_class, severity, episode, seed=args.seed, extra=extra,
                           detect_seeds=args.detect_seeds)
    save_model(model, args.out, suite, suite_hash)
    detect, diagnose = suite.replace("diagnose-", "detect-"), suite.replace("detect-", "diagnose-")
    return (f"wrote {args.out} (trained on {suite} [{suite_hash}] {args.split}, classes "
            f"{', '.join(CLASS_NAMES)}); score it with: pump-env evaluate features={args.out} "
            f"--suite {detect} (or {diagnose}) --split test")
