"""Streaming grid statistics equal the batch result."""
import numpy as np
import pytest

from sph.statistics import StreamingStatistics


def samples(n=50, shape=(6, 4), seed=3):
    rng = np.random.default_rng(seed)
    u = 1.0 + rng.normal(size=(n,) + shape)
    v = 0.3 * u + rng.normal(size=(n,) + shape) * 0.5
    return u, v


def test_streaming_mean_variance_covariance_equal_batch():
    u, v = samples()
    st = StreamingStatistics(["u", "v"], u.shape[1:], pairs=[("u", "v")])
    for i in range(len(u)):
        st.update({"u": u[i], "v": v[i]}, time=0.1 * i)
    r = st.results()
    np.testing.assert_allclose(r["u_mean"], u.mean(0), rtol=1e-12)
    np.testing.assert_allclose(r["u_rms"], u.std(0), rtol=1e-12)
    np.testing.assert_allclose(r["v_rms"], v.std(0), rtol=1e-12)
    np.testing.assert_allclose(r["uv_mean"], ((u - u.mean(0)) * (v - v.mean(0))).mean(0), rtol=1e-10)


def test_merge_and_resume_equal_one_pass():
    u, v = samples(40)
    a = StreamingStatistics(["u", "v"], u.shape[1:], pairs=[("u", "v")])
    b = StreamingStatistics(["u", "v"], u.shape[1:], pairs=[("u", "v")])
    for i in range(15):
        a.update({"u": u[i], "v": v[i]})
    for i in range(15, 40):
        b.update({"u": u[i], "v": v[i]})
    a = StreamingStatistics.from_state(a.state())  # a resumed run
    a.merge(b)
    r = a.results()
    np.testing.assert_allclose(r["u_mean"], u.mean(0), rtol=1e-12)
    np.testing.assert_allclose(r["u_rms"], u.std(0), rtol=1e-10)
    np.testing.assert_allclose(r["uv_mean"], ((u - u.mean(0)) * (v - v.mean(0))).mean(0), rtol=1e-10, atol=1e-14)


def test_sampling_schedule_skips_spin_up_and_respects_interval():
    st = StreamingStatistics(["u"], (2,), start_time=1.0, interval=0.5)
    taken = [t for t in np.arange(0.0, 3.01, 0.1) if st.maybe_update(t, lambda: {"u": np.ones(2)})]
    assert taken == pytest.approx([1.0, 1.5, 2.0, 2.5, 3.0])


def test_nan_points_are_left_out_of_their_count():
    st = StreamingStatistics(["u"], (2,))
    st.update({"u": np.array([1.0, np.nan])})
    st.update({"u": np.array([3.0, 5.0])})
    r = st.results()
    assert r["u_mean"].tolist() == [2.0, 5.0]
    assert r["u_rms"].tolist() == [1.0, 0.0]
