"""The one numba decorator every compiled kernel uses, with a disk cache keyed on code.

A kernel is recompiled when code it runs changes, never for an edited comment, docstring
or blank line: both keys below follow :func:`code_hash`, a hash of a source's syntax tree
without its docstrings (comments and layout are not in the tree).

* The cache folder is named after the code of every source of :mod:`dynamics`
  (:func:`sources_hash`, with numba's and Python's versions): numba's own cache only
  notices the file that holds a kernel, not the files it imports constants from, so a
  changed block never reuses a stale kernel. The modules written for a model
  (:mod:`dynamics.compiled`) are kept in a folder of the same name.
* Inside it, numba stamps each kernel's index with its file's bytes and names it after
  the kernel's first line; :class:`CodeLocator` stamps it with the file's code hash and
  names it after the kernel's own code instead, so a comment that moves a kernel keeps it.

A second process with the same code loads the compiled kernels instead of recompiling.
Set ``PUMP_ENV_CACHE`` to move the cache (default ``~/.cache/pump-env``); a
``NUMBA_CACHE_DIR`` set by hand is used as it is, under the same rules
(:func:`kernel_cache_folder`): numba's index files are pickles, so a folder another user
could write is never read; a read-only one (a pre-built image) is read from a private
copy; a damaged entry compiles again. The written model modules are checked against
their digest before they are imported (:mod:`dynamics.compiled`).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import inspect
import json
import os
import pathlib
import platform

import numba
from numba.core import caching

#: The :mod:`dynamics` package folder, whose sources key the cache folder.
PACKAGE = pathlib.Path(__file__).parent
#: The cache's base folder (``PUMP_ENV_CACHE``, default ``~/.cache/pump-env``).
CACHE_BASE = pathlib.Path(os.environ.get("PUMP_ENV_CACHE", pathlib.Path.home() / ".cache" / "pump-env"))
# numba's locator for NUMBA_CACHE_DIR and its cache implementation (older numba names
# them with a leading underscore)
_UserProvidedLocator = getattr(caching, "UserProvidedCacheLocator", None) or caching._UserProvidedCacheLocator
_CacheImpl = getattr(caching, "CacheImpl", None) or caching._CacheImpl


def _code(tree: ast.AST) -> tuple[str, dict[int, str]]:
    """The code hash of a parsed source and of each function in it, by the line it starts
    on (its first decorator's), leaving the string statements out of ``tree``."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list):
            kept = [s for s in body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant)
                                            and isinstance(s.value.value, str))]
            node.body = kept or [ast.Pass()]

    def digest(node):
        return hashlib.sha256(ast.dump(node, include_attributes=False).encode()).hexdigest()

    functions = {min([n.lineno] + [d.lineno for d in n.decorator_list]): digest(n)
                 for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    return digest(tree), functions


def code_hash(source: str) -> str:
    """Hex digest of the code of Python ``source``: its syntax tree without line numbers,
    with every string statement (docstrings, which do nothing) left out."""
    return _code(ast.parse(source))[0]


def _memo_path() -> pathlib.Path:
    """Where code hashes are kept between processes, by the SHA-256 of a file's bytes
    (parsing and dumping every source of :mod:`dynamics` takes about a third of a second,
    which every import would pay): one file per Python version and per text of
    :func:`_code`, so a changed hashing never reads another's values."""
    scheme = hashlib.sha256(inspect.getsource(_code).encode()).hexdigest()[:12]
    return CACHE_BASE / f"code-hashes-python{platform.python_version()}-{scheme}.json"


@functools.lru_cache(maxsize=1)
def _memo() -> dict:
    try:
        return json.loads(_memo_path().read_text())
    except (OSError, ValueError):  # none yet, or unreadable: parse again
        return {}


def _remember(key: str, value: list) -> None:
    """Add a file's code hashes to the memo, written atomically (a cache that cannot be
    written only costs the parse again)."""
    memo = _memo()
    memo[key] = value
    path = _memo_path()
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(memo))
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)


@functools.lru_cache(maxsize=None)
def _file_code(path: str, mtime_ns: int, size: int) -> tuple[str, dict[int, str]]:
    # memoised on the file's stat in a process, as numba's own stamp is, so an edit is seen;
    # across processes by the file's bytes
    data = pathlib.Path(path).read_bytes()
    key = hashlib.sha256(data).hexdigest()
    known = _memo().get(key)
    if known is None:
        file_hash, functions = _code(ast.parse(data.decode("utf-8")))
        _remember(key, [file_hash, functions])
        return file_hash, functions
    return known[0], {int(line): h for line, h in known[1].items()}


def file_code(path) -> tuple[str, dict[int, str]]:
    """:func:`code_hash` of the file at ``path``, and of each function in it by its first line."""
    st = os.stat(path)
    return _file_code(str(path), st.st_mtime_ns, st.st_size)


def sources_hash(root: pathlib.Path = PACKAGE, exclude: tuple[str, ...] = ()) -> str:
    """16 hex digits over the code of every ``.py`` under ``root`` (by relative path; but
    the relative paths in ``exclude``), and the numba and Python versions (a syntax tree's
    form is Python's)."""
    h = hashlib.sha256(f"numba {numba.__version__} python {platform.python_version()}".encode())
    for path in sorted(root.rglob("*.py")):
        if path.relative_to(root).as_posix() in exclude:
            continue
        h.update(path.relative_to(root).as_posix().encode())
        h.update(file_code(path)[0].encode())
    return h.hexdigest()[:16]


