"""The one numba decorator every compiled kernel uses, with a disk cache keyed by source.

numba's own cache only notices edits to the file that holds a function, not to the files
it imports constants from. The cache folder is therefore named after a hash of every
source file of :mod:`dynamics`, so a changed block never reuses a stale kernel, and a
second process with the same sources loads the compiled kernels instead of recompiling.
Set ``PUMP_ENV_CACHE`` to move the cache (default ``~/.cache/pump-env``).
"""

from __future__ import annotations

import hashlib
import os
import pathlib

import numba


def _source_hash() -> str:
    root = pathlib.Path(__file__).parent
    h = hashlib.sha256(numba.__version__.encode())
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


if "NUMBA_CACHE_DIR" not in os.environ:
    _base = pathlib.Path(os.environ.get("PUMP_ENV_CACHE", pathlib.Path.home() / ".cache" / "pump-env"))
    numba.config.CACHE_DIR = str(_base / "numba" / _source_hash())

#: Decorator for scalar laws and kernels: compiled, cached on disk, IEEE semantics kept
#: (no fastmath) so results are bit-reproducible; numpy error model (no Python exceptions
#: raised on division by zero inside the hot loop).
jit = numba.njit(cache=True, error_model="numpy")

#: Same, for the batch driver that spreads pumps over threads.
jit_parallel = numba.njit(cache=True, error_model="numpy", parallel=True)
