"""Settings of scenarios and designs: operating point, controller, run-up, solver, absorber
and TMD design. Plain dataclasses, SI units.

Example
-------
>>> op = OperatingPoint(drive_shaft="fast", speed=104.72, load_shaft="slow", load_torque=15e3)
>>> round(op.speed_rpm)
1000
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

RPM = 2.0 * math.pi / 60.0
"""One rpm in rad/s."""


@dataclass(frozen=True)
class OperatingPoint:
    """Where the drivetrain runs: speed of the drive shaft and load on the load shaft.

    Parameters
    ----------
    drive_shaft : str
        Shaft with the speed source or controlled motor-generator (and the absorber).
    speed : float
        Drive shaft speed [rad/s].
    load_shaft : str
    load_torque : float
        Reaction torque on the load shaft [Nm], positive braking.
    """

    drive_shaft: str
    speed: float
    load_shaft: str
    load_torque: float

    @classmethod
    def from_rpm(cls, drive_shaft: str, speed_rpm: float, load_shaft: str, load_torque: float) -> OperatingPoint:
        """The operating point at a drive shaft speed in rpm (the model files' and CLI's unit).

        Example
        -------
        >>> round(OperatingPoint.from_rpm("fast", 1000.0, "slow", 15e3).speed, 3)  # [rad/s]
        104.72
        """
        return cls(drive_shaft, float(speed_rpm) * RPM, load_shaft, load_torque)

    @property
    def speed_rpm(self) -> float:
        """Drive shaft speed [rpm]."""
        return self.speed / RPM

    def scaled(self, speed_fraction: float = 1.0, torque_fraction: float = 1.0) -> OperatingPoint:
        """The same point at a fraction of its speed and torque (50-100 % sweeps)."""
        return dataclasses.replace(self, speed=self.speed * speed_fraction,
                                   load_torque=self.load_torque * torque_fraction)


@dataclass(frozen=True)
class ControllerSettings:
    """PI speed controller tuning (see :class:`~pbmva_exudyn.drivetrain.description.components.SpeedController`).

    Parameters
    ----------
    bandwidth : float
        [Hz]
    damping_ratio : float
        [-]
    kp, ki : float, optional
        Explicit gains [Nms/rad], [Nm/rad].
    """

    bandwidth: float = 2.0
    damping_ratio: float = 1.0
    kp: float | None = None
    ki: float | None = None


@dataclass(frozen=True)
class RunupSettings:
    """Speed ramp of a run-up.

    Parameters
    ----------
    end_speed : float
        Final drive shaft speed [rad/s].
    ramp_time : float
        Time of the ramp from ``start_speed`` [s].
    hold_time : float
        Time at the end speed after the ramp [s].
    start_speed : float
        Drive shaft speed at t = 0 [rad/s] (0: from rest).
    """

    end_speed: float = 1250 * RPM
    ramp_time: float = 4.0
    hold_time: float = 0.0
    start_speed: float = 0.0


@dataclass(frozen=True)
class SolverSettings:
    """Time integration (exudyn generalized-alpha) settings.

    Parameters
    ----------
    step : float, optional
        Fixed step [s]; by default from :func:`pbmva_exudyn.drivetrain.solve.scenarios.choose_step`.
    steps_per_period : int
        Steps per period of the highest mesh harmonic of interest at top speed [-] (>= 20).
    mesh_harmonics : int
        Harmonics of the mesh frequency of interest [-] (3: orders 25, 50, 75).
    steps_per_mode_period : int
        Steps per period of the highest natural frequency (the mesh mode) [-]. Each
        stiffness jump kicks the mesh mode. With the jumps simulated as ramps
        ``ramp_steps`` wide and the forces at the jumps read from the states before each
        ramp, 100 steps a mode period keep the contact-force p2p of the wind-turbine pair
        and of every Table 3 design within 0.14 % of a tenth of the step (0.26 % at 80,
        0.08 % at 140).
    spectral_radius : float
        Generalized-alpha numerical damping at infinite frequency [-].
    method : str
        ``"generalized_alpha"`` (implicit, default), ``"explicit_midpoint"`` or ``"rk4"``.
        Generalized-alpha conserves momentum step by step, so the mean contact force over
        the samples equals the torque balance at any step (within 5e-5 on random pairs). The
        explicit midpoint rule is 1.6x faster at the wind turbine's step and as accurate on
        the p2p there, but its sample mean drifts with the step: 0.62 % off the torque
        balance at 4.9e-5 s on a soft pair, the step the rule gives for a 73 Hz mesh mode
        (with RK44 a wrong mean force was seen for the same reason). exudyn's explicit
        solvers also drop a speed source's prescribed-angle function (the shaft would stand
        still), so they are refused for speed sources.
    formulation : str
        ``"symbolic"`` (compiled user functions, default), ``"python"`` (plain Python user
        functions, a cross-check) or ``"linear"`` (constant stiffness mesh as a linear
        element, no contact loss: the engine's floor and modal checks).
    output_every : int
        Store every n-th step [-].
    ramp_steps : float
        Width of the simulated stiffness jumps in time steps at the top mesh frequency [-]:
        each jump becomes a linear ramp centred on it. A fixed step that straddles an exact
        jump puts its impulse at the wrong instant, an error of the first order in the step
        that scatters with where each jump falls; a centred ramp a few steps wide keeps the
        jump's impulse to the second order. Measured on the wind-turbine pair (original and
        three Table 3 designs, contact-force p2p against a tenth of the step): with ramps of
        1e-5 cycles the error scatters from -0.2 to +1.5 % at 280 steps a mesh-mode period
        and 0.4-0.8 % remain at 560; with ramps 2 steps wide it stays within 0.14 % at 100,
        falling smoothly with the step. The ramp changes the p2p's limit at a vanishing step
        by less than 0.05 %. The forces at the jumps are read with the exact jump from the
        states before the ramp (``MeshParameters.switch_forces``). In a run-up the width is fixed
        at the top speed, so at a tenth of it a ramp lasts 20 steps (0.2 ms on the wind
        turbine, 7 % of the mesh mode's period).
    newton_tolerance : float
        Relative tolerance of generalized-alpha's Newton iteration [-]. Measured on the
        wind-turbine pair: 1e-4 takes one Newton iteration a step instead of two (solve
        0.67x) with the contact-force p2p unchanged.
    max_steps : float
        A run of more steps is refused before it starts, with how to raise the cap [-]:
        5e7 steps take minutes (about 2 us each on the wind-turbine pair).
    max_memory : float
        A run whose stored results would exceed this is refused before it starts [B]. A
        nominal run stores its window only; a run-up stores every step.
    progress : bool
        Show a progress bar on stderr (a terminal only) for a run of more than
        :data:`~pbmva_exudyn.drivetrain.solve.scenarios.PROGRESS_STEPS` steps.
    dofs : int
        Kinematic level: 1 (a spin per shaft) or 6 (shafts as rigid bodies on their bearings,
        :mod:`~pbmva_exudyn.drivetrain.build.rigid_builder`).
    bodies : str
        At 6 DOF: ``"linear"``, the linear lateral model (the faster equivalent, no gyroscopic terms), or
        ``"rigid"``, exudyn rigid bodies with gyroscopic effects and large rotations
        (:data:`~pbmva_exudyn.drivetrain.build.rigid_builder.BODIES`).
    """

    step: float | None = None
    steps_per_period: int = 20
    mesh_harmonics: int = 3
    steps_per_mode_period: int = 100
    spectral_radius: float = 0.9
    method: str = "generalized_alpha"
    formulation: str = "symbolic"
    output_every: int = 1
    ramp_steps: float = 2.0
    newton_tolerance: float = 1e-4
    max_steps: float = 5e7
    max_memory: float = 1.5e9
    progress: bool = False
    dofs: int = 1
    bodies: str = "linear"


@dataclass(frozen=True)
class AbsorberSettings:
    """Where and how a PBMVA is designed.

    Parameters
    ----------
    shaft : str
        Shaft that carries the magnetic springs.
    orders : tuple of int
        Candidate orders (pole pairs) [-]; empty: the first mesh order that is whole on the shaft and
        its harmonics (:func:`pbmva_exudyn.absorbers.design_options.default_orders`).
    aspect_ratio : float
        k_AR of paper eq. 11: axial length over air-gap radius [-].
    max_amplitude : float
        Upper bound of each spring amplitude in the optimization [Nm].
    include_rotor_inertia : bool
        Add the sized rotor inertia to the shaft in the simulation.
    inertia_model : {"ring", "paper"}
        Rotor inertia of the stated ring geometry, or of paper eq. 11 as printed
        (:mod:`pbmva_exudyn.absorbers.magnets.geometry`).
    thickness_ratio, back_iron_ratio : float
        Radial magnet thickness over air-gap radius, back-iron over magnet thickness [-].
    envelope_radius : float, optional
        Largest outer radius of a spring [m]; None: no limit.
    envelope_length : float, optional
        Axial length on the shaft for all springs of a design [m]; None: no limit.
    bore_radius : float
        Radius of the shaft the spring rotors sit on [m] (0: none).
    """

    shaft: str
    orders: tuple[int, ...] = ()
    aspect_ratio: float = 1.0
    max_amplitude: float = 10e3
    include_rotor_inertia: bool = True
    inertia_model: str = "ring"
    thickness_ratio: float = 0.1
    back_iron_ratio: float = 1.0
    envelope_radius: float | None = None
    envelope_length: float | None = None
    bore_radius: float = 0.0


@dataclass(frozen=True)
class TmdSettings:
    """Den Hartog TMD design, and named fixed variants (the paper's values).

    Parameters
    ----------
    shaft : str
    target_order : float
        Order tuned for at the operating speed [-].
    inertia : float, optional
        J_TMD [kg m^2]; or give ``mass_ratio``.
    mass_ratio : float, optional
        mu = J_TMD / J_primary [-].
    variants : dict
        name -> (inertia [kg m^2], stiffness [Nm/rad], damping [Nms/rad]).
    """

    shaft: str
    target_order: float
    inertia: float | None = None
    mass_ratio: float | None = None
    variants: dict = dataclasses.field(default_factory=dict)
