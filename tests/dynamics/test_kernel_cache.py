"""The kernel cache is keyed on code: an edited comment or docstring recompiles nothing,
a changed expression, constant or name recompiles (dynamics._jit)."""

import json
import os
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
