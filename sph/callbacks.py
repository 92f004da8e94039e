"""What the run loop calls: output writers, statistics, progress, caps, samplers.

A callback is an object with any of these methods (``Callback`` has them
all, doing nothing); ``simulation.run_loop`` calls them:

``times(sim)``
    the times the loop must land on exactly for this callback (an array);
``at_time(sim, loop, t)``
    once the loop has landed on one of them;
``after_chunk(sim, loop)``
    after every chunk of steps (progress, caps); may call ``loop.stop``;
``failed(sim, loop)``
    when the run blew up (``loop.message`` says how);
``finish(sim, loop)``
    at the end, whatever the status ("finished", "blown_up",
    "interrupted", or one a callback stopped it with).

The loop calls them in the order they were given, so a writer of the run
record placed after the snapshot writer records the snapshot just written.
"""
from __future__ import annotations

import json
import sys
import time as wallclock
from decimal import ROUND_FLOOR, Decimal
from pathlib import Path

import numpy as np

from . import output


class Callback:
    def times(self, sim) -> np.ndarray:
        return np.zeros(0)

    def at_time(self, sim, loop, t: float) -> None:
        pass

    def after_chunk(self, sim, loop) -> None:
        pass

    def failed(self, sim, loop) -> None:
        pass

    def finish(self, sim, loop) -> None:
        pass


def lands_on(times, t: float) -> bool:
    """Whether t is one of ``times`` (to the round-off of summed time steps)."""
    return bool(np.any(np.abs(np.asarray(times, float) - t) <= 1e-12 * max(1.0, t)))


# the most times a schedule holds (sph.scene refuses a scene that asks for more)
MAX_TIMES = 10**7


def schedule(every: float, end: float, start: float = 0.0, first: int = 1) -> np.ndarray:
    """start + k every for k = first, first + 1, ... up to end, in decimal arithmetic on the numbers
    as written (their shortest repr), so that 6 x 0.05 is 0.3 and not 0.30000000000000004: a time
    a scene names (its end, a multiple of its interval) is then landed on as that very float, once.

    Computed as (S + k E) / 10^q with S, E the integers of start and every at q decimals: exact
    integers over an exact power of ten, so each quotient is the float nearest the decimal value;
    outside that range (2^53, 10^22) one Decimal per time.
    """
    s, e, stop = (Decimal(repr(float(v))) for v in (start, every, end))
    count = int(((stop - s) / e).to_integral_value(rounding=ROUND_FLOOR))
    if count - first + 1 > MAX_TIMES:
        raise ValueError(f"{count - first + 1:.3g} times from {start!r} to {end!r} every {every!r}; "
                         f"at most {MAX_TIMES:.0e}")
    k = np.arange(first, count + 1)
    q = max(0, -min(s.as_tuple().exponent, e.as_tuple().exponent))
    S, E = int(s.scaleb(q)), int(e.scaleb(q))
    if q <= 22 and abs(S) + abs(E) * max(count, 0) < 2**53:
        return (S + k * E) / 10.0**q
    return np.array([float(s + int(j) * e) for j in k], float)


def output_times(end: float, every: float) -> np.ndarray:
    """every, 2 every, ... up to end, and end itself (once: see ``schedule``)."""
    times = schedule(every, end)
    if times.size == 0 or times[-1] < end:
        times = np.append(times, float(end))
    return times


def _finite(fields):
    return {k: np.nan_to_num(v) if v.dtype.kind == "f" else v for k, v in fields.items()}


class SnapshotWriter(Callback):
    """``DIR/snapshots/snap_NNNNNN.nc`` at every output time; an "interrupt" one when stopped early;
    the bad state in ``failed_state.nc`` on a blow-up."""

    def __init__(self, out_dir: Path, times: np.ndarray, written: int = 0):
        self.out_dir = Path(out_dir)
        self.all_times = np.asarray(times, float)
        self.index = written             # snapshots 1..written exist already

    def write(self, sim, index: int, kind: str) -> None:
        # snapshots/ exists (simulation.run made it): one removed under a running solver is an error
        output.write_snapshot(output.snapshot_path(self.out_dir, index), sim.fields(), sim.attrs(kind),
                              make_folder=False)

    def times(self, sim):
        return self.all_times[self.index:]

    def at_time(self, sim, loop, t):
        self.write(sim, self.index + 1, "scheduled")
        self.index += 1                  # counted once it is on disk

    def failed(self, sim, loop):
        output.write_snapshot(self.out_dir / "failed_state.nc", _finite(sim.fields()), sim.attrs("failed"),
                              make_folder=False)

    def finish(self, sim, loop):
        if loop.status == "interrupted":
            self.write(sim, self.index + 1, "interrupt")


