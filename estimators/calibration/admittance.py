"""The top admittance of the string, the one relation between the two top signals (paper eqs. 3-9, linear).

Conventions (docs/model.md): w the axial force, positive in compression, v the axial velocity,
positive down; a solution e^(s t) of the string's equations about its steady state. Gravity,
w_f and the BHA's weight are static (they set the steady state and drop out of every
fluctuation); what remains is linear in (v, w~):

* section i (eqs. 3-4 without source): with the travel time tau_i = L_i / c_i, the impedance
  Z_i = A_i sqrt(E_i rho_i) and the damping k_i, q = 1 + k_i / s and gamma = s sqrt(q),
  (V, W)(x_(i+1)) = M_i (V, W)(x_i),
  M_i = [[cosh(gamma tau_i), -sinh(gamma tau_i) / (Z_i sqrt(q))], [-Z_i sqrt(q) sinh(gamma tau_i),
  cosh(gamma tau_i)]] (the exact transfer matrix of
  :func:`estimators.reconstruction.filtering.string_transfer_matrix`, written in tau, Z, k);
* junctions (5): V and W continuous, so T = M_N ... M_1;
* bit (7)-(8): Mb s V_b = -W_b + W(L) with W_b = K V_b, K = a zeta eps / omega (N s/m), so
  W(L) = Z_b V(L), Z_b = Mb s + K;
* top (6): W(0) is the imposed top force, V(0) the measured top velocity, so
  Y(s) = V(0) / W(0) = (Z_b T12 - T22) / (T21 - Z_b T11). At s -> 0, Y = 1 / (K + D(L)),
  D = sum A_i rho_i k_i L_i = sum Z_i k_i tau_i (the steady state of ``Well.steady_velocity``).

So the top signals see, per section, only tau_i, Z_i and k_i (not L, E, rho, A apart), and at
the bit only Mb and K (not a, zeta, omega and eps apart); gravity, the survey, the mud and w_f
not at all. These 3 N + 2 values are the calibration's parameters (:data:`SECTION_PARAMETERS`,
:data:`BIT_PARAMETERS`), in that order.

CasADi has no complex type: complex values are (real, imaginary) pairs of CasADi expressions
(or numbers), and the model is one ``casadi.Function`` of the parameters and s, so that the
fit, its Jacobian (the Fisher information) and the pole search share one source of truth.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from estimators.well import Well

#: Per section, in order; then the bit's.
SECTION_PARAMETERS = ("travel_time", "impedance", "damping")
BIT_PARAMETERS = ("bha_mass", "cutting_coefficient")
#: Units of the parameters, for reports.
UNITS = {"travel_time": "s", "impedance": "N s/m", "damping": "1/s", "bha_mass": "kg", "cutting_coefficient": "N s/m"}


def parameter_names(sections: int) -> list[str]:
    """``travel_time[1]``, ``impedance[1]``, ``damping[1]``, ... (sections numbered from 1), ``bha_mass``,
    ``cutting_coefficient``."""
    return [f"{name}[{i}]" for i in range(1, sections + 1) for name in SECTION_PARAMETERS] + list(BIT_PARAMETERS)


def well_parameters(well: Well, cutting_coefficient: float) -> np.ndarray:
    """The model's parameters of ``well`` with the bit's K (N s/m): tau_i (s), Z_i (N s/m), k_i (1/s), Mb (kg), K."""
    values = [v for s in well.sections for v in (s.travel_time, s.impedance, s.damping)]
    return np.array([*values, well.bha.mass, cutting_coefficient])


def _mul(a, b):
    return a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]


def _div(a, b):
    norm = b[0] * b[0] + b[1] * b[1]
    return (a[0] * b[0] + a[1] * b[1]) / norm, (a[1] * b[0] - a[0] * b[1]) / norm


def _sqrt(a):
    """Principal square root (real part >= 0)."""
    modulus = ca.sqrt(a[0] * a[0] + a[1] * a[1])
    real = ca.sqrt(0.5 * (modulus + a[0]))
    imaginary = ca.sqrt(ca.fmax(0.5 * (modulus - a[0]), 0.0))
    return real, ca.if_else(a[1] < 0, -imaginary, imaginary)


def _cosh_sinh(a):
    ch, sh, c, s = ca.cosh(a[0]), ca.sinh(a[0]), ca.cos(a[1]), ca.sin(a[1])
    return (ch * c, sh * s), (sh * c, ch * s)


def _admittance_expression(p: ca.SX, s: tuple[ca.SX, ca.SX], sections: int):
    """Y(s) of the parameters p (:func:`parameter_names` order), elementwise in s."""
    one = (1.0, 0.0)
    zero = (0.0, 0.0)
    total = [[one, zero], [zero, one]]
    for i in range(sections):
        tau, z, k = p[3 * i], p[3 * i + 1], p[3 * i + 2]
        root_q = _sqrt(_div((s[0] + k, s[1]), s))  # sqrt(1 + k/s)
        ch, sh = _cosh_sinh(_mul((tau * s[0], tau * s[1]), root_q))
        upper = _div(sh, (z * root_q[0], z * root_q[1]))
        lower = _mul((z * root_q[0], z * root_q[1]), sh)
        step = [[ch, (-upper[0], -upper[1])], [(-lower[0], -lower[1]), ch]]
        total = [
            [_add(_mul(step[r][0], total[0][c]), _mul(step[r][1], total[1][c])) for c in range(2)] for r in range(2)
        ]
    mb, kb = p[3 * sections], p[3 * sections + 1]
    zb = (kb + mb * s[0], mb * s[1])
    numerator = _sub(_mul(zb, total[0][1]), total[1][1])
    denominator = _sub(total[1][0], _mul(zb, total[0][0]))
    return _div(numerator, denominator)


def _add(a, b):
    return a[0] + b[0], a[1] + b[1]


def _sub(a, b):
    return a[0] - b[0], a[1] - b[1]


@lru_cache(maxsize=8)
def admittance_function(sections: int) -> ca.Function:
    """``Y(p, s_re, s_im) -> (Y_re, Y_im)``: the top admittance (m/s per N) of a string of ``sections``
    sections at one complex frequency s (1/s), p the :func:`parameter_names` values (``.map(n)`` for n of them)."""
    p = ca.SX.sym("p", 3 * sections + 2)
    s_re, s_im = ca.SX.sym("s_re"), ca.SX.sym("s_im")
    y = _admittance_expression(p, (s_re, s_im), sections)
    return ca.Function("admittance", [p, s_re, s_im], list(y))


def admittance(parameters: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Y(s) (m/s per N) for the :func:`parameter_names` values ``parameters`` at complex s (1/s)."""
    parameters = np.asarray(parameters, dtype=float)
    sections = (parameters.size - 2) // 3
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    function = admittance_function(sections).map(s.size)
    real, imaginary = function(parameters, s.real[None, :], s.imag[None, :])
    return np.asarray(real).ravel() + 1j * np.asarray(imaginary).ravel()
