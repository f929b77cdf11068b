"""Exceptions of the DEM engine."""
from __future__ import annotations


class DEMBlowUpError(RuntimeError):
    """The simulation became unphysical (NaN/inf, overlap or speed beyond the limits,
    kinetic-energy explosion). Attributes hold the diagnostics."""

    def __init__(self, reason: str, *, step: int, particle: int = -1, particle_id: int = -1,
                 overlap_ratio: float = float("nan"), max_speed: float = float("nan"),
                 kinetic_energy: float = float("nan")):
        self.reason = reason
        self.step = step
        self.particle = particle
        self.particle_id = particle_id
        self.overlap_ratio = overlap_ratio
        self.max_speed = max_speed
        self.kinetic_energy = kinetic_energy
        super().__init__(
            f"DEM blow-up at step {step}: {reason} (worst particle index {particle}, "
            f"id {particle_id}; max overlap/R = {overlap_ratio:.4g}; "
            f"max speed = {max_speed:.4g} m/s; kinetic energy = {kinetic_energy:.4g} J)")
