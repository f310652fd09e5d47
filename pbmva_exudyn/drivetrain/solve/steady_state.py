"""The steady state of a nominal run on the torus of its excitation phases (multi-frequency harmonic balance).

Every excitation of a nominal run is periodic in its own phase: a stage's mesh stiffness in the mesh
position of its meshes (all meshes of a stage share one mesh frequency), a magnetic spring's torque in
its shaft's angle. With ``d`` distinct frequencies ``f_1 .. f_d`` the phases ``phi_j = f_j t`` (mesh
cycles, mod 1) are coordinates on a ``d``-torus, and the steady state of the linear time-varying model
(the plant's linear model, each mesh with its own stiffness ``K_m(s)``, each spring linearised about its
rigid rotation, the PI controller as a spring ``K_i`` and a damper ``K_p`` to ground) is a function
``u = G(phi)`` on it: ``q(t) = q_static + G(f t)``. When the frequencies are incommensurate (the NREL
gearbox: 11, 74 and 466 Hz) the orbit ``f t`` fills the torus densely, so the long-time peak-to-peak of a
mesh force is ``max F(phi) - min F(phi)`` over the whole torus, a number no finite window reaches but a
torus grid does; when they have a common period the orbit is a closed curve on it and a window of that
period is the answer.

Each phase's part ``G_j`` solves ``M G_j'' + C G_j' + (K + dK_j(phi_j)) G_j = f_j(phi_j)`` with the other
phases' meshes at their average stiffness, by collocation on a grid of ``N_j`` points: the time derivative
is diagonal in Fourier, ``dK_j`` (as cell means, which keep each stiffness jump's place) and ``f_j`` are
diagonal on the grid, and GMRES solves the system preconditioned by the mean stiffness (one ``n x n`` solve
per harmonic). ``G = sum_j G_j``: the cross-response of two phases' ripples (second order in the ripple) is
left out, which is this model's error (docs/steady_state.md measures it). A mesh force is evaluated with its
exact stiffness on a grid refined along its own phase and on both sides of every jump; the other phases add
to it independently, so its extremes over the torus are sums of the extremes of 2-D tables.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal_drivetrain
>>> m = load_model("models/wind_turbine.toml")
>>> dt, gains = nominal_drivetrain(m.drivetrain, m.operating_point, m.controller)
>>> s = torus_steady_state(dt, "fast", m.operating_point.speed, (gains["kp_Nms_per_rad"], gains["ki_Nm_per_rad"]))
>>> s.frequencies  # one phase: the pair's mesh frequency [Hz]
(416.667,)
>>> round(s.force_extremes()["stage"].p2p / 35887.4, 2)  # against a 64-revolution exudyn run
1.0
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.sparse.linalg

from ..description import components as c
from ..plant.modal import modes
from ..plant.plant import resolve
from ..plant.statics import InitialState, static_state
from .order_window import as_ratio
from .periodic_start import controlled_model

HARMONICS = 32
"""Harmonics of every excitation in the grid of its phase [-]: on the wind-turbine pair 16 leave the p2p
0.16 % low, 32 and 64 agree to 0.002 %."""

MAX_MULTIPLE = 512
"""Excitations whose frequencies are whole multiples (up to this) of a common one share a torus phase [-]: the
two-stage example's meshes are 63 and 19 times 8.33 Hz, one phase of period 0.12 s."""

REFINE = 8
"""Extra points per grid interval along a mesh's own phase for its force extremes [-]."""

LOOKUP_REFINE = 64
"""Points per grid interval of the table from which a phase's state is read at arbitrary phases [-]."""

OTHER_REFINE = 2
"""Extra points per grid interval along the other phases for a mesh's force extremes [-]: their part of the
deflection is smooth there (no jump of the mesh's own stiffness)."""

CONVERGED = 0.01
"""Error estimate below which a long-time p2p counts as converged, relative to it [-] (the 1 % the tests hold
the defaults to against long references)."""

TOLERANCE = 1e-9
"""Relative residual at which GMRES stops [-]."""

_CELL_SAMPLES = 64
"""Samples of a mesh's stiffness per grid cell for its cell means [-]."""


class SteadyStateError(ValueError):
    """A steady state the torus harmonic balance cannot give (GMRES did not converge)."""