class CodeLocator(_UserProvidedLocator):
    """numba's locator for ``NUMBA_CACHE_DIR``, for the kernels of :data:`jit` and
    :data:`jit_parallel` only: an index is stamped with its file's :func:`code_hash` (not
    its bytes) and told apart from same-named kernels of the file by the kernel's own code
    (not its line number)."""

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        self._stamp, functions = file_code(py_file)
        self._kernel_code = functions[py_func.__code__.co_firstlineno][:16]

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return self._kernel_code

    @classmethod
    def from_function(cls, py_func, py_file):
        # a kernel of jit, defined by a def statement in a file (others: numba's own locators)
        if not (getattr(py_func, "_code_keyed", False) and os.path.isfile(py_file)
                and py_func.__code__.co_firstlineno in file_code(py_file)[1]):
            return None
        return super().from_function(py_func, py_file)


_CacheImpl._locator_classes.insert(0, CodeLocator)


def untrusted(folder: pathlib.Path) -> str | None:
    """Why the kernels in ``folder`` could run code another user chose (numba's index
    files are pickles), or None: the folder must be owned by this user (or root) and
    writable by no one else, and so must everything in it, unless no one else may enter
    it (then what it holds is out of their reach, whatever the umask gave it)."""
    me = os.getuid()
    private = not folder.lstat().st_mode & 0o011
    for path in [folder] if private else [folder, *folder.rglob("*")]:
        st = path.lstat()
        if st.st_uid not in (me, 0):
            return f"{path} belongs to another user (uid {st.st_uid})"
        if st.st_mode & 0o022 and not path.is_symlink():
            return f"{path} is writable by {'others' if st.st_mode & 0o002 else 'its group'}"
    return None


def _private_copy(folder: pathlib.Path | None) -> str:
    """A new folder only this user can write, holding a copy of ``folder``'s kernels if given."""
    import shutil
    import tempfile

    target = pathlib.Path(tempfile.mkdtemp(prefix="pump-env-kernels-"))
    if folder is not None and folder.is_dir():
        shutil.copytree(folder, target, dirs_exist_ok=True, symlinks=False)
    return str(target)


def kernel_cache_folder(folder: pathlib.Path) -> tuple[str, str | None]:
    """The folder the kernels are cached in, given the one wanted, and a warning to give
    (None if it is the wanted one): a folder others could write is never read, a
    read-only one is read from a private copy (a pre-built image's kernels are used,
    this process's new ones kept apart), and the cache never falls back into the source
    tree (numba's own fallback when its folder cannot be written)."""
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    except OSError as err:
        return _private_copy(None), (f"the kernel cache {folder} cannot be created ({err.strerror}): kernels "
                                     "compile into a private temporary folder, again in every process")
    why = untrusted(folder)
    if why:
        return _private_copy(None), (f"the kernel cache {folder} is not private ({why}): it is not read, since "
                                     "its files could run code; kernels compile into a private temporary folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        return _private_copy(folder), None  # a read-only warm cache: used, from a copy
    return str(folder), None


def _cache_miss_on_damage(load):
    """numba's cache reader, reading a damaged entry (a truncated index, data that does
    not unpickle or rebuild) as a miss with a warning, so the kernel compiles again and
    its entry is rewritten, instead of every command failing."""
    @functools.wraps(load)
    def guarded(self, *args, **kwargs):
        try:
            return load(self, *args, **kwargs)
        except Exception as err:  # pickle, EOF and numba's own errors on a damaged file
            import warnings

            warnings.warn(f"a damaged kernel cache entry was ignored ({type(err).__name__}: {err}); the kernel "
                          f"compiles again and its entry is rewritten", RuntimeWarning, stacklevel=2)
            return {} if load.__name__ == "_load_index" else None
    return guarded


caching.IndexDataCacheFile._load_index = _cache_miss_on_damage(caching.IndexDataCacheFile._load_index)
caching.Cache.load_overload = _cache_miss_on_damage(caching.Cache.load_overload)

numba.config.CACHE_DIR, _warning = kernel_cache_folder(
    pathlib.Path(os.environ["NUMBA_CACHE_DIR"]) if os.environ.get("NUMBA_CACHE_DIR")
    else CACHE_BASE / "numba" / sources_hash())
if _warning:
    import warnings

    warnings.warn(_warning, RuntimeWarning, stacklevel=2)


def _decorator(**options):
    compile_ = numba.njit(cache=True, error_model="numpy", **options)

    def decorate(func):
        func._code_keyed = True  # cached through CodeLocator
        return compile_(func)

    return decorate


#: Decorator for scalar laws and kernels: compiled, cached on disk, IEEE semantics kept
#: (no fastmath) so results are bit-reproducible; numpy error model (no Python exceptions
#: raised on division by zero inside the hot loop).
jit = _decorator()

#: Same, for the batch driver that spreads pumps over threads.
jit_parallel = _decorator(parallel=True)
