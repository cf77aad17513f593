"""The governor's prediction loop compiled with Numba (when it is installed).

:meth:`SafetyMargin._simulate <drake_nav.governor.safety_margin.SafetyMargin._simulate>`
(with its ``_terminal``) is the reference: pure-Python scalar ``math`` code, used when
Numba is missing. :func:`predict_loop` is the same loop, operation for operation, in
nopython mode, and gives the same numbers bit for bit (``tests/test_safety_margin.py``
compares the two over many random states, references and velocities). Two of the
Python code's functions are not libm's in Numba, so they are written out here:

* ``math.hypot``: CPython (3.10+) computes it with its own compensated algorithm
  (``vector_norm`` in ``Modules/mathmodule.c``), which differs from the C library's
  ``hypot`` (Numba's) in the last bit for ~0.3 % of arguments. :func:`hypot` is that
  algorithm for two arguments (checked equal to ``math.hypot`` on 10⁶ random pairs).
* ``math.remainder`` (in :func:`~drake_nav.control.kinematics.wrap_angle`) is not in
  Numba; the C library's ``remainder`` is called instead: the IEEE remainder is exact,
  so every correct implementation gives the same number.

``cache=True``: the first run on a machine compiles (a few seconds, once) and stores
the machine code in ``__pycache__``; later processes load it.
"""

from __future__ import annotations

import math

try:
    import numba
    from numba import types
    from numba.core.types import ExternalFunction
except ImportError:  # the Python loop is used instead
    numba = None

TAU = 2.0 * math.pi
DBL_MIN = 2.2250738585072014e-308
T27 = 134217729.0  # 2**27 + 1: Veltkamp's split


def hypot(a, b):
    """CPython's ``math.hypot(a, b)`` (``vector_norm``), the same bits."""
    a = abs(a)
    b = abs(b)
    largest = a if a > b else b
    if math.isinf(largest):
        return largest
    if math.isnan(a) or math.isnan(b):
        return math.nan
    if largest == 0.0:
        return largest
    factor = 1.0
    if largest < DBL_MIN:  # subnormal: scaled to normal numbers first
        a /= DBL_MIN
        b /= DBL_MIN
        largest /= DBL_MIN
        factor = DBL_MIN
    _, exponent = math.frexp(largest)
    scale = math.ldexp(1.0, -exponent)
    csum, frac1, frac2, frac3 = 1.0, 0.0, 0.0, 0.0
    for x in (a, b):
        x *= scale
        t = x * T27
        hi = t - (t - x)
        lo = x - hi
        x = hi * hi
        old = csum
        csum += x
        frac1 += (old - csum) + x
        x = 2.0 * hi * lo
        old = csum
        csum += x
        frac2 += (old - csum) + x
        frac3 += lo * lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
    x = h
    t = x * T27
    hi = t - (t - x)
    lo = x - hi
    x = -hi * hi
    old = csum
    csum += x
    frac1 += (old - csum) + x
    x = -2.0 * hi * lo
    old = csum
    csum += x
    frac2 += (old - csum) + x
    x = -lo * lo
    old = csum
    csum += x
    frac3 += (old - csum) + x
    x = csum - 1.0 + (frac1 + frac2 + frac3)
    return factor * ((h + x / (2.0 * h)) / scale)


