"""Load-scheduled PBMVA: the amplitude and phase of each spring as functions of the load torque.

What an adjustable absorber would gain: a magnetic spring could set its amplitude by the axial
overlap of rotor and stator and its phase by turning its stator. A :class:`ScheduledPbmva`
holds one fixed PBMVA per torque level (each optimized at that load,
:func:`~pbmva_exudyn.absorbers.map_design.design_schedule`) and is, at any torque, the fixed
design interpolated between the two levels around it: amplitudes linearly, phases linearly
along the shorter arc. Outside the levels the end level holds (no extrapolation). The rotor
inertias follow eq. 11 from the interpolated amplitude, as every design of this package; a real
adjustable spring keeps the rotor of its largest amplitude.

Its JSON form (``"type": "scheduled"``) lists the levels, each a torque and a PBMVA file's
content, so :func:`~pbmva_exudyn.absorbers.designs.read_absorber` reads it like the others.

Example
-------
>>> from pbmva_exudyn.absorbers.designs import PbmvaDesign
>>> low = PbmvaDesign.from_parameters("fast", [25], [500.0], [3.0])
>>> high = PbmvaDesign.from_parameters("fast", [25], [1000.0], [-3.0])
>>> schedule = ScheduledPbmva((7500.0, 15000.0), (low, high))
>>> design = schedule.at(11250.0)  # halfway: 750 Nm, and the phase across +-pi
>>> design.amplitudes, round(abs(design.phases[0]), 4)
((750.0,), 3.1416)
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ScheduledPbmva:
    """Fixed PBMVA designs at increasing load torques, interpolated in between.

    Parameters
    ----------
    torques : tuple of float
        The levels' load torques, strictly increasing [Nm].
    levels : tuple of PbmvaDesign
        One per torque: the same shaft, orders, aspect ratio and rotor-inertia switch.
    """

    torques: tuple
    levels: tuple

    def __post_init__(self):
        if not self.levels or len(self.levels) != len(self.torques):
            raise ValueError(f"need one design per torque level, got {len(self.levels)} designs, "
                             f"{len(self.torques)} torques")
        if any(b <= a for a, b in zip(self.torques, self.torques[1:])):
            raise ValueError(f"torque levels {list(self.torques)} must increase strictly [Nm]")
        first = self.levels[0]
        for t, d in zip(self.torques, self.levels):
            if (d.shaft, d.orders, d.aspect_ratio, d.include_rotor_inertia, d.geometry) != (
                    first.shaft, first.orders, first.aspect_ratio, first.include_rotor_inertia, first.geometry):
                raise ValueError(f"the level at {t:g} Nm differs from the first in shaft, orders, aspect ratio, "
                                 f"magnet geometry or "
                                 "rotor-inertia switch")

    @property
    def shaft(self) -> str:
        return self.levels[0].shaft

    @property
    def orders(self) -> tuple:
        """Pole pairs of the springs [-]."""
        return self.levels[0].orders

    def parameters(self, torque_Nm: float) -> tuple:
        """``(orders, amplitudes [Nm], phases [rad])`` of the design at a load torque [Nm]."""
        t = min(max(float(torque_Nm), self.torques[0]), self.torques[-1])
        k = max(i for i, level in enumerate(self.torques) if level <= t)
        if k == len(self.torques) - 1:
            d = self.levels[k]
            return d.orders, d.amplitudes, d.phases
        u = (t - self.torques[k]) / (self.torques[k + 1] - self.torques[k])
        a, b = self.levels[k], self.levels[k + 1]
        amplitudes = tuple((1.0 - u) * x + u * y for x, y in zip(a.amplitudes, b.amplitudes))
        phases = tuple(math.remainder(x + u * math.remainder(y - x, 2.0 * math.pi), 2.0 * math.pi)
                       for x, y in zip(a.phases, b.phases))
        return self.orders, amplitudes, phases

    def at(self, torque_Nm: float):
        """The fixed PBMVA at a load torque [Nm] (of the levels' class)."""
        first = self.levels[0]
        return type(first).from_parameters(first.shaft, *self.parameters(torque_Nm), first.aspect_ratio,
                                           first.include_rotor_inertia, first.geometry)

    def elements(self, torque_Nm: float | None = None) -> tuple:
        """Drivetrain elements of the design at a load torque [Nm] (default: the highest level)."""
        return self.at(self.torques[-1] if torque_Nm is None else torque_Nm).elements()

    def table(self) -> list:
        """Rows ``{"torque_Nm", "amplitudes_Nm", "phases_rad"}``, one per level: A_n(T) and phi_n(T)."""
        return [{"torque_Nm": t, "amplitudes_Nm": list(d.amplitudes), "phases_rad": list(d.phases)}
                for t, d in zip(self.torques, self.levels)]

    def to_dict(self) -> dict:
        """The JSON form: ``type``, ``orders`` and ``levels`` of ``torque_Nm`` and ``design``."""
        return {"type": "scheduled", "orders": list(self.orders),
                "levels": [{"torque_Nm": t, "design": d.to_dict()} for t, d in zip(self.torques, self.levels)]}

    @classmethod
    def from_dict(cls, data: dict, path, read_level, error) -> ScheduledPbmva:
        """A schedule from its JSON form, checked level by level.

        Parameters
        ----------
        data : dict
        path : str or Path
            Named in the errors.
        read_level : callable
            ``read_level(dict) -> PbmvaDesign``: the PBMVA reader, which checks each level.
        error : type
            The InputFileError class raised, ``error(path, key, value, problem)``.
        """
        known = ("type", "orders", "levels", "source")
        for key in data:
            if key not in known:
                raise error(path, key, data[key], f"unknown key (known: {', '.join(known)})")
        levels = data.get("levels")
        if not isinstance(levels, list) or not levels:
            raise error(path, "levels", levels, "must be a non-empty list of {torque_Nm, design}")
        torques, designs = [], []
        for i, level in enumerate(levels):
            if not isinstance(level, dict) or set(level) != {"torque_Nm", "design"}:
                raise error(path, f"levels[{i}]", level, "must hold exactly torque_Nm and design")
            t = level["torque_Nm"]
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0:
                raise error(path, f"levels[{i}].torque_Nm", t, "must be a finite load torque >= 0 [Nm]")
            if not isinstance(level["design"], dict) or level["design"].get("type") != "pbmva":
                raise error(path, f"levels[{i}].design", level["design"], "must be a PBMVA design (type 'pbmva')")
            try:
                designs.append(read_level(level["design"]))
            except error as err:
                raise error(path, f"levels[{i}].design.{err.key}", err.value, err.problem) from None
            torques.append(float(t))
        try:
            schedule = cls(tuple(torques), tuple(designs))
        except ValueError as err:
            raise error(path, "levels", [lv["torque_Nm"] for lv in levels], str(err)) from None
        if "orders" in data and data["orders"] != list(schedule.orders):
            raise error(path, "orders", data["orders"], f"does not match the levels' orders {list(schedule.orders)}")
        return schedule
