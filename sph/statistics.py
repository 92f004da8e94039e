"""Streaming statistics on the grid: time means, RMS and covariances.

A long LES run should not keep every snapshot to average it afterwards, so
the solver's run loop (or the workflow, from snapshots) feeds the gridded
fields of each sample time to :class:`StreamingStatistics`, which keeps only
running sums by Welford's update (numerically stable; Welford 1962,
Technometrics 4, 419)::

    n     <- n + 1
    delta  = a - mean_a
    mean_a <- mean_a + delta / n
    C_ab  <- C_ab + delta * (b - mean_b)     (b's mean already updated)

so that var(a) = C_aa / n and cov(a, b) = C_ab / n (population moments, the
usual convention of turbulence statistics).  Two accumulators combine
exactly (Chan, Golub & LeVeque 1979) with :meth:`merge`, which is what a
resumed run needs.

Output names follow the OpenFOAM reader: ``u_mean``, ``u_rms`` (= sqrt var),
and ``uv_mean`` = <u'v'>, the mean product of the fluctuations (the
Reynolds shear stress over -rho).  Grid points where a field is NaN at a
sample (no particle in reach) are left out of that point's count.

Sampling: samples are taken from ``start_time`` on, no closer than
``interval`` (s) apart; ask :meth:`due` before interpolating.

Imports only numpy.
"""
from __future__ import annotations

import numpy as np


