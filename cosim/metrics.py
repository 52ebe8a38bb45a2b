"""Performance metrics of the study (Eq. 54-55 and the paper's Table 3; docs/PAPER_READING.md, R15).

All functions take uniformly or non-uniformly sampled numpy arrays (time in s).
"""

import numpy as np


def _trapezoid(y, t):
    y = np.asarray(y, dtype=float)
    t = np.asarray(t, dtype=float)
    if len(t) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def iae(t, e):
    """Integral of |e| dt (trapezoid), Eq. 54."""
    return _trapezoid(np.abs(np.asarray(e, dtype=float)), t)


def isv(t, tau):
    """Integral of tau^2 dt (trapezoid), Eq. 55."""
    tau = np.asarray(tau, dtype=float)
    return _trapezoid(tau * tau, t)


def adjustment_time(t, e, band=0.001):
    """Last time |e| leaves the band |e| <= band, linearly interpolated between samples: the paper's
    "adjustment time", which it does not define (docs/PAPER_READING.md, R15).

    0 if |e| is inside the band from the start and never leaves it. If |e| is
    outside the band at the last sample, the last sample time is returned.
    """
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(e, dtype=float))
    outside = np.nonzero(a > band)[0]
    if len(outside) == 0:
        return 0.0
    i = int(outside[-1])
    if i == len(a) - 1:
        return float(t[i])
    # crossing between sample i (outside) and i + 1 (inside)
    a0, a1 = a[i], a[i + 1]
    frac = (a0 - band) / (a0 - a1)
    return float(t[i] + frac * (t[i + 1] - t[i]))


def peak(tau):
    """max |tau|."""
    return float(np.max(np.abs(np.asarray(tau, dtype=float))))


def chattering(t, tau, cutoff=20.0, notch=(95.0, 105.0)):
    """RMS of the torque content above ``cutoff`` Hz, excluding the ``notch`` band
    (the 100 Hz line of the disturbance, which a good controller must reject).

    ``t`` must be uniformly sampled. Computed from the one-sided FFT amplitude
    (Parseval), after removing the mean.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(tau, dtype=float)
    n = len(x)
    if n < 4:
        return 0.0
    dt = (t[-1] - t[0]) / (n - 1)
    spec = np.fft.rfft(x - x.mean())
    freq = np.fft.rfftfreq(n, dt)
    power = np.abs(spec) ** 2 / (n * n)
    # one-sided: double every bin but DC and (for even n) Nyquist
    power[1:] *= 2.0
    if n % 2 == 0:
        power[-1] /= 2.0
    keep = (freq > cutoff) & ~((freq >= notch[0]) & (freq <= notch[1]))
    return float(np.sqrt(np.sum(power[keep])))


def joint_metrics(data, joint):
    """Dict of the metrics of one joint from a ``cosim.direct.simulate`` result."""
    t = data["time"]
    e = data[f"q{joint}"] - data[f"qd{joint}"]
    tau = data[f"tau{joint}"]
    return {
        "iae": iae(t, e),
        "isv": isv(t, tau),
        "adjustment_time": adjustment_time(t, e),
        "peak_torque": peak(tau),
        "chattering": chattering(t, tau),
    }
