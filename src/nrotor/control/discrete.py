"""Discrete SISO transfer functions in z^-1, run as difference equations.

Seed 000 Table 2 prints every controller block as a ratio of polynomials in
``z^-1`` with sample time ``1/487 s``:

* proportional gain ``P``;
* integral block ``I(z) = (1 - a z^-1) / (1 - z^-1)``;
* derivative block ``D(z) = (b0 - b1 z^-1) / (1 - c z^-1)``.

:class:`DiscreteTF` holds ``num = [n0, n1, ...]`` and ``den = [1, d1, ...]``
(coefficients of ``z^0, z^-1, ...``) and runs the difference equation

    ``y[k] = n0 x[k] + n1 x[k-1] + ... - d1 y[k-1] - d2 y[k-2] - ...``

in transposed direct form II (the form of ``scipy.signal.lfilter``), keeping
its state between calls, so a controller block does exactly what Table 2
prints.  :meth:`DiscreteTF.to_control` gives the same system as a
``control.TransferFunction`` (positive powers of ``z``) for analysis.

The jitted simulation uses the first-order kernel :func:`fo_step` on packed
coefficient arrays ``(n0, n1, d1)``; every Table 2 block is first order.

Examples
--------
>>> d = derivative_block(10.0, 9.72, 0.72)          # Table 2, roll velocity D
>>> [round(d.step(1.0), 4) for _ in range(3)]       # unit step, first samples
[10.0, 7.48, 5.6656]
>>> round(d.dc_gain(), 12)
1.0
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from ..io.errors import InputError

__all__ = ["SAMPLE_RATE_HZ", "DiscreteTF", "gain_block", "integral_block", "derivative_block",
           "fo_step", "refresh_numba_cache"]

#: Seed 000 §5: every controller runs at 487 Hz.
SAMPLE_RATE_HZ = 487.0


@dataclass
class DiscreteTF:
    """A causal SISO transfer function in ``z^-1`` with internal state.

    Parameters
    ----------
    num : sequence of float
        Numerator coefficients of ``z^0, z^-1, ...``.
    den : sequence of float
        Denominator coefficients of ``z^0, z^-1, ...``; ``den[0]`` must be
        non-zero (both are divided by it).
    dt : float
        Sample time, s.
    name : str
        Label used in error messages.
    """

    num: np.ndarray
    den: np.ndarray
    dt: float = 1.0 / SAMPLE_RATE_HZ
    name: str = "filter"
    _state: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        num = np.atleast_1d(np.asarray(self.num, dtype=float))
        den = np.atleast_1d(np.asarray(self.den, dtype=float))
        if num.ndim != 1 or den.ndim != 1 or num.size == 0 or den.size == 0:
            raise InputError("numerator and denominator must be non-empty lists of numbers",
                             field=self.name, value=[num.tolist(), den.tolist()])
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
            raise InputError("coefficients must be finite", field=self.name,
                             value=[num.tolist(), den.tolist()])
        if den[0] == 0:
            raise InputError("leading denominator coefficient must be non-zero (causal filter)",
                             field=self.name, value=den.tolist())
        if not self.dt > 0:
            raise InputError("sample time must be > 0", field=self.name, value=self.dt)
        m = max(num.size, den.size)
        self.num = np.pad(num, (0, m - num.size)) / den[0]
        self.den = np.pad(den, (0, m - den.size)) / den[0]
        self._state = np.zeros(max(m - 1, 0))

    # ------------------------------------------------------------------ running
    @property
    def order(self) -> int:
        return self.num.size - 1

    def reset(self, value: float = 0.0) -> None:
        """Set the state to the steady state for a constant input ``value``."""
        self._state[:] = 0.0
        if value != 0.0 and self.order:
            g = self.dc_gain()
            y = g * value
            # steady state of the transposed direct form II: s_i = sum_{j>i} (n_j x - d_j y)
            for i in range(self.order):
                self._state[i] = float(np.sum(self.num[i + 1:] * value - self.den[i + 1:] * y))

    def step(self, x: float) -> float:
        """Advance one sample with input ``x`` and return the output ``y[k]``."""
        y = self.num[0] * x + (self._state[0] if self.order else 0.0)
        s = self._state
        for i in range(self.order):
            nxt = s[i + 1] if i + 1 < self.order else 0.0
            s[i] = self.num[i + 1] * x - self.den[i + 1] * y + nxt
        return float(y)

    def run(self, x) -> np.ndarray:
        """Filter a sequence (continuing from the current state)."""
        return np.array([self.step(float(v)) for v in np.asarray(x, dtype=float).ravel()])

    # ------------------------------------------------------------------ analysis
    def dc_gain(self) -> float:
        """Gain at ``z = 1``: ``sum(num) / sum(den)`` (inf for an integrator)."""
        d = float(np.sum(self.den))
        n = float(np.sum(self.num))
        if d == 0.0:
            return float("inf") if n != 0 else float("nan")
        return n / d

    def to_control(self):
        """The same system as a ``control.TransferFunction`` with ``dt``.

        Multiplying numerator and denominator by ``z^m`` turns the ``z^-1``
        coefficient lists into python-control's positive-power lists unchanged.
        """
        import control
        return control.TransferFunction(self.num.tolist(), self.den.tolist(), self.dt)

    def packed(self) -> np.ndarray:
        """``[n0, n1, d1]`` for the first-order kernel :func:`fo_step`."""
        if self.order > 1:
            raise InputError("the cascade runs first-order blocks only (as in seed 000 Table 2)",
                             field=self.name, value=[self.num.tolist(), self.den.tolist()])
        if self.order == 0:
            return np.array([self.num[0], 0.0, 0.0])
        return np.array([self.num[0], self.num[1], self.den[1]])


def gain_block(k: float, dt: float = 1.0 / SAMPLE_RATE_HZ, name: str = "P") -> DiscreteTF:
    """Proportional gain ``P`` (Table 2, column P)."""
    return DiscreteTF([k], [1.0], dt, name)


def integral_block(a: float, dt: float = 1.0 / SAMPLE_RATE_HZ, name: str = "I") -> DiscreteTF:
    """``I(z) = (1 - a z^-1) / (1 - z^-1)`` (Table 2, column I).

    Difference equation ``y[k] = y[k-1] + x[k] - a x[k-1]``: a PI section with
    unit proportional part and integral gain ``(1 - a) / dt`` per second.
    ``a = 1`` cancels to ``I = 1`` and is returned as that gain (no hidden pole at z = 1).
    """
    if a == 1.0:
        return DiscreteTF([1.0], [1.0], dt, name)
    return DiscreteTF([1.0, -a], [1.0, -1.0], dt, name)


def derivative_block(b0: float, b1: float, c: float, dt: float = 1.0 / SAMPLE_RATE_HZ,
                     name: str = "D") -> DiscreteTF:
    """``D(z) = (b0 - b1 z^-1) / (1 - c z^-1)`` (Table 2, column D).

    Difference equation ``y[k] = c y[k-1] + b0 x[k] - b1 x[k-1]``.  Every
    Table 2 D block has ``b0 - b1 = 1 - c`` (unit DC gain): it is a lead filter
    (zero at ``z = b1/b0``, pole at ``z = c``), i.e. "proportional plus filtered
    derivative" of the measured signal.
    """
    if abs(c) >= 1:
        raise InputError("D(z) pole c must satisfy |c| < 1 (stable filter)", field=name, value=c)
    return DiscreteTF([b0, -b1], [1.0, -c], dt, name)


@njit(cache=True)
def fo_step(coef, state, x):
    """One sample of a first-order section ``(n0 + n1 z^-1) / (1 + d1 z^-1)``.

    ``coef = [n0, n1, d1]``; ``state`` is a length-1 array (transposed direct
    form II), updated in place.  Returns ``y[k]``.
    """
    y = coef[0] * x + state[0]
    state[0] = coef[1] * x - coef[2] * y
    return y


def refresh_numba_cache(dispatcher, dependencies) -> bool:
    """Drop ``dispatcher``'s on-disk numba cache when a file it inlines has changed.

    numba's cache is keyed on the source file of the jitted function only; jitted
    functions it calls from *other* files are compiled in, and an edit there would
    leave a stale cache.  This stores a hash of ``dependencies`` (file paths) next to
    the cache and flushes the cache index when the hash changes.  Returns True if
    the cache was flushed.  Any file-system problem (read-only install) is ignored:
    the cache then behaves as numba's default.
    """
    try:
        h = hashlib.sha256()
        for f in dependencies:
            h.update(Path(f).read_bytes())
        digest = h.hexdigest()
        cache = dispatcher._cache
        stamp = Path(cache._cache_path) / f"{dispatcher.py_func.__module__}.{dispatcher.__name__}.deps"
        if stamp.exists() and stamp.read_text() == digest:
            return False
        cache.flush()
        stamp.write_text(digest)
        return True
    except Exception:   # noqa: BLE001 - best effort only, never fatal
        return False