@dataclass(frozen=True)
class Extremes:
    """A mesh force's extremes over the torus [N] (``p2p = maximum - minimum``)."""

    minimum: float
    maximum: float

    @property
    def p2p(self) -> float:
        return self.maximum - self.minimum


@dataclass
class _Phase:
    """One torus phase: its frequency [Hz], and the steady state of its own excitations on its grid, shape
    ``(N, n)``: ``grid`` [rad] and ``rates`` (its time derivative) [rad/s]."""

    rate: float
    grid: np.ndarray
    rates: np.ndarray

    @property
    def points(self) -> int:
        return self.grid.shape[0]

    def refined(self, values, refine: int) -> np.ndarray:
        """The trigonometric interpolant of grid ``values`` (first axis) at ``refine`` times the grid's points."""
        n = self.points
        spectrum = np.fft.rfft(values, axis=0)
        if n % 2 == 0:
            # the Nyquist harmonic of real samples is a cosine split between +n/2 and -n/2
            spectrum[-1] *= 0.5
        padded = np.zeros((n * refine // 2 + 1, *values.shape[1:]), complex)
        padded[: spectrum.shape[0]] = spectrum
        return np.fft.irfft(padded, n * refine, axis=0) * refine

    def at(self, values, phases) -> np.ndarray:
        """Grid ``values`` (first axis) at ``phases`` [cycles]: linear between the points of the interpolant
        refined :data:`LOOKUP_REFINE` times (exact to its second derivative times ``1/(8 (N r)^2)``)."""
        fine = self.refined(values, LOOKUP_REFINE)
        m = fine.shape[0]
        x = np.mod(np.asarray(phases, float), 1.0) * m
        i = np.floor(x).astype(int) % m
        w = (x - np.floor(x)).reshape(-1, *[1] * (values.ndim - 1))
        return (1 - w) * fine[i] + w * fine[(i + 1) % m]


@dataclass
class TorusSteadyState:
    """The steady state ``q(t) = q_static + sum_j G_j(f_j t)`` of a nominal run (see the module).

    Attributes
    ----------
    names : list of str
        Coordinates (shafts, TMDs).
    phases : list
        Per torus phase its frequency ``rate`` [Hz] and ``G_j`` on its grid, shape ``(N_j, n)`` [rad]
        (``rates``: ``dG_j/dt`` there [rad/s]).
    static : InitialState
        The equilibrium with the average mesh stiffness, around which ``G`` lies.
    mesh_phase : dict
        Mesh name -> ``(phase index, sign, mesh position at t = 0)``: ``s = start + sign phi_j``.
    iterations : int
        GMRES iterations, all phases.
    integral_gain : float
        ``K_i`` of the drive's PI controller [Nm/rad].
    """

    drivetrain: c.Drivetrain
    names: list
    phases: list
    static: InitialState
    meshes: list
    mesh_phase: dict
    iterations: int
    integral_gain: float

    @property
    def frequencies(self) -> tuple:
        """``f_j`` of the torus phases, rounded to 3 decimals [Hz]."""
        return tuple(round(float(ph.rate), 3) for ph in self.phases)

    def state(self, phases=None) -> InitialState:
        """The state at torus ``phases`` [cycles] (default the start of the run, all zero) and the drives' preloads
        that keep it there."""
        phases = np.zeros(len(self.phases)) if phases is None else np.asarray(phases, float)
        u = sum((_resample(ph.grid, 0, [phi])[0] for ph, phi in zip(self.phases, phases)), np.zeros(len(self.names)))
        du = sum((_resample(ph.rates, 0, [phi])[0] for ph, phi in zip(self.phases, phases)), np.zeros(len(self.names)))
        index = {s: i for i, s in enumerate(self.names)}
        # the controller's integral counts from the start angle: its preload takes the part K_i u of the
        # start's offset from the static angle, which the model's spring to the static angle carries
        torques = {m.name: self.static.drive_torques.get(m.name, 0.0) - self.integral_gain * u[index[m.shaft]]
                   for m in self.drivetrain.of_type(c.SpeedController)}
        return InitialState({s: self.static.angles[s] + u[i] for i, s in enumerate(self.names)},
                            {s: self.static.speeds[s] + du[i] for i, s in enumerate(self.names)},
                            {**self.static.drive_torques, **torques})

    def orbit(self, time) -> tuple:
        """``q(t) - q_static`` and ``dq/dt - speeds`` along the run's orbit, shape ``(len(time), n)``
        [rad], [rad/s]."""
        time = np.atleast_1d(np.asarray(time, float))
        u = sum(ph.at(ph.grid, ph.rate * time) for ph in self.phases)
        du = sum(ph.at(ph.rates, ph.rate * time) for ph in self.phases)
        return u, du

    def _mesh(self, mesh: str):
        p = next(m for m in self.meshes if m.name == mesh)
        index = {s: i for i, s in enumerate(self.names)}
        v = p.lever_vector(index, len(self.names))
        delta0 = float(v @ np.array([self.static.angles[s] for s in self.names])) - p.backlash
        return p, v, delta0

    def _jumps(self, mesh: str) -> tuple:
        """The phases [cycles] of a mesh's stiffness jumps on its own phase and ``K_m`` on both sides of each
        [N/m] (empty without jumps)."""
        p = self._mesh(mesh)[0]
        if not p.has_jumps or mesh not in self.mesh_phase:
            return np.zeros(0), np.zeros(0)
        _, multiple, start = self.mesh_phase[mesh]
        exact = dataclasses.replace(p, transition=0.0)
        at, k = [], []
        for edge in (0.0, p.contact_ratio - 1.0):
            for cycle in range(abs(multiple)):
                for side in (-1e-9, 1e-9):
                    at.append(np.mod((edge - start + cycle) / multiple, 1.0))
                    k.append(float(exact.stiffness_at(np.mod(edge + side, 1.0))))
        return np.array(at), np.array(k)

    def _own(self, mesh: str, refine: int):
        """A mesh's stiffness, its own phase's part of the deflection and of its rate on its phase's grid refined
        ``refine`` times and at both sides of every stiffness jump [N/m], [m], [m/s]."""
        p, v, delta0 = self._mesh(mesh)
        j, multiple, start = self.mesh_phase.get(mesh, (0, 1, 0.0))
        ph = self.phases[j]
        fine = np.arange(ph.points * refine) / (ph.points * refine)
        exact = dataclasses.replace(p, transition=0.0)
        jump_at, jump_k = self._jumps(mesh)
        k = np.concatenate([np.broadcast_to(np.asarray(exact.stiffness_at(start + multiple * fine), float),
                                            fine.shape), jump_k])
        delta, rate = ph.grid @ v, ph.rates @ v
        return (j, k, delta0 + np.concatenate([ph.refined(delta, refine), _resample(delta, 0, jump_at)]),
                np.concatenate([ph.refined(rate, refine), _resample(rate, 0, jump_at)]), p.damping)

    def force_extremes(self, refine: int = REFINE) -> dict:
        """Mesh name -> :class:`Extremes` of its force over the torus [N].

        For a mesh of phase ``j`` the force is ``K(phi_j) (delta_0 + sum_i delta_i(phi_i)) + c sum_i
        delta_i'(phi_i)``: at each value of its own phase the other phases add independently, so their
        extremes add. Its own phase is sampled ``refine`` times finer than its grid and at its jumps, the others
        :data:`OTHER_REFINE` times.
        """
        out = {}
        for p in self.meshes:
            j, k, delta, rate, damping = self._own(p.name, refine)
            v = self._mesh(p.name)[1]
            high = k * delta + damping * rate
            low = high.copy()
            for i, ph in enumerate(self.phases):
                if i != j:
                    other = np.multiply.outer(k, ph.refined(ph.grid @ v, OTHER_REFINE)) \
                        + damping * ph.refined(ph.rates @ v, OTHER_REFINE)
                    high += other.max(axis=1)
                    low += other.min(axis=1)
            out[p.name] = Extremes(float(max(0.0, low.min())), float(max(0.0, high.max())))
        return out

    def window_extremes(self, mesh: str, time) -> Extremes:
        """A mesh force's extremes along the orbit at ``time`` (sorted) and at its stiffness jumps between [N]."""
        p, v, delta0 = self._mesh(mesh)
        time = np.asarray(time, float)
        at = [time]
        k = [np.asarray(dataclasses.replace(p, transition=0.0).stiffness_at(self._position(mesh, time)), float)
             * np.ones(time.size)]
        jump_at, jump_k = self._jumps(mesh)
        if jump_at.size:
            j = self.mesh_phase[mesh][0]
            rate = self.phases[j].rate
            for phi, kj in zip(jump_at, jump_k):
                first = math.ceil((time[0] * rate - phi) - 1e-12)
                cycles = np.arange(first, math.floor(time[-1] * rate - phi) + 1)
                at.append((phi + cycles) / rate)
                k.append(np.full(cycles.size, kj))
        at, k = np.concatenate(at), np.concatenate(k)
        u, du = self.orbit(at)
        force = np.maximum(0.0, k * (delta0 + u @ v) + p.damping * (du @ v))
        return Extremes(float(force.min()), float(force.max()))

    def _position(self, mesh: str, time) -> np.ndarray:
        """A mesh's position along the orbit (its rigid rotation) [mesh cycles]."""
        if mesh not in self.mesh_phase:
            return np.zeros_like(time)
        j, multiple, start = self.mesh_phase[mesh]
        return start + multiple * self.phases[j].rate * time

    def order_amplitudes(self, mesh: str, harmonics=(1, 2, 3)) -> dict:
        """Harmonic ``h`` -> the amplitude of a mesh force's harmonic ``h`` of its own frequency over all time [N]
        (sine convention, ``2 |c|``; the other phases' contributions lie at other frequencies)."""
        j, k, delta, rate, damping = self._own(mesh, 1)
        ph = self.phases[j]
        multiple = abs(self.mesh_phase.get(mesh, (0, 1, 0.0))[1])
        force = (k * delta + damping * rate)[:ph.points]
        spectrum = np.fft.fft(force) / ph.points
        return {h: float(2 * abs(spectrum[h * multiple])) for h in harmonics}


def _resample(values, axis: int, points) -> np.ndarray:
    """The trigonometric interpolant of ``values`` along ``axis`` (period 1) at ``points`` [same unit]."""
    n = values.shape[axis]
    spectrum = np.moveaxis(np.fft.fft(values, axis=axis), axis, -1) / n
    k = np.fft.fftfreq(n, 1.0 / n)
    basis = np.exp(2j * math.pi * np.outer(k, np.asarray(points, float)))
    if n % 2 == 0:
        # the Nyquist harmonic of real samples, split evenly between +n/2 and -n/2, is a cosine
        basis[n // 2] = np.cos(math.pi * n * np.asarray(points, float))
    return np.moveaxis(spectrum @ basis, -1, axis).real


def _cell_means(mesh, start: float, sign: float, points: int) -> np.ndarray:
    """``K_m`` averaged over each grid cell of a mesh's phase [N/m]: point samples would move its jumps to the
    nearest grid point (an error of the order of the cell), cell means keep each jump's share of its cell."""
    fine = (np.arange(points * _CELL_SAMPLES) + 0.5) / (points * _CELL_SAMPLES) - 0.5 / points
    k_m = np.broadcast_to(mesh.stiffness_at(start + sign * fine), fine.shape)
    return k_m.reshape(points, _CELL_SAMPLES).mean(axis=1)


def _phases(plant, drive_shaft: str, springs):
    """The torus phases as groups of commensurate excitations.

    Returns ``(bases, members)``: per phase its frequency in cycles per drive revolution (a Fraction, the
    largest common divisor of its members') and its members, ``(kind, item, multiple)`` with the member's
    frequency a signed whole ``multiple`` of the base.
    """
    ratios = plant.speed_ratios(drive_shaft)
    sources = [("mesh", p, p.cycles_per_revolution(ratios, signed=True)) for p in plant.meshes
               if not p.constant_stiffness]
    sources += [("spring", s, s.pole_pairs * ratios[s.shaft]) for s in springs]
    bases, members = [], []
    for kind, item, cycles in sources:
        if cycles == 0.0:
            continue
        ratio = as_ratio(abs(cycles), f"{kind} {item.name!r}")
        for j, base in enumerate(bases):
            joint = Fraction(math.gcd(base.numerator * ratio.denominator, ratio.numerator * base.denominator),
                             base.denominator * ratio.denominator)
            top = max([ratio] + [abs(m[2]) * base for m in members[j]])
            if top / joint <= MAX_MULTIPLE:
                members[j] = [(k, it, int(m * base / joint)) for k, it, m in members[j]]
                bases[j] = joint
                members[j].append((kind, item, int(math.copysign(ratio / joint, cycles))))
                break
        else:
            bases.append(ratio)
            members.append([(kind, item, int(math.copysign(1, cycles)))])
    return bases, members


def _points(multiples, base_hz: float, ringing_hz: float) -> int:
    """Grid points of a phase: :data:`HARMONICS` of its highest member and every harmonic up to twice the
    highest ringing mode, as a power of 2 [-]."""
    harmonics = max(HARMONICS * max(abs(m) for m in multiples), 2.0 * ringing_hz / base_hz)
    return 1 << max(3, math.ceil(math.log2(2 * harmonics)))


def torus_steady_state(drivetrain: c.Drivetrain, drive_shaft: str, speed: float, gains: tuple,
                       tolerance: float = TOLERANCE, scale: float = 1.0) -> TorusSteadyState:
    """Solve the nominal run's steady state on the torus of its excitation phases.

    Parameters
    ----------
    drivetrain : Drivetrain
        With its drive and load.
    drive_shaft : str
    speed : float
        Drive shaft speed [rad/s].
    gains : tuple
        ``(K_p [Nms/rad], K_i [Nm/rad])`` of the drive's PI controller.
    tolerance : float
        GMRES relative residual.
    scale : float
        Points per phase relative to the default of :func:`_points` (0.5 for the coarse model of the error
        estimate) [-].

    Raises
    ------
    SteadyStateError
        When GMRES does not converge (a parametric resonance, or a model far from its linear one).
    """
    static = static_state(drivetrain.with_constant_stiffness(), drive_shaft, speed)
    model = controlled_model(drivetrain, drive_shaft, gains)
    names, stiffness, damping = model.names, model.stiffness, model.damping
    n = len(names)
    index = {s: i for i, s in enumerate(names)}
    ki = gains[1]
    found = modes(model)
    ringing = found.natural_frequencies[(found.damping_ratios < 1.0) & (found.natural_frequencies > 0)]
    ringing_hz = float(np.max(ringing, initial=0.0))
    plant = resolve(drivetrain)
    q0 = np.array([static.angles[s] for s in names])
    bases, members = _phases(plant, drive_shaft, drivetrain.of_type(c.MagneticSpring))
    phases, mesh_phase, iterations = [], {}, 0
    for j, (base, group) in enumerate(zip(bases, members)):
        rate = float(base) * speed / (2 * math.pi)
        points = max(8, int(_points([m for _, _, m in group], rate, ringing_hz) * scale))
        phi = np.arange(points) / points
        terms = []
        for kind, item, multiple in group:
            if kind == "mesh":
                start = float(item.mesh_position(static.angles))
                mesh_phase[item.name] = (j, multiple, start)
                v = item.lever_vector(index, n)
                delta0 = float(v @ q0) - item.backlash
                if delta0 > 0.0:
                    ripple = _cell_means(dataclasses.replace(item, transition=0.0), start, multiple, points) \
                        - item.k_ave
                    terms.append((v, ripple, -ripple * delta0))
            else:
                beta = item.pole_pairs * static.angles[item.shaft] + item.phase + 2 * math.pi * multiple * phi
                v = np.zeros(n)
                v[index[item.shaft]] = 1.0
                # A sin(beta + n u) ~ A sin(beta) + A n cos(beta) u: the second part is a stiffness -A n cos(beta)
                terms.append((v, -item.amplitude * item.pole_pairs * np.cos(beta), item.amplitude * np.sin(beta)))
        grid, used = _solve_phase(terms, rate, points, model.mass, damping, stiffness, tolerance, drivetrain.name)
        iterations += used
        omega = 2 * math.pi * rate * np.fft.fftfreq(points, 1.0 / points)
        rates = np.fft.ifft(1j * omega[:, None] * np.fft.fft(grid, axis=0), axis=0).real
        phases.append(_Phase(rate, grid, rates))
    return TorusSteadyState(drivetrain, names, phases, static, list(plant.meshes), mesh_phase, iterations, ki)


def _solve_phase(terms, rate, points, mass, damping, stiffness, tolerance, name) -> tuple:
    """``G_j`` on a phase's grid of ``points``, shape ``(points, n)`` [rad], and the GMRES iterations."""
    n = mass.shape[0]
    omega = 2 * math.pi * rate * np.fft.fftfreq(points, 1.0 / points)
    inverse = np.linalg.inv(stiffness[None] - (omega**2)[:, None, None] * mass[None]
                            + 1j * omega[:, None, None] * damping[None])

    def solve_mean(y):
        return np.fft.ifft(np.einsum("kij,kj->ki", inverse, np.fft.fft(y, axis=0)), axis=0).real

    def parametric(u):
        out = np.zeros_like(u)
        for v, ripple, _ in terms:
            out += (ripple * (u @ v))[:, None] * v
        return out

    forcing = np.zeros((points, n))
    for v, _, f in terms:
        forcing += f[:, None] * v
    if not terms:
        return forcing, 0
    operator = scipy.sparse.linalg.LinearOperator(
        (forcing.size, forcing.size), matvec=lambda y: y + parametric(solve_mean(y.reshape(forcing.shape))).ravel())
    iterations = 0

    def count(_):
        nonlocal iterations
        iterations += 1

    y, info = scipy.sparse.linalg.gmres(operator, forcing.ravel(), rtol=tolerance, atol=0.0, restart=20,
                                        maxiter=20, callback=count, callback_type="pr_norm")
    if info != 0:
        raise SteadyStateError(f"drivetrain {name!r}: the torus harmonic balance did not converge in {iterations} "
                               "GMRES iterations (a parametric resonance?)")
    return solve_mean(y.reshape(forcing.shape)), iterations


def steady_metrics(steady: TorusSteadyState, result, coarse: TorusSteadyState | None = None) -> dict:
    """Mesh name -> the long-time extremes of its force from a run ``result`` that started on the torus.

    The run (exudyn, the integrator of record) sees a window of the orbit; the torus model sees the whole torus
    and the same window. The window under-reads the torus by the model's deficit (``sup - window`` at the
    maximum, ``window - inf`` at the minimum), so the estimate adds that deficit to each of the run's extremes.
    Its error estimate (``error_N``) is the model's error at the window's extremes (run against model, both
    ends), taken as its error at the torus's, plus the change of the model's p2p from ``coarse`` (half the
    points per phase) to ``steady``.

    Returns
    -------
    dict
        ``p2p_N, max_N, min_N, error_N, window_p2p_N, model_p2p_N, model_window_p2p_N`` [N],
        ``converged`` (error below :data:`CONVERGED` of the p2p) and ``harmonic_amplitudes_N`` (harmonic of the
        mesh frequency -> the model's amplitude over all time [N], :meth:`TorusSteadyState.order_amplitudes`).
    """
    torus = steady.force_extremes()
    rough = coarse.force_extremes() if coarse is not None else torus
    window_time = result.time[result.in_window()]
    out = {}
    for p in result.meshes:
        run = result.metrics(p.name, orders=[])
        run_min, run_max = run["contact_force_min_N"], run["contact_force_max_N"]
        model = steady.window_extremes(p.name, window_time)
        whole = torus[p.name]
        high = run_max + max(0.0, whole.maximum - model.maximum)
        low = max(0.0, run_min - max(0.0, model.minimum - whole.minimum))
        # the model's error at the window's extremes, taken as its error at the torus's
        error = abs(run_max - model.maximum) + abs(run_min - model.minimum) + abs(whole.p2p - rough[p.name].p2p)
        out[p.name] = {"p2p_N": high - low, "max_N": high, "min_N": low, "error_N": error,
                       "window_p2p_N": run_max - run_min, "model_p2p_N": whole.p2p,
                       "model_window_p2p_N": model.p2p, "converged": bool(error <= CONVERGED * (high - low)),
                       "harmonic_amplitudes_N": {str(h): a for h, a in steady.order_amplitudes(p.name).items()}}
    return out
