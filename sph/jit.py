"""The one place that holds the Numba compilation flags.

``cache=True`` so tests, CI and repeated runs load compiled kernels from
``__pycache__`` instead of recompiling.  ``fastmath`` is restricted to the
flags that keep NaN and inf semantics, because the blow-up checks rely on
``np.isfinite``.
"""
import numba

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

jit = numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
jit_parallel = numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy", parallel=True)
prange = numba.prange
