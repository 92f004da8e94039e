"""Test-suite set-up: the two tiers and an optional log of Numba compilations.

Tiers (markers registered in pyproject.toml): unmarked tests are the fast
tier that ``make test`` runs; ``@pytest.mark.full`` marks the long physics
runs that ``make test-full`` (and CI) adds.

``SPH_COMPILE_LOG=FILE`` appends one line per Numba compilation of a
top-level solver kernel (which test paid for it, the function, seconds), so
a slow test can be traced to the specialisation it compiles.
"""
import os
import time

import pytest

_LOG = os.environ.get("SPH_COMPILE_LOG")

if _LOG:
    from numba.core import event

    class _CompileLog(event.Listener):
        """Times each ``numba:compile`` event; nested compilations count in their caller too."""

        def __init__(self):
            self.stack = []
            self.test = "collection"

        def on_start(self, e):
            disp = e.data.get("dispatcher")
            self.stack.append((getattr(disp, "py_func", disp).__qualname__, time.perf_counter()))

        def on_end(self, e):
            name, t0 = self.stack.pop()
            if not self.stack:
                with open(_LOG, "a") as f:
                    f.write(f"{time.perf_counter() - t0:8.2f}\t{name}\t{self.test}\n")

    _listener = _CompileLog()
    event.register("numba:compile", _listener)

    @pytest.fixture(autouse=True)
    def _name_the_test(request):
        _listener.test = request.node.nodeid
        yield
