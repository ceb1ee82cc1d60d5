"""Versions: which behaviour computed a result, bumped by hand when behaviour changes.

A result (a leaderboard row, a recorded dataset, an operating-point sweep) is fresh when
the versions it records are today's, so a refactor that changes no behaviour re-runs
nothing, and a change that does bumps a version here (or an agent's own ``version``).
Source text is never fingerprinted. What keeps the versions honest is the behaviour test
(``tests/behaviour.py``): it simulates a handful of short scenarios and quick-split
episodes, runs every built-in agent on a few, and holds a digest of their rounded outputs,
actions and scores to the values recorded under today's versions; when behaviour moves
without a bump it fails and names the version to bump.

* :data:`MODEL_VERSION`: the simulated world — dynamics (blocks, laws, integrator,
  tolerances), faults, sensors and noise, load cycles, the episode sampler, scenarios, the
  environments' observations, labels and rewards, and the twin oracle's visibility of
  fault events (:mod:`.benchmark.visibility`, which simulates).
* :data:`METRICS_VERSION`: how the benchmark scores records (:mod:`.benchmark.metrics`
  and the runner's judging of alarms, declarations and replacements).
* A suite's identity is the hash of its definition (:meth:`.benchmark.suites.Suite.version_hash`).
* Each agent factory carries its own ``version`` (an attribute; the built-in baselines in
  :mod:`agents` have one each), and a trained model is identified by its file's SHA-256
  (:func:`.benchmark.agents.model_files`).
"""

from __future__ import annotations

import hashlib
import pathlib

#: The simulated world's behaviour (2.1 .. 2.3: physics III in part, the jam's two components and the
#: v2 sampler drawing them, drag torque, cradle friction under load, the pre-compression of
#: entrained air, the bank's swash moment calibrated on the resolved bank; 2.4: the inlet
#: pressure, cavitating chambers and the mean-value filling loss, the p_in signal; 2.5: no
#: vapour term far above the vapour pressure, which moves piston fidelity's last bits; 2.6: the
#: mean-value default tolerance 5e-4, from 1e-4; 2.7: the compensator's damping orifice at
#: the sensing pin and the relief poppet's lift resolved to a tenth of its old tolerance, in
#: both fidelities, and the outlet line between the gallery and the circuit at piston
#: fidelity): bump when observations, labels or rewards change by any bit.
MODEL_VERSION = "2.7"
#: The benchmark's scoring: bump when a metric or the judging of a record changes.
METRICS_VERSION = "2.0"


def file_sha256(path: pathlib.Path) -> str:
    """The SHA-256 of a file's bytes, in hex (what ``sha256sum`` prints)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
