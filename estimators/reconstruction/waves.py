"""The two wave systems of a string, in the one form the reconstruction's methods take.

Axial (paper eqs. 3-4, gravity shifted out): w~_t + A E v_x = 0, v_t + w~_x / (A rho) = -k v.
Torsional (section 7.2, docs/model.md): tau_t + G J Omega_x = 0, Omega_t + tau_x / (rho J) = -k_t Omega.
Both are the same 2x2 hyperbolic system of a "velocity" (v or Omega) and a "force" (w~ or tau) with a
wave speed, an impedance and a damping per section, continuous at the junctions. So the kernels
(:mod:`~estimators.reconstruction.kernels`), the FIR (:mod:`~estimators.reconstruction.backstepping`) and
the exact transfer matrix (:func:`~estimators.reconstruction.filtering.wave_transfer_matrix`) take a
sequence of :class:`WaveSection`: a :class:`~estimators.well.Section` is one for its axial waves, and
:func:`torsional_sections` gives the torsional ones.
"""

from __future__ import annotations

from dataclasses import dataclass

from estimators.well import Well


@dataclass(frozen=True)
class WaveSection:
    """One uniform section of a wave system: length (m), wave_speed (m/s), impedance (force per velocity:
    N s/m axially, N m s/rad in torsion), damping (1/s)."""

    length: float
    wave_speed: float
    impedance: float
    damping: float

    @property
    def travel_time(self) -> float:
        """length / wave_speed, s."""
        return self.length / self.wave_speed


def axial_sections(well: Well) -> tuple[WaveSection, ...]:
    """The axial waves of each section: c = sqrt(E / rho), Z = A sqrt(E rho), k."""
    return tuple(WaveSection(s.length, s.wave_speed, s.impedance, s.damping) for s in well.sections)


def torsional_sections(well: Well) -> tuple[WaveSection, ...]:
    """The torsional waves of each section: sqrt(G / rho), Zt = J sqrt(G rho), k_t (ValueError naming the first
    missing torsion field)."""
    for s in well.sections:
        if not s.has_torsion:
            raise ValueError(
                f"section '{s.name}'.outer_radius = None is out of range: allowed a radius (m), with "
                "a polar moment, for the torsional reconstruction"
            )
    return tuple(
        WaveSection(s.length, s.torsional_wave_speed, s.torsional_impedance, s.torsional_damping) for s in well.sections
    )
