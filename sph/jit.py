"""The one place that holds the Numba compilation flags.

``cache=True`` so tests, CI and repeated runs load compiled kernels instead
of recompiling.  Numba checks a cached function against its own source file
only: a kernel cached before a change to a function it calls in *another*
file would keep the old callee.  So the cache lives in a folder named after
a hash of every source file of the package (``$SPH_NUMBA_CACHE``, default
``~/.cache/sph-les/numba``): any change to the solver starts a fresh cache.

``fastmath`` is restricted to the flags that keep NaN and inf semantics,
because the blow-up checks rely on ``np.isfinite``.

``SPH_SERIAL_KERNELS=1`` compiles the parallel kernels without Numba's
parallel transform (``prange`` is then ``range``), into a cache of their own:
the fast test tier runs one Numba thread per worker anyway, and a kernel set
compiles in about two thirds of the time (docs/findings/solver.md).  Runs and
the full tier keep ``parallel=True``.
"""
import hashlib
import os
from pathlib import Path

import numba


def _source_hash() -> str:
    digest = hashlib.sha1(numba.__version__.encode())
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


SERIAL = os.environ.get("SPH_SERIAL_KERNELS", "") == "1"

_root = Path(os.environ.get("SPH_NUMBA_CACHE", Path.home() / ".cache" / "sph-les" / "numba"))
numba.config.CACHE_DIR = str(_root / (_source_hash() + ("-serial" if SERIAL else "")))

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

jit = numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
jit_parallel = numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy", parallel=not SERIAL)
prange = numba.prange

# Cached kernels that call parallel kernels need Numba's thread pool to be
# up before they are loaded from the cache, or LLVM cannot resolve the
# scheduler's symbols ("Symbol not found: allocate_sched").
numba.get_num_threads()