def _loop(x, y, th, xv, yv, tv, steps, k1, k2, k3, rho_stop, band, dt, lag, va, wa,
          has_velocity, gain, dv_max, dw_max, omega_bound, rest_distance, rest_angle,
          points):
    """The prediction of ``SafetyMargin._simulate`` (and ``_terminal``), the same
    statements. ``lag``: τ (s, 0: no lag); ``va``, ``wa`` the base's velocity when
    ``has_velocity``. Writes the predicted positions into ``points`` (at least
    ``steps + 1`` rows) and returns (their number, max |v|, max |ω| of the polar law,
    max |ω| of the terminal law, R_T, the terminal bounds on v, on the polar law's ω
    and on the terminal law's ω, and the positions' x_min, x_max, y_min, y_max with
    the builtins' ``min``/``max`` semantics)."""
    lagged = lag > 0
    has_va = lagged and has_velocity
    max_v = 0.0
    max_w = 0.0
    max_wt = 0.0
    points[0, 0] = x
    points[0, 1] = y
    n = 1
    terminal = False
    remaining = 0
    for k in range(steps):
        dx, dy = xv - x, yv - y
        rho = hypot(dx, dy)
        if rho < rho_stop:
            terminal = True
            remaining = steps - k
            break
        psi = math.atan2(dy, dx)
        alpha = _wrap(psi - th)
        beta = _wrap(psi - tv)
        v, w = _polar_law(rho, alpha, beta, k1, k2, k3)
        magnitude = v if v >= 0.0 else -v
        if magnitude > max_v:
            max_v = magnitude
        magnitude = w if w >= 0.0 else -w
        if magnitude > max_w:
            max_w = magnitude
        if rho < rho_stop + band:
            other = k2 * abs(_wrap(tv - th))
            if other > max_wt:
                max_wt = other
        if lagged:
            if not has_va:
                va, wa = v, w
                has_va = True
            va, wa = _follow(va, v, gain, dv_max), _follow(wa, w, gain, dw_max)
            v, w = va, wa
        x, y, th = _advance(x, y, th, v, w, dt)
        points[n, 0] = x
        points[n, 1] = y
        n += 1
    if terminal:
        inner = rho_stop - band
        for _ in range(remaining):
            v = k1 * ((xv - x) * math.cos(th) + (yv - y) * math.sin(th))
            w = k2 * _wrap(tv - th)
            if inner <= hypot(xv - x, yv - y):
                dx, dy = xv - x, yv - y
                psi = math.atan2(dy, dx)
                other = abs(_polar_law(hypot(dx, dy), _wrap(psi - th), _wrap(psi - tv),
                                       k1, k2, k3)[1])
                if other > max_w:
                    max_w = other
            if abs(v) < k1 * rest_distance and abs(w) < k2 * rest_angle and (
                    not lagged or not has_va
                    or (abs(va) < rest_distance and abs(wa) < rest_angle)):
                break
            if abs(v) > max_v:
                max_v = abs(v)
            if abs(w) > max_wt:
                max_wt = abs(w)
            if lagged:
                if not has_va:
                    va, wa = v, w
                    has_va = True
                va, wa = _follow(va, v, gain, dv_max), _follow(wa, w, gain, dw_max)
                v, w = va, wa
            x, y, th = _advance(x, y, th, v, w, dt)
            points[n, 0] = x
            points[n, 1] = y
            n += 1
        radius = hypot(xv - x, yv - y)
        if lagged and has_va:
            radius += lag * abs(va)
        bound_v, bound_w, bound_wt = k1 * radius, 0.0, k2 * abs(_wrap(tv - th))
    else:
        dx, dy = xv - x, yv - y
        psi = math.atan2(dy, dx)
        a = _wrap(psi - th)
        b = _wrap(psi - tv)
        rho = hypot(xv - x, yv - y)
        radius = math.sqrt(rho * rho + a * a + k3 * b * b)
        if lagged:
            radius += lag * abs(va)
        bound_v, bound_w, bound_wt = k1 * radius, omega_bound * radius, 0.0
    x_lo = x_hi = points[0, 0]
    y_lo = y_hi = points[0, 1]
    for i in range(1, n):
        if points[i, 0] < x_lo:
            x_lo = points[i, 0]
        if points[i, 0] > x_hi:
            x_hi = points[i, 0]
        if points[i, 1] < y_lo:
            y_lo = points[i, 1]
        if points[i, 1] > y_hi:
            y_hi = points[i, 1]
    return (n, max_v, max_w, max_wt, radius, bound_v, bound_w, bound_wt,
            x_lo, x_hi, y_lo, y_hi)


def _follow_py(current, command, gain, limit):
    """One prediction step of the lagged base: ``current`` moves by the fraction
    ``gain`` of its difference to ``command``, at most by ``limit``."""
    step = gain * (command - current)
    step = step if step > -limit else -limit
    return current + (step if step < limit else limit)


def _advance_py(x, y, th, v, w, dt):
    """The pose after one step of ``dt`` at (v, ω), translated along the step's
    mid-point heading."""
    heading = th + 0.5 * w * dt
    return x + v * dt * math.cos(heading), y + v * dt * math.sin(heading), th + w * dt


def _polar_law_py(rho, alpha, beta, k1, k2, k3):
    cos_alpha = math.cos(alpha)
    sinc_alpha = math.sin(alpha) / alpha if abs(alpha) > 1e-8 else 1.0 - alpha * alpha / 6.0
    return k1 * rho * cos_alpha, k2 * alpha + k1 * sinc_alpha * cos_alpha * (alpha + k3 * beta)


if numba is not None:
    _remainder = ExternalFunction("remainder", types.float64(types.float64, types.float64))

    @numba.njit(cache=True)
    def _wrap(angle):  # drake_nav.control.kinematics.wrap_angle
        wrapped = _remainder(angle, TAU)
        return math.pi if wrapped == -math.pi else wrapped

    hypot = numba.njit(cache=True)(hypot)
    _polar_law = numba.njit(cache=True)(_polar_law_py)
    _follow = numba.njit(cache=True)(_follow_py)
    _advance = numba.njit(cache=True)(_advance_py)
    predict_loop = numba.njit(cache=True)(_loop)
else:
    predict_loop = None


def load():
    """Loads (or, the first time on a machine, compiles) the kernel now rather than at
    its first prediction: ~0.15 s from the cache, ~1 s compiling. The governor calls it
    when it is built, so that a simulation's loop does not pay it."""
    if predict_loop is not None and not predict_loop.signatures:
        import numpy as np

        predict_loop(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1, 1.0, 1.0, 1.0, 0.1, 0.0, 0.1, 0.0,
                     0.0, 0.0, False, 1.0, math.inf, math.inf, 1.0, 1e-3, 1e-2,
                     np.empty((3, 2)))
