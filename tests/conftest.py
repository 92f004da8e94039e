"""Test-suite set-up: the two tiers and an optional log of Numba compilations.

Tiers (markers registered in pyproject.toml): unmarked tests are the fast
tier that ``make test`` runs; ``@pytest.mark.full`` marks the long physics
runs that ``make test-full`` (and CI) adds.  ``@pytest.mark.interpreted``
runs a fast test in a child pytest with ``NUMBA_DISABLE_JIT=1``: the
solver's own source run by Python, for a short test whose option set no
other fast test compiles (a kernel set costs 70-150 s to compile here, the
child seconds); the full tier compiles every scene and those option sets.

``SPH_COMPILE_LOG=FILE`` appends one line per Numba compilation of a
top-level solver kernel (seconds, the function, a hash of its argument types,
which test paid for it), so
a slow test can be traced to the specialisation it compiles.
"""
import os
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import pytest

# One Numba thread per xdist worker: the workers fill the cores, and parallel kernels with more
# threads than cores wait on descheduled threads (the run loop then shrinks its chunks by wall time).
if "PYTEST_XDIST_WORKER" in os.environ:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")

_LOG = os.environ.get("SPH_COMPILE_LOG")


def interpreted_env():
    """The environment of a child that runs the solver with Numba's JIT off: its bytecode kept
    outside the tree, so each child does not compile its imports from source again."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1",
           "PYTHONPYCACHEPREFIX": str(Path(tempfile.gettempdir()) / "sph-les-pycache")}
    for name in ("PYTHONDONTWRITEBYTECODE", "PYTEST_XDIST_WORKER", "PYTEST_XDIST_TESTRUNUID"):
        env.pop(name, None)
    return env


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem):
    """An ``interpreted`` test, outside a child that already has the JIT off, runs in one."""
    if pyfuncitem.get_closest_marker("interpreted") is None or os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return None
    root = pyfuncitem.config.rootpath
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", pyfuncitem.nodeid],
                          env=interpreted_env(), cwd=root, capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        pytest.fail(f"with the JIT off:\n{proc.stdout[-4000:]}{proc.stderr[-2000:]}", pytrace=False)
    return True


def pytest_collection_modifyitems(items):
    """The built-in scenes' steps first (in the fast tier each is a child process interpreting
    the solver for 5-40 s, in the full tier each compiles a kernel set of its own), so xdist
    hands out the longest work first and the short tests fill the workers at the end."""
    items.sort(key=lambda item: "test_every_builtin_scene_steps" not in item.nodeid)


if _LOG:
    from numba.core import event

    class _CompileLog(event.Listener):
        """Times each ``numba:compile`` event; nested compilations count in their caller too."""

        def __init__(self):
            self.stack = []
            self.test = "collection"

        def on_start(self, e):
            disp = e.data.get("dispatcher")
            key = zlib.crc32(str(e.data.get("args")).encode())    # the specialisation
            self.stack.append((getattr(disp, "py_func", disp).__qualname__, key, time.perf_counter()))

        def on_end(self, e):
            name, key, t0 = self.stack.pop()
            if not self.stack:
                with open(_LOG, "a") as f:
                    f.write(f"{time.perf_counter() - t0:8.2f}\t{name}\t{key:08x}\t{self.test}\n")

    _listener = _CompileLog()
    event.register("numba:compile", _listener)

    @pytest.fixture(autouse=True)
    def _name_the_test(request):
        _listener.test = request.node.nodeid
        yield
