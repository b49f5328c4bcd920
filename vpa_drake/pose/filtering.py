"""Temporal clean-up of per-frame pose estimates: short-gap interpolation and One-Euro smoothing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OneEuroConfig:
    """One-Euro filter (Casiez et al. 2012): a low-pass whose cut-off rises with speed.

    Attributes:
        min_cutoff_hz: Cut-off at rest; lower removes more jitter when still.
        beta: Cut-off increase per unit of speed (units/s); higher lags less on fast moves.
        derivative_cutoff_hz: Cut-off of the speed estimate.
    """

    min_cutoff_hz: float = 1.5
    beta: float = 0.3
    derivative_cutoff_hz: float = 1.0


def _alpha(cutoff_hz: np.ndarray | float, dt: float) -> np.ndarray:
    tau = 1.0 / (2.0 * np.pi * np.asarray(cutoff_hz))
    return 1.0 / (1.0 + tau / dt)


def one_euro(signal: np.ndarray, fps: float, config: OneEuroConfig = OneEuroConfig()) -> np.ndarray:
    """Filter `signal` (T, ...) along time, each element independently. Shape is kept."""
    x = np.asarray(signal, dtype=np.float64)
    if x.shape[0] < 2:
        return x.astype(signal.dtype)
    dt = 1.0 / fps
    out = np.empty_like(x)
    out[0] = x[0]
    d_prev = np.zeros_like(x[0])
    a_d = _alpha(config.derivative_cutoff_hz, dt)
    for t in range(1, x.shape[0]):
        d = (x[t] - out[t - 1]) / dt
        d_prev = a_d * d + (1 - a_d) * d_prev
        a = _alpha(config.min_cutoff_hz + config.beta * np.abs(d_prev), dt)
        out[t] = a * x[t] + (1 - a) * out[t - 1]
    return out.astype(signal.dtype)


def fill_gaps(values: np.ndarray, valid: np.ndarray, max_gap: int) -> tuple[np.ndarray, np.ndarray]:
    """Fill frames where `valid` (T,) is False: linear interpolation across gaps of at most `max_gap`
    frames, nearest valid frame elsewhere (long gaps, the start and the end).

    Returns the filled copy of `values` (T, ...) and a (T,) mask of frames that were interpolated
    (True) rather than held. Needs at least one valid frame.
    """
    valid = np.asarray(valid, dtype=bool)
    good = np.flatnonzero(valid)
    out = np.array(values, copy=True)
    interpolated = np.zeros(len(valid), dtype=bool)
    flat = out.reshape(len(valid), -1)
    for t in np.flatnonzero(~valid):
        after = np.searchsorted(good, t)
        lo = good[after - 1] if after > 0 else None
        hi = good[after] if after < len(good) else None
        if lo is not None and hi is not None and hi - lo - 1 <= max_gap:
            w = (t - lo) / (hi - lo)
            flat[t] = (1 - w) * flat[lo] + w * flat[hi]
            interpolated[t] = True
        else:
            nearest = lo if hi is None or (lo is not None and t - lo <= hi - t) else hi
            flat[t] = flat[nearest]
    return out, interpolated
