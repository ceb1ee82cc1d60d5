"""A compiled predictor for a fitted scikit-learn ``HistGradientBoostingClassifier``
(binary or multiclass, numeric features, missing values allowed), for callers that predict a few
rows at a time: scikit-learn calls its tree walk once per tree, several µs each, so one
row through 6 classes x 200 rounds costs about 10 ms, most of a learned probe's training
run (``agents.probe_rl``); compiled, about 50 µs (``benchmarks/bench_tree_kernel.py``). Here every tree is flattened into one set of node
arrays and walked by a numba kernel, with scikit-learn's own rule at each node (a missing
value goes the side the node learned; otherwise left when the value is at most the
node's threshold), and the raw scores, summed from the baseline in the rounds' order,
become probabilities by the softmax (binary: one score per row, by the logistic
function, as scikit-learn's binary loss has it). A test holds it to ``predict_proba``.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def _raw_scores(x, baseline, roots, tree_class, feature, threshold, missing_left, left, right, leaf, value):
    """Raw scores (rows, classes): each row's baseline plus, tree by tree, its leaf's value."""
    out = np.empty((x.shape[0], baseline.size))
    for r in range(x.shape[0]):
        for c in range(baseline.size):
            out[r, c] = baseline[c]
        for t in range(roots.size):
            node = roots[t]
            while not leaf[node]:
                v = x[r, feature[node]]
                if np.isnan(v):
                    node = left[node] if missing_left[node] else right[node]
                else:
                    node = left[node] if v <= threshold[node] else right[node]
            out[r, tree_class[t]] += value[node]
    return out


class CompiledClassifier:
    """``predict_proba`` of a fitted ``HistGradientBoostingClassifier`` on numeric
    features, compiled (see the module docstring); ``classes_`` as the model's."""

    def __init__(self, model):
        predictors = model._predictors  # rounds x classes of TreePredictor (scikit-learn's own layout)
        n_classes = len(model.classes_)
        if model.n_trees_per_iteration_ != (1 if n_classes == 2 else n_classes):
            raise ValueError(f"a classifier with one tree per class and round is needed, or one per round for two "
                             f"classes (got {model.n_trees_per_iteration_} for {n_classes} classes)")
        arrays = {k: [] for k in ("feature", "threshold", "missing_left", "left", "right", "leaf", "value")}
        roots, tree_class, offset = [], [], 0
        for round_ in predictors:
            for c, tree in enumerate(round_):
                nodes = tree.nodes
                if nodes["is_categorical"].any():
                    raise ValueError("categorical splits are not supported")
                roots.append(offset)
                tree_class.append(c)
                arrays["feature"].append(nodes["feature_idx"].astype(np.int64))
                arrays["threshold"].append(nodes["num_threshold"].astype(np.float64))
                arrays["missing_left"].append(nodes["missing_go_to_left"].astype(np.bool_))
                arrays["left"].append(nodes["left"].astype(np.int64) + offset)
                arrays["right"].append(nodes["right"].astype(np.int64) + offset)
                arrays["leaf"].append(nodes["is_leaf"].astype(np.bool_))
                arrays["value"].append(nodes["value"].astype(np.float64))
                offset += len(nodes)
        self.classes_ = model.classes_
        self.n_features_in_ = model.n_features_in_
        self._args = (np.ascontiguousarray(model._baseline_prediction.reshape(-1), dtype=np.float64),
                      np.array(roots, dtype=np.int64), np.array(tree_class, dtype=np.int64),
                      *(np.concatenate(arrays[k]) for k in arrays))

    def predict_proba(self, x) -> np.ndarray:
        """Class probabilities (rows, classes) of ``x`` (rows, features)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self.n_features_in_:
            raise ValueError(f"x: {x.shape}, expected (rows, {self.n_features_in_})")
        raw = _raw_scores(x, *self._args)
        if len(self.classes_) == 2:  # one score, the log-odds of the second class
            p = 1.0 / (1.0 + np.exp(-raw[:, 0]))
            return np.stack([1.0 - p, p], axis=1)
        raw -= raw.max(axis=1, keepdims=True)
        p = np.exp(raw)
        return p / p.sum(axis=1, keepdims=True)

    def predict(self, x) -> np.ndarray:
        """The most probable class of each row."""
        return self.classes_[np.argmax(self.predict_proba(x), axis=1)]
