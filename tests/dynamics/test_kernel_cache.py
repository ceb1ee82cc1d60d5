"""The kernel cache is keyed on code: an edited comment or docstring recompiles nothing,
a changed expression, constant or name recompiles (dynamics._jit)."""

import json
import os
import pathlib
import subprocess
import sys
import textwrap

import pytest

from dynamics._jit import code_hash, sources_hash
from tests.helpers import ROOT

KERNELS = '''\
"""Two kernels."""

from dynamics._jit import jit

SCALE = 2.0


@jit
def double(x):
    """Twice x."""
    return SCALE * x  # scaled


@jit
def triple(x):
    return 3.0 * x
'''

RUN = """\
import json
import scratch_kernels as k

values = [k.double(1.5), k.triple(1.5)]
stats = {f.__name__: [sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values())]
         for f in (k.double, k.triple)}
print(json.dumps({"values": values, "stats": stats}))
"""


def _run(folder):
    """Call both kernels in a fresh process; their values and (cache hits, misses)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(folder / "cache"),
           "PYTHONPATH": os.pathsep.join([str(folder), str(ROOT)])}
    out = subprocess.run([sys.executable, "-c", RUN], cwd=folder, env=env, capture_output=True,
                         text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_a_comment_or_docstring_edit_loads_the_cache_and_a_code_change_recompiles(tmp_path):
    path = tmp_path / "scratch_kernels.py"
    path.write_text(KERNELS)
    first = _run(tmp_path)
    assert first == {"values": [3.0, 4.5], "stats": {"double": [0, 1], "triple": [0, 1]}}
    # comments, docstrings and blank lines that move both kernels down: both loaded
    path.write_text(KERNELS.replace('"""Two kernels."""', '"""Two kernels,\n\n\nedited."""\n# a comment\n')
                    .replace('"""Twice x."""', '"""Two times x (edited)."""')
                    .replace("# scaled", "# scaled by SCALE"))
    assert _run(tmp_path)["stats"] == {"double": [1, 0], "triple": [1, 0]}
    # a constant the file's kernel reads: the file's kernels recompile, with the new value
    path.write_text(KERNELS.replace("SCALE = 2.0", "SCALE = 4.0"))
    changed = _run(tmp_path)
    assert changed == {"values": [6.0, 4.5], "stats": {"double": [0, 1], "triple": [0, 1]}}
    # a kernel's own expression: the file's code changed, so its kernels recompile
    path.write_text(KERNELS.replace("SCALE = 2.0", "SCALE = 4.0").replace("3.0 * x", "x * 3.0"))
    assert _run(tmp_path)["stats"] == {"double": [0, 1], "triple": [0, 1]}


CODE = textwrap.dedent('''\
    """Module docstring."""

    LIMIT = 1.0


    def f(x, y):
        """Docstring."""
        z = x + y  # comment
        return min(z, LIMIT)
    ''')


@pytest.mark.parametrize("edit", [
    lambda s: s.replace('"""Docstring."""', '"""Another\n    docstring."""'),
    lambda s: s.replace('"""Module docstring."""', ""),
    lambda s: s.replace("# comment", "# another comment"),
    lambda s: s.replace("\n\n\ndef", "\n# a line\n\n\n\ndef"),
    lambda s: s.replace("x + y", "(x +\n         y)"),
])
def test_the_code_hash_ignores_comments_docstrings_and_layout(edit):
    assert edit(CODE) != CODE and code_hash(edit(CODE)) == code_hash(CODE)


@pytest.mark.parametrize("edit", [
    lambda s: s.replace("LIMIT = 1.0", "LIMIT = 1.5"),
    lambda s: s.replace("x + y", "y + x"),
    lambda s: s.replace("z = x + y", "w = x + y").replace("min(z", "min(w"),
    lambda s: s.replace("min(", "max("),
])
def test_the_code_hash_changes_with_the_code(edit):
    assert code_hash(edit(CODE)) != code_hash(CODE)


def test_the_cache_folder_follows_the_code_of_every_source(tmp_path):
    (tmp_path / "blocks").mkdir()
    (tmp_path / "a.py").write_text(CODE)
    (tmp_path / "blocks" / "b.py").write_text("K = 2  # a constant\n")
    key = sources_hash(tmp_path)
    (tmp_path / "blocks" / "b.py").write_text('"""Docstring."""\n\nK = 2  # another comment\n')
    assert sources_hash(tmp_path) == key
    (tmp_path / "blocks" / "b.py").write_text("K = 3\n")
    assert sources_hash(tmp_path) != key
    # a source left out (ripple fidelity's reader, for its table's key) is not read
    skipped = sources_hash(tmp_path, exclude=("blocks/b.py",))
    (tmp_path / "blocks" / "b.py").write_text("K = 4\n")
    assert sources_hash(tmp_path, exclude=("blocks/b.py",)) == skipped != sources_hash(tmp_path)


def test_code_hashes_are_kept_by_content_and_a_bad_memo_is_parsed_again(tmp_path, monkeypatch):
    """A file's code hashes come back from the memo by its bytes, equal to a fresh parse;
    an unreadable memo is ignored (the file is parsed again) and rewritten."""
    from dynamics import _jit

    monkeypatch.setattr(_jit, "CACHE_BASE", tmp_path / "cache")
    _jit._memo.cache_clear()
    path = tmp_path / "k.py"
    path.write_text(CODE)
    fresh = _jit._file_code(str(path), 0, 0)
    assert fresh[0] == code_hash(CODE) and len(fresh[1]) == 1
    _jit._memo.cache_clear()
    assert _jit._file_code.__wrapped__(str(path), 0, 0) == fresh  # read back from the memo file
    _jit._memo_path().write_text("{not json")
    _jit._memo.cache_clear()
    assert _jit._file_code.__wrapped__(str(path), 0, 0) == fresh
    assert json.loads(_jit._memo_path().read_text())  # rewritten
    _jit._memo.cache_clear()


def _run_with(folder, cache):
    """As :func:`_run`, with ``NUMBA_CACHE_DIR`` = ``cache``; also the warnings printed."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": os.pathsep.join([str(folder), str(ROOT)])}
    done = subprocess.run([sys.executable, "-c", RUN], cwd=folder, env=env, capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1]), done.stderr


