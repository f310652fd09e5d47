"""Simulation results: numpy arrays, metrics over the evaluation window, files and plots.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal
>>> m = load_model("models/wind_turbine.toml")
>>> r = nominal(m.drivetrain, m.operating_point, m.controller)
>>> sorted(r.metrics())[2:5]
['contact_force_max_N', 'contact_force_mean_N', 'contact_force_min_N']
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field

import numpy as np

from ..description import components as c
from ...files import write_json
from .bearing_results import bearing_metrics
from ..plant.gear_pair import MeshParameters
from ..plant.plant import resolve
from ..files.result_files import load_result, save_result
from ...signals.extremes import vertex_extremes


def _names(names) -> str:
    """Names joined, a run of names that differ only in a trailing number 1, 2, 3 written once as
    ``name1-3``.

    >>> _names(["s1.sun-planet1", "s1.ring-planet1", "s1.sun-planet2", "s1.ring-planet2", "stage3", "a5", "a7"])
    's1.sun-planet1-2, s1.ring-planet1-2, stage3, a5, a7'
    """
    numbered = {}
    for name in names:
        stem, number = re.fullmatch(r"(.*?)(\d*)", name).groups()
        numbered.setdefault(stem, []).append(number)
    parts = []
    for stem, numbers in numbered.items():
        values = [int(n) for n in numbers] if all(numbers) else None
        if values and len(values) > 1 and values == list(range(values[0], values[0] + len(values))):
            parts.append(f"{stem}{values[0]}-{values[-1]}")
        else:
            parts += [stem + n for n in numbers]
    return ", ".join(parts)


def unresolved_orders(meshes: dict) -> str | None:
    """One line for all the meshes of a run whose order analysis failed, or None: the order shaft,
    the meshes, the reasons, and the shafts on which their orders are whole (of a single mesh its
    own message).

    Parameters
    ----------
    meshes : dict
        Mesh name -> :meth:`Result.metrics` (the ``meshes`` of :meth:`Result.summary`).

    Examples
    --------
    >>> bad = {"order_shaft": "gen", "order_analysis_error": "mesh 'a': no order analysis on shaft 'gen': "
    ...        "orders [0.5, 1, 1.5] do not all complete whole cycles within 2 revolutions"}
    >>> unresolved_orders({"a": dict(bad, order_whole_shaft="c1"), "b": dict(bad, order_whole_shaft="c1"),
    ...                    "c": {"order_amplitudes_N": {"24": 1.0}}})
    "no order analysis on shaft 'gen' for 2 of 3 meshes (a, b): orders do not all complete whole cycles within 2 \
revolutions; they are whole on shaft 'c1' (a, b): see --order-shaft"
    """
    failed = {name: m for name, m in meshes.items() if m.get("order_analysis_error")}
    if len(failed) < 2:  # a mesh's own message names it, its reason and its whole shaft
        return next((m["order_analysis_error"] for m in failed.values()), None)
    shaft = next(iter(failed.values()))["order_shaft"]
    # the reason without the mesh, the shaft and the orders, which differ from mesh to mesh
    reasons = dict.fromkeys(re.sub(r"orders \[[^]]*\] ", "orders ", m["order_analysis_error"].split(": ", 2)[-1]
                                   .split("; on shaft")[0]) for m in failed.values())
    whole = {}
    for name, m in failed.items():
        if m.get("order_whole_shaft"):
            whole.setdefault(m["order_whole_shaft"], []).append(name)
    line = (f"no order analysis on shaft {shaft!r} for {len(failed)} of {len(meshes)} "
            f"mesh{'es' * (len(meshes) != 1)} ({_names(failed)}): {'; '.join(reasons)}")
    if whole:
        line += "; they are whole on " + ", ".join(f"shaft {s!r} ({_names(names)})" for s, names in whole.items())
        line += ": see --order-shaft"
    return line


STORED = ("all", "window", "metrics")
"""What :meth:`Result.save` can keep in an NPZ."""

SAMPLES_PER_MESH_PERIOD = 24
"""Samples [-] that a thinned-out result keeps in a period of its fastest mesh: a smooth curve in a plot."""

SIDE_SAMPLES = 3
"""Samples [-] kept on each side of a stiffness jump, a loss of contact or an extremum."""


@dataclass
class Result:
    """Time histories of one scenario run.

    Attributes
    ----------
    scenario : str
        ``"nominal"`` or ``"runup"``.
    time : ndarray
        [s]
    angles, speeds : dict of ndarray
        Per shaft (and TMD) [rad], [rad/s].
    meshes : list of MeshParameters
    contact_force : dict of ndarray
        Per mesh [N].
    transmission_error : dict of ndarray
        ``rb_b theta_b - rb_a theta_a`` per mesh (paper eq. 1) [m].
    transmitted_torque : dict of ndarray
        Mesh torque on the driven gear ``rb_b F`` [Nm].
    drive_torque : dict of ndarray
        Torque of each motor or speed source on its shaft [Nm].
    load_torque : dict of ndarray
        Braking torque of each load [Nm].
    absorber_torque : dict of ndarray
        Per shaft: sum of the magnetic spring torques, plus the TMD reaction [Nm].
    drive_shaft : str
    window : (float, float)
        Evaluation window [s].
    settings : dict
        Step, gains, operating point, solve time and the like (JSON-ready).
    initial : InitialState, optional
        The state the run started from (a nominal run stores its window only, so ``time[0]``
        is the window's start, not 0).
    bearing_force : dict
        Per bearing and magnetic-spring coupling, the force histories on the housing (the 6-DOF
        level, see :mod:`~pbmva_exudyn.drivetrain.results.bearing_results`); empty at the torsional level.
    saved_metrics : dict, optional
        Mesh name -> :meth:`metrics`, of a result whose histories were thinned out
        (:meth:`decimated`): its metrics are those of the full histories, kept, since its
        samples are no longer evenly spaced for the order analysis and the parabola vertices.
    """

    scenario: str
    drivetrain: c.Drivetrain
    time: np.ndarray
    angles: dict
    speeds: dict
    meshes: list
    contact_force: dict
    transmission_error: dict
    transmitted_torque: dict
    drive_torque: dict
    load_torque: dict
    absorber_torque: dict
    drive_shaft: str
    window: tuple
    settings: dict = field(default_factory=dict)
    initial: object = None
    bearing_force: dict = field(default_factory=dict)
    saved_metrics: dict | None = None

    @classmethod
    def from_raw(cls, raw, system, scenario, drive_shaft, window, settings) -> Result:
        """Derive forces and torques from a :class:`~pbmva_exudyn.drivetrain.build.builder.RawSolution`."""
        dt: c.Drivetrain = system.drivetrain
        t, q, w = raw.time, raw.angles, raw.speeds
        force, te, torque = {}, {}, {}
        for p in system.meshes:
            force[p.name] = p.contact_force(q, w)
            te[p.name] = -p.line_of_action(q)
            torque[p.name] = p.driven_radius * force[p.name]
        drive = dict(raw.source_torques)
        for m in dt.of_type(c.SpeedController):
            drive[m.name] = m.torque(t, q[m.shaft], w[m.shaft], m.gains(system.plant.reflected_inertia(m.shaft)),
                                     system.initial.drive_torques.get(m.name, 0.0), system.initial.angles[m.shaft])
        loads = {ld.name: ld.at(t) for ld in dt.of_type(c.LoadTorque)}
        absorber = {}
        for s in dt.of_type(c.MagneticSpring):
            absorber[s.shaft] = absorber.get(s.shaft, 0.0) + s.torque(q[s.shaft])
        for a in dt.of_type(c.ActiveRippleCancellation):
            drive[a.name] = a.torque(q[a.shaft], w[a.shaft])
        for d in dt.of_type(c.TunedMassDamper):
            reaction = d.stiffness * (q[d.name] - q[d.shaft]) + d.damping * (w[d.name] - w[d.shaft])
            absorber[d.shaft] = absorber.get(d.shaft, 0.0) + reaction
        settings = dict(settings, steps=raw.steps, solve_time_s=raw.solve_time)
        return cls(scenario, dt, t, q, w, list(system.meshes), force, te, torque, drive, loads, absorber,
                   drive_shaft, tuple(window), settings, system.initial, system.bearing_forces(raw))

    @property
    def mesh(self) -> MeshParameters:
        """The first mesh (the only one of a single pair)."""
        return self.meshes[0]

    def in_window(self) -> np.ndarray:
        """Boolean mask of the samples in the evaluation window."""
        t0, t1 = self.window
        return (self.time >= t0 - 1e-12) & (self.time <= t1 + 1e-12)

    def _analysis_samples(self) -> np.ndarray:
        """Mask of the samples the order analysis reads: the window, from ``analysis_start_s``."""
        start = min(self.window[0], self.settings.get("analysis_start_s", self.window[0]))
        return (self.time >= start - 1e-12) & (self.time <= self.window[1] + 1e-12)

    def _smooth(self, p, k, force) -> np.ndarray:
        """Samples where a mesh's force is smooth: in contact and clear of the stiffness ramps."""
        smooth = force > 0.0
        if not p.has_jumps or force.size < 2:
            return smooth
        position = p.mesh_position({s: self.angles[s][k] for s in p.shafts})
        margin = 0.5 * p.transition + 1.5 * float(np.max(np.abs(np.diff(position))))
        s = np.mod(position, 1.0)
        clear = (np.abs(s - (p.contact_ratio - 1.0)) > margin) & (s > margin) & (1.0 - s > margin)
        return smooth & clear

    def switch_forces(self, mesh: str | None = None) -> np.ndarray:
        """Contact force on both sides of the stiffness jumps inside the window [N]
        (see :meth:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters.switch_forces`)."""
        p = next(m for m in self.meshes if m.name == (mesh or self.mesh.name))
        k = self.in_window()
        return p.switch_forces(self.time[k], {s: self.angles[s][k] for s in p.shafts},
                               {s: self.speeds[s][k] for s in p.shafts})

    def contact_loss_fraction(self, mesh: str | None = None) -> float:
        """Share of the window with the teeth apart (F = 0) [-]."""
        f = self.contact_force[mesh or self.mesh.name][self.in_window()]
        return float(np.mean(f <= 0.0))

    def order_amplitudes(self, signal, orders, shaft: str | None = None):
        """Amplitudes and phases of ``orders`` of a windowed signal in a shaft's angle domain.

        Returns
        -------
        OrderSpectrum
            Sine convention: the signal holds ``amplitude sin(order theta + phase)``.
        """
        from ...signals.order_analysis import order_amplitudes

        k = self._analysis_samples()
        shaft = shaft or self.drive_shaft
        return order_amplitudes(self.time[k], np.asarray(signal)[k], self.angles[shaft][k], orders)

    def metrics(self, mesh: str | None = None, orders=None) -> dict:
        """Window metrics of the contact force and transmitted torque (JSON-ready, SI units); of a
        decimated result (:meth:`decimated`) those of its full histories. A nominal run adds the
        amplitudes of ``orders`` (by default the mesh's), and no order analysis for ``orders=()``
        (a caller that makes its own: each analysis is about 8 % of a design evaluation's CPU)."""
        name = mesh or self.mesh.name
        if self.saved_metrics is not None and orders is None:
            return dict(self.saved_metrics[name])
        k = self.in_window()
        f, tq = self.contact_force[name][k], self.transmitted_torque[name][k]
        p = next(m for m in self.meshes if m.name == name)
        extremes = np.concatenate([f, self.switch_forces(name), vertex_extremes(f, self._smooth(p, k, f))])
        p2p = float(np.ptp(extremes))
        out = {
            "contact_force_mean_N": float(f.mean()), "contact_force_p2p_N": p2p,
            "contact_force_rms_N": float(np.sqrt(np.mean((f - f.mean()) ** 2))),
            "contact_force_min_N": float(extremes.min()), "contact_force_max_N": float(extremes.max()),
            "contact_force_p2p_sampled_N": float(np.ptp(f)),
            "transmitted_torque_mean_Nm": float(tq.mean()), "transmitted_torque_p2p_Nm": p.driven_radius * p2p,
            "transmission_error_p2p_m": float(np.ptp(self.transmission_error[name][k])),
            "contact_loss_fraction": self.contact_loss_fraction(name),
            # the axial force follows the contact force (torsional model: it has no equation of its own)
            "axial_force_mean_N": float(p.axial_force(f.mean())), "axial_force_p2p_N": float(p.axial_force(p2p)),
        }
        steady = self.settings.get("steady_state", {}).get(name)
        if steady:
            # a quasi-periodic run: the long-time extremes over its torus (solve/steady_state.py), not the window's
            out.update(contact_force_p2p_window_N=p2p, contact_force_p2p_N=steady["p2p_N"],
                       contact_force_min_N=steady["min_N"], contact_force_max_N=steady["max_N"],
                       contact_force_p2p_error_N=steady["error_N"], p2p_converged=steady["converged"],
                       transmitted_torque_p2p_Nm=p.driven_radius * steady["p2p_N"],
                       axial_force_p2p_N=float(p.axial_force(steady["p2p_N"])))
        if self.scenario == "nominal" and (orders is None or len(orders)):
            shaft = self.order_shaft()
            orders = self.default_orders(name) if orders is None else orders
            out["order_shaft"] = shaft
            out["order_amplitudes_N"] = None
            try:
                spectrum = self.order_amplitudes(self.contact_force[name], orders, shaft)
            except ValueError as err:
                whole = self._whole_order_shaft(p)
                out["order_analysis_error"] = (f"mesh {name!r}: no order analysis on shaft {shaft!r}: {err}"
                                               + (f"; on shaft {whole!r} they are whole (--order-shaft {whole})"
                                                  if whole else ""))
                out["order_whole_shaft"] = whole
            else:
                out["order_amplitudes_N"] = {f"{o:g}": float(a) for o, a in zip(spectrum.orders, spectrum.amplitude)}
            if steady and "order_analysis_error" in out and out.get("order_whole_shaft") and orders == \
                    self.default_orders(name):
                # the torus gives the orders over all time, counted on the shaft where they are whole
                whole = out.pop("order_whole_shaft")
                cycles = p.cycles_per_revolution(resolve(self.drivetrain).speed_ratios(whole))
                del out["order_analysis_error"]
                out.update(order_shaft=whole, order_amplitudes_N={
                    f"{round(cycles * int(h)):g}": a for h, a in steady["harmonic_amplitudes_N"].items()})
        return out

    def _whole_order_shaft(self, p) -> str | None:
        """The first shaft on which a mesh's orders are whole numbers (advice for an unresolved
        order analysis), or None."""
        plant = resolve(self.drivetrain)
        cycles = {s: p.cycles_per_revolution(plant.speed_ratios(s)) for s in plant.shafts if s != self.order_shaft()}
        return next((s for s, n in cycles.items() if abs(n - round(n)) < 1e-9 * max(1.0, n)), None)

    def order_shaft(self) -> str:
        """Shaft whose revolutions count the orders: the one the run was asked for
        (``settings["order_shaft"]``), by default the drive shaft."""
        return self.settings.get("order_shaft") or self.drive_shaft

    def default_orders(self, mesh: str | None = None) -> list:
        """The first three harmonics of a mesh, in orders of :meth:`order_shaft` [-]."""
        p = next(m for m in self.meshes if m.name == (mesh or self.mesh.name))
        first = p.cycles_per_revolution(resolve(self.drivetrain).speed_ratios(self.order_shaft()))
        return [round(first * k, 9) for k in (1, 2, 3)]

    def essential_samples(self, every: int) -> np.ndarray:
        """Mask of the samples a thinned-out copy keeps: every ``every``-th of the analysed window
        (:meth:`_analysis_samples`) and its last, and, of every mesh, each sample near a stiffness
        jump or a loss of contact (both sides of the jump, with the three samples before the ramp
        that :meth:`switch_forces` extrapolates from) and the largest and smallest contact force
        with their neighbours, so that the kept samples hold the sampled extremes of the window."""
        k = self._analysis_samples()
        index = np.flatnonzero(k)
        keep = np.zeros(self.time.size, dtype=bool)
        keep[index[::every]] = True
        keep[index[-1]] = True
        for p in self.meshes:
            f = self.contact_force[p.name][k]
            rough = ~self._smooth(p, k, f)
            extremum = np.zeros_like(rough)
            extremum[[np.argmax(f), np.argmin(f)]] = True
            near = np.convolve((rough | extremum).astype(float), np.ones(2 * SIDE_SAMPLES + 1), "same") > 0
            keep[index[near]] = True
        return keep

    def decimated(self, every: int) -> Result:
        """A copy with the samples of :meth:`essential_samples` only and this result's metrics kept
        (:attr:`saved_metrics`): what ``save(path, keep="window")`` writes.

        Parameters
        ----------
        every : int
            Keep every ``every``-th sample of the window besides the essential ones [-], >= 1.
        """
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise ValueError(f"every = {every!r}: must be a whole number >= 1")
        keep = self.essential_samples(int(every))

        def cut(histories):
            return {name: np.broadcast_to(v, self.time.shape)[keep] for name, v in histories.items()}

        return dataclasses.replace(
            self, time=self.time[keep], angles=cut(self.angles), speeds=cut(self.speeds),
            contact_force=cut(self.contact_force), transmission_error=cut(self.transmission_error),
            transmitted_torque=cut(self.transmitted_torque), drive_torque=cut(self.drive_torque),
            load_torque=cut(self.load_torque), absorber_torque=cut(self.absorber_torque),
            bearing_force={name: cut(parts) for name, parts in self.bearing_force.items()},
            saved_metrics=self.mesh_metrics())

    def plot_every(self) -> int:
        """The thinning of ``save(path, keep="window")`` by default: every n-th sample such that
        at least :data:`SAMPLES_PER_MESH_PERIOD` remain in a period of the fastest mesh [-]."""
        k = self._analysis_samples()
        step = float(np.mean(np.diff(self.time[k]))) if k.sum() > 1 else 0.0
        fastest = max(abs(self.mesh_frequency(p.name)) for p in self.meshes) if self.scenario == "nominal" else 0.0
        if not (step > 0 and fastest > 0):
            return 1
        return max(1, int(1.0 / (fastest * step * SAMPLES_PER_MESH_PERIOD)))

    def mesh_frequency(self, mesh: str | None = None) -> float:
        """Mean first mesh-order frequency of a mesh (default the first) in the evaluation window [Hz]."""
        k = self.in_window()
        return self.default_orders(mesh)[0] * float(np.mean(self.speeds[self.order_shaft()][k])) / (2 * np.pi)

    def mesh_metrics(self) -> dict:
        """:meth:`metrics` of every mesh, by name."""
        return {p.name: self.metrics(p.name) for p in self.meshes}

    def power_balance(self) -> dict:
        """Mean powers over the window [W].

        ``drive_in + parametric = load_out + dissipated + stored`` holds for an exact
        solution. ``parametric`` is the work of the stiffness variation ``(1/2) dK/dt delta^2``:
        the mesh force acts along the line of action only (as in the paper), so a stiffness
        that changes with the mesh phase feeds energy into the vibration that no drive
        torque supplies. ``stored`` is the change of kinetic and elastic energy.
        """
        k = self.in_window()
        t = self.time[k]
        duration = t[-1] - t[0]

        def mean(x):
            return float(np.trapezoid(np.broadcast_to(x, self.time.shape)[k], t) / duration)

        def change(x):
            return float((x[k][-1] - x[k][0]) / duration)

        dt, q, w = self.drivetrain, self.angles, self.speeds
        drive = sum(mean(self.drive_torque[d.name] * w[d.shaft])
                    for d in dt.of_type(c.SpeedController, c.SpeedSource, c.ActiveRippleCancellation))
        drive += sum(mean(s.torque(q[s.shaft]) * w[s.shaft]) for s in dt.of_type(c.MagneticSpring))
        load = sum(mean(self.load_torque[ld.name] * w[ld.shaft]) for ld in dt.of_type(c.LoadTorque))
        dissipated = parametric = stored = 0.0
        for p in self.meshes:
            rate = p.deflection_rate(w)
            delta = p.deflection(q)
            contact = self.contact_force[p.name] > 0
            stiffness = p.stiffness_at(p.mesh_position(q))
            elastic = np.where(contact, 0.5 * stiffness * delta**2, 0.0)
            dissipated += mean(np.where(contact, p.damping * rate**2, 0.0))
            parametric += change(elastic) - mean(np.where(contact, stiffness * delta * rate, 0.0))
            stored += change(elastic)
        for s in dt.of_type(c.ShaftSpring):
            dissipated += mean(s.damping * (w[s.shaft_a] - w[s.shaft_b]) ** 2)
            stored += change(0.5 * s.stiffness * (q[s.shaft_a] - q[s.shaft_b]) ** 2)
        for d in dt.of_type(c.TunedMassDamper):
            dissipated += mean(d.damping * (w[d.name] - w[d.shaft]) ** 2)
            stored += change(0.5 * d.stiffness * (q[d.name] - q[d.shaft]) ** 2 + 0.5 * d.inertia * w[d.name] ** 2)
        stored += sum(change(0.5 * resolve(dt).inertias[s] * w[s] ** 2) for s in dt.shafts)
        return {"drive_in_W": drive, "parametric_W": parametric, "load_out_W": load,
                "dissipated_W": dissipated, "stored_W": stored}

    def summary(self) -> dict:
        """Metrics plus the run's settings, as written to the JSON summary."""
        meshes = self.mesh_metrics()
        return {"scenario": self.scenario, "model": self.drivetrain.name, **meshes[self.mesh.name],
                "meshes": meshes, "window_s": list(self.window), **bearing_metrics(self), **self.settings}

    def arrays(self) -> dict:
        """Flat dict of every time history, keyed ``kind/name`` (as in the NPZ file)."""
        out = {"time": self.time}
        for kind in ("angles", "speeds", "contact_force", "transmission_error", "transmitted_torque",
                     "drive_torque", "load_torque", "absorber_torque"):
            for name, values in getattr(self, kind).items():
                out[f"{kind}/{name}"] = np.broadcast_to(values, self.time.shape)
        for name, parts in self.bearing_force.items():
            for part, values in parts.items():
                out[f"bearing_force/{name}/{part}"] = values
        return out

    def save_json(self, path):
        """:meth:`summary` to JSON (atomic write)."""
        write_json(path, self.summary())

    def save(self, path, keep: str = "all", every: int | None = None):
        """Save the result to reload it (atomic write; no pickle): see
        :mod:`~pbmva_exudyn.drivetrain.files.result_files` and ``docs/result_files.md``.

        Parameters
        ----------
        path : str or Path
            An NPZ with a JSON header (scenario, window, settings, the metrics of every mesh, the
            drivetrain description and its hash, the resolved meshes' ramp widths, versions). A
            path ending in ``.json`` writes the header alone, a few kB: the regression format,
            what ``pbmva check`` and :func:`~pbmva_exudyn.testing.assert_matches` compare.
        keep : {"all", "window", "metrics"}
            What the NPZ holds besides the header: every time history (``"all"``); the analysed
            window thinned out by :meth:`decimated` (``"window"``: every ``every``-th sample,
            both sides of every stiffness jump and every extremum, the metrics kept); or none
            (``"metrics"``).
        every : int, optional
            The thinning of ``keep="window"``, default :meth:`plot_every`.

        Example
        -------
        >>> import os, tempfile
        >>> from pbmva_exudyn.drivetrain.files.model_file import load_model
        >>> from pbmva_exudyn.drivetrain.solve.scenarios import nominal
        >>> m = load_model("wind_turbine")
        >>> r = nominal(m.drivetrain, m.operating_point, m.controller)
        >>> folder = tempfile.mkdtemp()
        >>> for keep in ("all", "window", "metrics"):
        ...     r.save(f"{folder}/{keep}.npz", keep=keep)
        >>> Result.load(f"{folder}/all.npz").metrics() == r.metrics() == Result.load(f"{folder}/window.npz").metrics()
        True
        >>> size = {keep: os.path.getsize(f"{folder}/{keep}.npz") for keep in ("all", "window", "metrics")}
        >>> size["metrics"] < size["window"] < size["all"]
        True
        """
        if keep not in STORED:
            raise ValueError(f"keep = {keep!r}: none of {', '.join(STORED)}")
        if keep == "window":
            save_result(self.decimated(self.plot_every() if every is None else every), path)
        else:
            save_result(self, path, arrays=keep == "all")

    @classmethod
    def load(cls, path) -> Result:
        """A result saved by :meth:`save` (an NPZ).

        Raises
        ------
        ValueError
            Naming the file, the key and the format version, for a file this version cannot read.
        """
        return cls(**load_result(path))

    def plot(self, path=None, ax=None, signal: str = "contact_force", label: str | None = None,
             mesh: str | None = None):
        """Time series of a signal (contact force by default, paper Fig. 5) of ``mesh``, or of every
        mesh in a panel each when the result has several and none is named.

        For a run-up the x axis is the drive-shaft speed [rpm] as well as the time.
        """
        from .plots import plot_meshes, plot_time_series

        if mesh is None and len(self.meshes) > 1 and ax is None:
            return plot_meshes(self, path=path, signal=signal)
        return plot_time_series(self, path=path, ax=ax, signal=signal, label=label, mesh=mesh)
