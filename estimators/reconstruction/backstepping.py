"""Backstepping reconstruction as one FIR matrix per well (paper eqs. 20-28).

Each section maps (v, w~) at its top to (v, w~) at its bottom, w~ = w - W_g(x):

    u0 = v + w~/Z,  z0 = v - w~/Z                       (10) at the section top,
    [u; z](t, Delta) = delays/advances by tau = Delta/c
                       + int_{-tau}^{tau} f(s) [u0; z0](t - s) ds   (48), (50),
    v = (e^(-k tau/2) u + e^(k tau/2) z) / 2,  w~ = Z (e^(-k tau/2) u - e^(k tau/2) z) / 2.

The integrals are the trapezoid rule on the measurement grid (step dt) with Gregory's end corrections
(:data:`GREGORY_WEIGHTS`, fourth order in dt) and the kernels f
(:func:`estimators.reconstruction.kernels.delay_kernels`) interpolated linearly from the kernel grid; the last,
partial interval up to tau is a trapezoid whose value at tau, like the point values at +-tau, is a cubic Lagrange
fractional delay. The plain trapezoid's O(dt^2) error left the static response off: on the JSV 2019 model's
strongly damped pipe (k = 2 1/s, 2000 m) sampled every 6 ms, a constant hook speed came to the bit 2.7e-4 too
fast (7e-5 at 3 ms, 1e-5 at 1 ms; the paper's well 3.6e-7 at 6 ms); with the corrections 1e-6 to 3e-6 from 6 to
0.25 ms, what the kernel grid of 500 cells leaves (docs/decisions.md, "Gregory's end corrections in the
backstepping's integrals"). The sections' filters are chained (junction
continuity (5): v and w~ are continuous), so the whole well is one 2x2 FIR matrix
of support about [-travel_time, +travel_time]: the paper's expressions (26)-(27)
iterated over the sections (section 4.3), computed once per well and dt.

The torsional waves (section 7.2) are the same system with (Omega, tau) for (v, w~) and their own
speed, impedance and damping (:mod:`estimators.reconstruction.waves`): :func:`wave_filter` takes
either, :func:`well_filter` is the axial one.
"""

from __future__ import annotations

import math

import numpy as np

from estimators.reconstruction.fir import FirMatrix, add_fractional_lag, split_lag
from estimators.reconstruction.kernels import SectionKernels, delay_kernels, section_kernels
from estimators.reconstruction.waves import WaveSection, axial_sections
from estimators.well import Well


def section_cells(sections: tuple[WaveSection, ...], cells: int) -> list[int]:
    """Kernel grid intervals per section: ``cells`` over the whole string, pro rata to length (>= 2 each)."""
    length = sum(s.length for s in sections)
    return [max(2, round(cells * s.length / length)) for s in sections]


#: Gregory's end weights (times dt) of the composite trapezoid, the first three nodes from either end of a grid:
#: the corrections -(dt/12)(nabla - Delta) - (dt/24)(nabla^2 + Delta^2) of the end differences, exact for cubics
#: (error O(dt^4) for a smooth integrand). A grid of fewer than 2 x 3 intervals keeps the plain trapezoid.
GREGORY_WEIGHTS = np.array([3.0 / 8.0, 7.0 / 6.0, 23.0 / 24.0])


def quadrature_weights(intervals: int, dt: float) -> np.ndarray:
    """The weights of the samples 0 .. ``intervals`` (s, times the integrand) of an integral over ``intervals`` steps
    of ``dt``: the trapezoid's with Gregory's end corrections (:data:`GREGORY_WEIGHTS`) where the grid holds both
    ends' nodes apart, else the plain trapezoid's (no weight for no interval)."""
    weights = np.full(intervals + 1, dt)
    ends = GREGORY_WEIGHTS.size
    if intervals + 1 >= 2 * ends:
        weights[:ends] = GREGORY_WEIGHTS * dt
        weights[-ends:] = GREGORY_WEIGHTS[::-1] * dt
    else:
        weights[[0, -1]] = 0.5 * dt
    if intervals == 0:
        weights[0] = 0.0
    return weights


def _side_taps(kernel: np.ndarray, tau: float, dt: float, sign: int, taps: np.ndarray, lead: int) -> None:
    """Add int_0^tau kernel(s) y(t - sign s) ds (:func:`quadrature_weights` on the dt grid, the partial last
    interval a trapezoid) to ``taps``, in place."""
    whole, _ = split_lag(tau / dt)
    lags = np.arange(whole + 1)
    values = np.interp(lags * dt, np.linspace(0.0, tau, kernel.size), kernel)
    weights = quadrature_weights(whole, dt)
    remainder = tau - whole * dt
    weights[-1] += 0.5 * remainder
    taps[lead + sign * lags] += weights * values
    add_fractional_lag(taps, lead, sign * tau / dt, 0.5 * remainder * kernel[-1])


def section_filter(section: WaveSection, kernels: SectionKernels, dt: float) -> FirMatrix:
    """(v, w~) (or (Omega, tau)) at the section bottom from the same at its top, on the time grid dt (s)."""
    tau = section.travel_time
    lead = split_lag(tau / dt)[0] + 2
    delayed, advanced = delay_kernels(kernels)
    taps = np.zeros((2, 2, 2 * lead + 1))
    for r in range(2):
        for c in range(2):
            _side_taps(delayed[r, c], tau, dt, +1, taps[r, c], lead)
            _side_taps(advanced[r, c], tau, dt, -1, taps[r, c], lead)
    add_fractional_lag(taps[0, 0], lead, tau / dt, 1.0)  # u(t, Delta) <- u0(t - tau)
    add_fractional_lag(taps[1, 1], lead, -tau / dt, 1.0)  # z(t, Delta) <- z0(t + tau)
    z, half = section.impedance, 0.5 * section.damping * tau
    to_riemann = np.array([[1.0, 1.0 / z], [1.0, -1.0 / z]])
    a, b = math.exp(-half), math.exp(half)
    from_riemann = 0.5 * np.array([[a, b], [z * a, -z * b]])
    return FirMatrix(taps, lead, dt).scaled(from_riemann, to_riemann)


def wave_filter(
    sections: tuple[WaveSection, ...], dt: float, cells: int
) -> tuple[tuple[SectionKernels, ...], FirMatrix]:
    """Kernels of every section and the FIR matrix of the whole string, bottom <- top, of one wave system."""
    kernels = tuple(
        section_kernels(s.length, s.wave_speed, s.damping, n)
        for s, n in zip(sections, section_cells(sections, cells), strict=True)
    )
    total = None
    for section, k in zip(sections, kernels, strict=True):
        step = section_filter(section, k, dt)
        total = step if total is None else step @ total
    return kernels, total


def well_filter(well: Well, dt: float, cells: int) -> tuple[tuple[SectionKernels, ...], FirMatrix]:
    """Kernels of every section and the FIR matrix (v, w~)(t, L) <- (v, w)(t, 0) of the axial waves."""
    return wave_filter(axial_sections(well), dt, cells)