class StreamingStatistics:
    """Running mean / variance / covariance of gridded fields.

    Parameters
    ----------
    names : fields to average, e.g. ("u", "v", "w", "p").
    shape : shape of one gridded field.
    pairs : covariances to keep, e.g. (("u", "v"),); the variance of every
        name is always kept.
    start_time : first time (s) that may be sampled (spin-up is skipped).
    interval : least time (s) between two samples.
    """

    def __init__(self, names, shape, pairs=(), start_time=0.0, interval=0.0):
        self.names = tuple(names)
        unknown = {n for pair in pairs for n in pair} - set(self.names)
        if unknown:
            raise ValueError(f"covariance pairs name unknown fields {sorted(unknown)}; known: {self.names}")
        self.pairs = tuple(tuple(p) for p in pairs)
        self.shape = tuple(shape)
        self.start_time = float(start_time)
        self.interval = float(interval)
        self.last_time = -np.inf
        self.samples = 0
        self.times: list[float] = []
        self.count = {n: np.zeros(self.shape, dtype=np.int64) for n in self.names}
        self.mean = {n: np.zeros(self.shape) for n in self.names}
        self.comoment = {(n, n): np.zeros(self.shape) for n in self.names}
        for a, b in self.pairs:
            self.comoment[(a, b)] = np.zeros(self.shape)

    # ------------------------------------------------------------- sampling
    def due(self, time: float) -> bool:
        """True when a sample at ``time`` should be taken."""
        return time >= self.start_time - 1e-12 and time - self.last_time >= self.interval - 1e-12

    def update(self, fields: dict, time: float | None = None) -> None:
        """Add one sample: ``fields[name]`` arrays of ``shape``."""
        missing = set(self.names) - set(fields)
        if missing:
            raise KeyError(f"sample lacks fields {sorted(missing)}")
        # a pair's points count only where both fields are valid
        valid = {n: np.isfinite(np.asarray(fields[n], dtype=float)) for n in self.names}
        values = {n: np.where(valid[n], np.asarray(fields[n], dtype=float), 0.0) for n in self.names}
        old_mean = {n: self.mean[n].copy() for n in self.names}
        for n in self.names:
            ok = valid[n]
            self.count[n] += ok
            c = np.maximum(self.count[n], 1)
            self.mean[n] += np.where(ok, (values[n] - old_mean[n]) / c, 0.0)
        for (a, b), acc in self.comoment.items():
            ok = valid[a] & valid[b]
            acc += np.where(ok, (values[a] - old_mean[a]) * (values[b] - self.mean[b]), 0.0)
        self.samples += 1
        if time is not None:
            self.last_time = float(time)
            self.times.append(float(time))

    def maybe_update(self, time: float, fields_at) -> bool:
        """Sample if due; ``fields_at()`` is only called (interpolation paid) then."""
        if not self.due(time):
            return False
        self.update(fields_at(), time)
        return True

    # ------------------------------------------------------------- results
    def variance(self, name: str) -> np.ndarray:
        n = self.count[name]
        return np.where(n > 0, self.comoment[(name, name)] / np.maximum(n, 1), np.nan)

    def covariance(self, a: str, b: str) -> np.ndarray:
        key = (a, b) if (a, b) in self.comoment else (b, a)
        n = np.minimum(self.count[a], self.count[b])
        return np.where(n > 0, self.comoment[key] / np.maximum(n, 1), np.nan)

    def results(self) -> dict[str, np.ndarray]:
        """``{name}_mean``, ``{name}_rms`` and ``{a}{b}_mean`` (= <a'b'>) arrays."""
        out = {}
        for n in self.names:
            out[f"{n}_mean"] = np.where(self.count[n] > 0, self.mean[n], np.nan)
            out[f"{n}_rms"] = np.sqrt(self.variance(n))
        for a, b in self.pairs:
            out[f"{a}{b}_mean"] = self.covariance(a, b)
        return out

    # ------------------------------------------------------------- combine / resume
    def merge(self, other: "StreamingStatistics") -> None:
        """Combine another accumulator of the same fields into this one (exact)."""
        if other.names != self.names or other.shape != self.shape or set(other.comoment) != set(self.comoment):
            raise ValueError("can only merge statistics of the same fields, pairs and shape")
        na = {n: self.count[n].astype(float) for n in self.names}
        nb = {n: other.count[n].astype(float) for n in self.names}
        delta = {n: other.mean[n] - self.mean[n] for n in self.names}
        for (a, b), acc in self.comoment.items():
            nab_a = np.minimum(na[a], na[b])
            nab_b = np.minimum(nb[a], nb[b])
            tot = np.maximum(nab_a + nab_b, 1.0)
            acc += other.comoment[(a, b)] + delta[a] * delta[b] * nab_a * nab_b / tot
        for n in self.names:
            tot = np.maximum(na[n] + nb[n], 1.0)
            self.mean[n] += delta[n] * nb[n] / tot
            self.count[n] += other.count[n]
        self.samples += other.samples
        self.times = sorted(self.times + other.times)
        self.last_time = max(self.last_time, other.last_time)

    def state(self) -> dict[str, np.ndarray]:
        """Plain arrays (e.g. for ``np.savez``) from which :meth:`from_state` rebuilds."""
        st = {
            "names": np.array(self.names),
            "pairs": np.array(self.pairs, dtype=str).reshape(-1, 2),
            "settings": np.array([self.start_time, self.interval, self.last_time, self.samples]),
            "times": np.array(self.times),
        }
        for n in self.names:
            st[f"count:{n}"] = self.count[n]
            st[f"mean:{n}"] = self.mean[n]
        for (a, b), acc in self.comoment.items():
            st[f"comoment:{a}:{b}"] = acc
        return st

    @classmethod
    def from_state(cls, st) -> "StreamingStatistics":
        names = [str(n) for n in st["names"]]
        pairs = [tuple(str(x) for x in p) for p in st["pairs"]]
        start, interval, last, samples = (float(x) for x in st["settings"])
        obj = cls(names, st[f"mean:{names[0]}"].shape, pairs, start, interval)
        obj.last_time, obj.samples = last, int(samples)
        obj.times = [float(t) for t in st["times"]]
        for n in names:
            obj.count[n] = np.array(st[f"count:{n}"], dtype=np.int64)
            obj.mean[n] = np.array(st[f"mean:{n}"], dtype=float)
        for key in obj.comoment:
            obj.comoment[key] = np.array(st[f"comoment:{key[0]}:{key[1]}"], dtype=float)
        return obj