class RunRecord(Callback):
    """``DIR/run.json``: written at the start, at every output time (a watcher sees progress) and at the end."""

    def __init__(self, path: Path, record: dict, previous: dict, times: np.ndarray):
        self.path = Path(path)
        self.record = record
        self.previous = previous
        self.all_times = np.asarray(times, float)

    def save(self, sim, loop) -> dict:
        wall = loop.wall_time()
        steps = sim.step - loop.first_step
        self.record.update(
            status=loop.status, message=loop.message,
            particles=sim.n, steps=sim.step, time=sim.t, dt_first=sim.dt_ref,
            wall_time_s=self.previous["wall_time_s"] + wall,
            pair_interactions=self.previous["pair_interactions"] + loop.pairs,
            pair_interactions_per_second=(loop.pairs / wall) if wall > 0 else 0.0,
            particle_steps_per_second=(loop.particle_steps / wall) if wall > 0 else 0.0,
            steps_per_second=(steps / wall) if wall > 0 else 0.0,
            mass_balance=sim.mass_balance(),
        )
        output.write_json_atomic(self.path, json.dumps(self.record, indent=2, default=float))
        return self.record

    def times(self, sim):
        return self.all_times[self.all_times > sim.t * (1 + 1e-12)]

    def at_time(self, sim, loop, t):
        self.save(sim, loop)

    def finish(self, sim, loop):
        self.save(sim, loop)


class Statistics(Callback):
    """The scene's in-run grid statistics: sampled at their times, written with every snapshot."""

    def __init__(self, stats, out_dir: Path, t_end: float, write_times: np.ndarray):
        self.stats = stats
        self.out_dir = Path(out_dir)
        self.samples = stats.sample_times(float(t_end))
        self.write_times = np.asarray(write_times, float)

    def times(self, sim):
        t = sim.t * (1 + 1e-12) + 1e-300
        return np.union1d(self.samples[self.samples > t], self.write_times[self.write_times > t])

    def at_time(self, sim, loop, t):
        if lands_on(self.samples, t):
            self.stats.sample(sim, t)
        if lands_on(self.write_times, t):
            self.stats.write(self.out_dir)

    def finish(self, sim, loop):
        if loop.status == "interrupted":
            self.stats.write(self.out_dir)


class Progress(Callback):
    """A tqdm bar on the terminal: simulated time and steps per second."""

    def __init__(self, name: str, t_end: float, enabled: bool | None = None):
        self.name, self.t_end = name, float(t_end)
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.bar = None

    def after_chunk(self, sim, loop):
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=self.t_end, initial=loop.first_time, unit="s(sim)", desc=self.name,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s "
                                       "[{elapsed}<{remaining}{postfix}]")
        self.bar.update(sim.t - self.bar.n)
        self.bar.set_postfix_str(f"{(sim.step - loop.first_step) / max(loop.wall_time(), 1e-9):.0f} steps/s")

    def finish(self, sim, loop):
        if self.bar is not None:
            self.bar.close()


class WallTimeCap(Callback):
    """Stop with status "too_slow" once ``seconds`` of wall time are spent before the end."""

    def __init__(self, seconds: float):
        self.seconds = float(seconds)

    def after_chunk(self, sim, loop):
        if loop.wall_time() > self.seconds and sim.t < loop.t_end * (1 - 1e-12):
            loop.stop("too_slow", f"stopped after {self.seconds:g} s of wall time at t = {sim.t:.4g} s, "
                                  f"step {sim.step}: mean dt {sim.t / max(sim.step, 1):.3g} s against "
                                  f"dt_first {sim.dt_ref:.3g} s")


class Sampler(Callback):
    """Call ``function(sim, t)`` at each of ``times`` (the validation code's probes)."""

    def __init__(self, times, function):
        self.all_times = np.asarray(times, float)
        self.function = function

    def times(self, sim):
        return self.all_times[self.all_times > sim.t * (1 + 1e-12)]

    def at_time(self, sim, loop, t):
        self.function(sim, t)


class Loop:
    """The state of one run_loop call, which callbacks read and may stop."""

    def __init__(self, sim, t_end: float):
        self.t_end = float(t_end)
        self.status = "running"
        self.message = ""
        self.first_step = sim.step
        self.first_time = sim.t
        self.pairs = 0
        self.particle_steps = 0
        self.started = wallclock.perf_counter()

    def wall_time(self) -> float:
        return wallclock.perf_counter() - self.started

    def stop(self, status: str, message: str) -> None:
        if self.status == "running":
            self.status, self.message = status, message
