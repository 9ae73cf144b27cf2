"""The one linear interpolation shared by replay (streamed) and tuning (whole traces)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.evaluation import StreamingResampler, interpolate


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 300), chunk=st.integers(1, 50))
def test_streamed_and_whole_interpolation_agree_with_numpy(seed: int, n: int, chunk: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.1, 2.0, n))
    v = rng.normal(size=(2, n, 3))
    targets = np.sort(rng.uniform(t[0] - 1.0, t[-1] + 1.0, 101))
    inside = (targets >= t[0]) & (targets <= t[-1])
    expected = np.stack([np.stack([np.interp(targets, t, v[lane, :, c]) for c in range(3)], -1) for lane in range(2)])
    whole = interpolate(t, v, targets)
    assert np.allclose(whole[:, inside], expected[:, inside], rtol=0, atol=1e-12)
    streamed = StreamingResampler(targets, 2, 3)
    for a in range(0, n, chunk):
        streamed.feed(t[a:a + chunk], v[:, a:a + chunk])
    assert np.allclose(streamed.values[:, inside], expected[:, inside], rtol=0, atol=1e-12)
    assert np.isnan(streamed.values[:, ~inside]).all()  # never extrapolated
    flat = interpolate(t, v[:, :, 0], targets)  # (N, T) works too
    assert np.allclose(flat[:, inside], expected[:, inside, 0], atol=1e-12)
