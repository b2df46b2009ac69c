"""Step-response metrics: rise time, overshoot, settling time.

Definitions (python-control's ``step_info`` conventions, applied to the
*change* of the signal after the step):

* the response is ``dy(t) = y(t_step + t) - y0`` for ``t >= 0`` with ``y0``
  the value just before the step, and the final value ``dy_inf`` is the step
  amplitude of the reference (``yfinal``) unless given otherwise;
* **rise time** (10-90 %): time of the first sample with ``dy >= 0.9 dy_inf``
  minus that of the first sample with ``dy >= 0.1 dy_inf`` (signs flipped for
  negative steps), no interpolation between samples -- as ``step_info``;
* **overshoot** %: ``100 (max(dy) - dy_inf) / dy_inf``, 0 if never exceeded;
* **settling time** (2 %): time from the step to the first sample after the
  last one outside ``|dy / dy_inf - 1| >= 0.02``.

Difference from ``control.step_info``: ``step_info`` measures times from the
first sample and takes the last sample as the final value when given data;
here times are measured from ``t_step``, the initial value is subtracted and
the final value defaults to the reference amplitude (the ideal steady state
of a loop with integral action), so a slowly creeping tail does not bias the
numbers.  Passing ``yfinal`` reproduces ``step_info(..., yfinal=...)`` on the
shifted data exactly (tested).

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 5, 50001)
>>> m = step_metrics(t, 1 - np.exp(-t), amplitude=1.0)
>>> round(m.rise_time_s, 3), round(float(np.log(9)), 3)      # first order: tau ln 9
(2.197, 2.197)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..io.errors import InputError

__all__ = ["StepMetrics", "step_metrics"]


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of one step response (seconds, percent).

    ``nan`` marks a quantity that the record does not reach (e.g. the
    response never settles inside the window).
    """

    rise_time_s: float
    overshoot_pct: float
    settling_time_s: float
    peak: float
    peak_time_s: float
    final_value: float
    amplitude: float

    def to_dict(self) -> dict:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else float(v))
                for k, v in asdict(self).items()}


def step_metrics(t, y, *, t_step: float | None = None, amplitude: float | None = None,
                 y0: float | None = None, settling_threshold: float = 0.02,
                 rise_limits: tuple[float, float] = (0.1, 0.9), interpolate: bool = False) -> StepMetrics:
    """Rise time, overshoot and settling time of a step in ``y``.

    Parameters
    ----------
    t, y : array_like
        Sample times (s, increasing) and the response.
    t_step : float, optional
        Time of the step (default ``t[0]``).
    amplitude : float, optional
        Size of the reference step (final value of ``y - y0``); default the
        last sample minus ``y0`` (python-control's default for data).
    y0 : float, optional
        Value before the step; default the last sample before ``t_step``
        (or ``y[0]``).
    settling_threshold : float
        Relative band for the settling time (0.02 = 2 %).
    rise_limits : (float, float)
        Fractions of the final value bracketing the rise time.
    interpolate : bool
        Locate the 10 % / 90 % crossings by linear interpolation between
        samples instead of taking the first sample past them (a rise time
        that varies continuously with model parameters, for fitting).

    Returns
    -------
    StepMetrics
    """
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape or t.size < 2:
        raise InputError("t and y must be equal-length arrays of >= 2 samples", field="t, y",
                         value=(t.size, y.size))
    if not np.all(np.isfinite(y)):
        raise InputError("response contains NaN or inf (unstable or diverged simulation)",
                         field="y")
    t_step = float(t[0]) if t_step is None else float(t_step)
    after = t >= t_step - 1e-12
    if not np.any(after):
        raise InputError("no samples after the step", field="t_step", value=t_step)
    k0 = int(np.argmax(after))
    if y0 is None:
        y0 = float(y[k0 - 1]) if k0 > 0 else float(y[0])
    tt = t[k0:] - t_step
    dy = y[k0:] - y0
    a = float(dy[-1]) if amplitude is None else float(amplitude)
    if a == 0.0 or not math.isfinite(a):
        raise InputError("step amplitude must be non-zero and finite", field="amplitude", value=a)
    s = math.copysign(1.0, a)
    nan = float("nan")
    lo = np.nonzero(s * (dy - rise_limits[0] * a) >= 0)[0]
    hi = np.nonzero(s * (dy - rise_limits[1] * a) >= 0)[0]
    if lo.size and hi.size:
        if interpolate:
            rise = _crossing(tt, s * dy, rise_limits[1] * abs(a), hi[0]) - \
                _crossing(tt, s * dy, rise_limits[0] * abs(a), lo[0])
        else:
            rise = float(tt[hi[0]] - tt[lo[0]])
    else:
        rise = nan
    outside = np.nonzero(np.abs(dy / a - 1.0) >= settling_threshold)[0]
    settled = 0 if outside.size == 0 else int(outside[-1]) + 1
    settling = float(tt[settled]) if settled < tt.size else nan
    peak_dy = float((s * dy).max())
    over = max(0.0, 100.0 * (peak_dy - abs(a)) / abs(a))
    ip = int(np.argmax(s * dy))
    return StepMetrics(rise_time_s=rise, overshoot_pct=over, settling_time_s=settling,
                       peak=float(y0 + s * peak_dy), peak_time_s=float(tt[ip]),
                       final_value=float(y0 + a), amplitude=a)


def _crossing(t, y, level, k):
    """Time where ``y`` crosses ``level`` between samples ``k - 1`` and ``k`` (linear interpolation)."""
    if k == 0 or y[k] == y[k - 1]:
        return float(t[k])
    return float(t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]))