def _in_tree(folder):
    return sorted(p.name for p in folder.rglob("__pycache__/*.nb*"))


def test_a_damaged_cache_entry_compiles_again_with_a_warning_and_is_rewritten(tmp_path):
    (tmp_path / "scratch_kernels.py").write_text(KERNELS)
    cache = tmp_path / "cache"
    assert _run_with(tmp_path, cache)[0]["values"] == [3.0, 4.5]
    index = sorted(cache.rglob("*.nbi"))
    data = sorted(cache.rglob("*.nbc"))
    assert index and data
    index[0].write_bytes(index[0].read_bytes()[:12])  # a truncated index
    for d in data:
        d.write_bytes(b"not a pickle")  # and data that does not unpickle
    out, err = _run_with(tmp_path, cache)
    assert out["values"] == [3.0, 4.5] and "a damaged kernel cache entry was ignored" in err
    assert out["stats"] == {"double": [0, 1], "triple": [0, 1]}
    again, err = _run_with(tmp_path, cache)
    assert again["stats"] == {"double": [1, 0], "triple": [1, 0]} and "damaged" not in err


def test_a_cache_folder_others_can_write_is_never_read(tmp_path):
    """numba's index files are pickles: a folder another user could write might hold one
    that runs code, so it is not read (and the kernels compile elsewhere, privately)."""
    (tmp_path / "scratch_kernels.py").write_text(KERNELS)
    cache = tmp_path / "cache"
    _run_with(tmp_path, cache)
    os.chmod(cache, 0o777)
    try:
        out, err = _run_with(tmp_path, cache)
    finally:
        os.chmod(cache, 0o700)
    assert out["values"] == [3.0, 4.5] and out["stats"] == {"double": [0, 1], "triple": [0, 1]}
    assert "is not private" in err and "writable by others" in err
    assert _in_tree(tmp_path) == []


def test_a_cache_folder_that_cannot_be_made_never_falls_back_into_the_source_tree(tmp_path):
    """numba caches beside the source when its folder cannot be written, keyed per file,
    so an edit elsewhere read stale kernels; a private folder is used instead."""
    (tmp_path / "scratch_kernels.py").write_text(KERNELS)
    blocker = tmp_path / "a-file"
    blocker.write_text("in the way")
    out, err = _run_with(tmp_path, blocker / "cache")
    assert out["values"] == [3.0, 4.5] and "cannot be created" in err
    assert _in_tree(tmp_path) == [] and _in_tree(ROOT / "dynamics") == []


def test_a_read_only_warm_cache_is_read_from_a_private_copy(tmp_path, monkeypatch):
    from dynamics import _jit

    warm = tmp_path / "warm"
    (warm / "sub").mkdir(parents=True)
    (warm / "sub" / "kernel.nbi").write_bytes(b"index")
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if pathlib.Path(p) == warm else real(p, mode))
    folder, warning = _jit.kernel_cache_folder(warm)
    assert warning is None and pathlib.Path(folder) != warm
    assert (pathlib.Path(folder) / "sub" / "kernel.nbi").read_bytes() == b"index"
    assert _jit.untrusted(pathlib.Path(folder)) is None
    (warm / "sub" / "kernel.nbi").chmod(0o666)
    warm.chmod(0o755)
    assert "kernel.nbi is writable by others" in _jit.untrusted(warm)
    warm.chmod(0o700)  # no one else may enter it: what it holds is out of their reach
    assert _jit.untrusted(warm) is None
    warm.chmod(0o770)
    assert "writable by its group" in _jit.untrusted(warm)


def test_a_written_model_module_is_written_again_when_it_no_longer_matches_its_digest(tmp_path):
    from dynamics import compiled

    path = tmp_path / "m.py"
    made = []
    make = lambda: made.append(1) or "X = 1\n"  # noqa: E731
    compiled._written(path, make)
    compiled._written(path, make)
    assert made == [1]  # the second call found it
    path.write_text("X = 1\nimport os  # appended by someone\n")
    compiled._written(path, make)
    assert made == [1, 1] and path.read_text() == "X = 1\n"
