"""Numba presets in one place, and the on-disk cache location.

Import this module (never ``numba`` directly) from kernel modules. On first
import it decides where Numba caches compiled kernels, *before* Numba itself is
imported, because Numba reads ``NUMBA_CACHE_DIR`` once:

* a ``NUMBA_CACHE_DIR`` set by the user is respected;
* otherwise the cache lives in the user cache directory, in a folder keyed by
  fractscape's version and a hash of the kernel sources. Numba's own cache
  notices edits of the decorated function's file only, not of helpers it calls
  from other files, so any kernel edit must move to a fresh folder;
* if nothing is writable, kernels compile without caching and a one-line notice
  goes to stderr (Numba would otherwise raise at import).
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path

from ._version import __version__

_PACKAGE = Path(__file__).resolve().parent
_KERNEL_SOURCES = ("kernels", "_rng.py", "_jit.py", "_version.py")


def kernel_source_hash() -> str:
    """sha256 (first 16 hex digits) over every file that kernels are compiled from."""
    digest = hashlib.sha256()
    for name in _KERNEL_SOURCES:
        path = _PACKAGE / name
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in files:
            if file.exists():
                digest.update(file.relative_to(_PACKAGE).as_posix().encode())
                digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".probe-"):
            pass
        return True
    except OSError:
        return False


def cache_key() -> str:
    """Folder name for this version and these kernel sources."""
    return f"numba-{__version__}-{kernel_source_hash()}"


def default_cache_bases() -> list[Path]:
    """Where the cache may live, in order of preference."""
    from platformdirs import user_cache_dir

    return [Path(user_cache_dir("fractscape")), Path(tempfile.gettempdir()) / "fractscape-cache"]


def choose_cache_dir(bases) -> Path | None:
    """The first ``base / cache_key()`` that can be created and written, else None."""
    key = cache_key()
    for base in bases:
        directory = Path(base) / key
        if _writable(directory):
            return directory
    return None


def configure_cache() -> tuple[str | None, str]:
    """Set ``NUMBA_CACHE_DIR`` unless the user did; return ``(directory or None, origin)``."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return user, "NUMBA_CACHE_DIR"
    directory = choose_cache_dir(default_cache_bases())
    if directory is None:
        return None, "none writable"
    os.environ["NUMBA_CACHE_DIR"] = str(directory)
    return str(directory), "fractscape default"


_NUMBA_ALREADY_IMPORTED = "numba" in sys.modules
CACHE_DIR, CACHE_ORIGIN = configure_cache()
CACHE = CACHE_DIR is not None
if not CACHE:
    sys.stderr.write("fractscape: no writable cache directory; kernels compile on every run "
                     "(set NUMBA_CACHE_DIR to a writable folder to cache them)\n")

import numba  # noqa: E402  (must follow the cache configuration above)

__all__ = ["kernel_source_hash", "cache_key", "default_cache_bases", "choose_cache_dir", "configure_cache",
           "CACHE", "kernel", "helper", "max_threads", "set_threads", "get_threads", "kernel_cache_stats",
           "threading_layer"]

if _NUMBA_ALREADY_IMPORTED and CACHE_DIR and CACHE_ORIGIN != "NUMBA_CACHE_DIR":
    # Numba read its environment before we set it; its cache locator reads this at compile time.
    numba.config.CACHE_DIR = CACHE_DIR


def kernel(*, parallel: bool = False):
    """Decorator for a kernel: ``njit`` with caching and no fastmath.

    fastmath is never used: it changes escape counts and breaks ``isnan``, and
    kernel results are compared and hashed.
    """
    return numba.njit(cache=CACHE, parallel=parallel, fastmath=False, error_model="numpy")


def helper():
    """Decorator for a small function called from kernels (and from tests)."""
    return numba.njit(cache=CACHE, fastmath=False)


def max_threads() -> int:
    """Most threads Numba can use in this process (fixed by NUMBA_NUM_THREADS at import)."""
    return int(numba.config.NUMBA_NUM_THREADS)


def set_threads(n: int | None) -> int:
    """Use ``n`` threads for parallel kernels (None: all). Returns the number in use."""
    limit = max_threads()
    if n is None:
        n = limit
    if not 1 <= n <= limit:
        from .errors import UsageError

        raise UsageError(f"--threads must be between 1 and {limit} on this machine "
                         f"(NUMBA_NUM_THREADS), got {n}")
    numba.set_num_threads(n)
    return n


def get_threads() -> int:
    return int(numba.get_num_threads())


def kernel_cache_stats() -> dict:
    """How many kernel compilations this process loaded from the cache and how many it compiled.

    Counts the dispatchers of the imported ``fractscape.kernels`` modules (helpers are
    compiled into the kernels that call them and cached with them).
    """
    from numba.core.registry import CPUDispatcher

    loaded = compiled = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("fractscape.kernels.") or module is None:
            continue
        for obj in vars(module).values():
            if isinstance(obj, CPUDispatcher):
                loaded += sum(obj.stats.cache_hits.values())
                compiled += sum(obj.stats.cache_misses.values())
    return {"loaded_from_cache": loaded, "compiled": compiled}


def threading_layer() -> str:
    try:
        return str(numba.threading_layer())
    except ValueError:  # no parallel kernel has run yet
        return "not yet chosen"
