"""The ``pbmva`` command line's options: one parser with a subparser per command, the tool's
one-line argparse errors, and help texts built from the live defaults.
"""

from __future__ import annotations

import argparse
import difflib
import functools
import logging
import math
import os

from .version import __version__

EXIT_INPUT = 2
"""Exit status of a bad input."""


class _Recorded:
    """Mixin of every option's action: the options given on the command line are recorded in
    ``args.given`` (dest -> the option as typed), so that a check can tell a value given from a default."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        namespace.given = {**getattr(namespace, "given", {}), self.dest: option_string}


@functools.cache
def _recorded(action_class):
    return type(action_class.__name__, (_Recorded, action_class), {})


class Parser(argparse.ArgumentParser):
    """argparse with the tool's one-line errors: ``pbmva: error: ...``, exit status 2, no usage block.

    An unknown option is reported by the command it was given to, with the closest option it has;
    an option given where the others take its effect away (:meth:`Parser.no_effect`) is refused, naming both.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.rules = []

    def error(self, message):
        self.exit(EXIT_INPUT, f"pbmva: error: {message} (see `{self.prog} --help`)\n")

    def no_effect(self, dest, when, reason):
        """Refuse the option of ``dest`` if given while ``when(args)`` returns the text that names the
        options which take its effect away (``"with --scenario runup"``), for the ``reason`` said."""
        self.rules.append((dest, when, reason))

    def parse_known_args(self, args=None, namespace=None):
        for action in self._actions:
            if action.option_strings and not isinstance(action, _Recorded):
                action.__class__ = _recorded(type(action))
        return super().parse_known_args(args, namespace)

    def parse_args(self, args=None, namespace=None):
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            commands = next((a.choices for a in self._actions if isinstance(a, argparse._SubParsersAction)), {})
            command = commands.get(getattr(parsed, "command", None), self)
            command.error(command._unrecognized(extras))
        return parsed

    def unused(self, args):
        """The one-line problem of the first option of ``args`` given where it has no effect, or None."""
        given = getattr(args, "given", {})
        for dest, when, reason in self.rules:
            others = when(args) if dest in given else None
            if others:
                value = getattr(args, dest)
                shown = "" if isinstance(value, bool) else f" {value!r}"
                return (f"{given[dest]}{shown} has no effect {others}: {reason}; leave it out "
                        f"(see `{self.prog} --help`)")
        return None

    def _unrecognized(self, extras):
        known = [s for action in self._actions for s in action.option_strings]
        close = [m for e in extras if e.startswith("-") for m in difflib.get_close_matches(e.split("=")[0], known, 1)]
        hint = f"; did you mean {' or '.join(dict.fromkeys(close))}?" if close else ""
        return f"unrecognized arguments: {' '.join(extras)}{hint}"

    def _get_values(self, action, arg_strings):
        # argparse drops a value "--" (``--speed=--``) and hands the option an empty list, which
        # no type check sees
        if action.nargs is None and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings) or action.metavar}: expected one argument")
        return super()._get_values(action, arg_strings)


def number(kind=float, low=0, strict=True):
    """argparse type: a finite number of ``kind`` above ``low`` (``>= low`` unless ``strict``).

    nan and inf are refused here, naming the option: past this point they would reach the
    solver and come back as a solver failure, or overflow somewhere.
    """
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'a whole' if kind is int else 'a'} number") from None
        if isinstance(value, float) and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
        if not (value > low if strict else value >= low):
            raise argparse.ArgumentTypeError(f"must be {'>' if strict else '>='} {low}, got {text}")
        return value
    return parse


class NonNegative(argparse.Action):
    """Store a finite value >= 0 of an option whose ``type`` converts it (argparse's own message when it
    is no number of that type)."""

    def __call__(self, parser, namespace, value, option_string=None):
        if not (math.isfinite(value) and value >= 0):
            raise argparse.ArgumentError(self, f"must be a finite number >= 0, got {value:g}")
        setattr(namespace, self.dest, value)


WORKER_CAP = 4 * (os.cpu_count() or 1)
"""Most worker processes the command line starts: 4 per CPU (more only compete for the CPUs)."""


def workers_arg(q, help_text):
    """--workers on the parser ``q``: a whole number, from 1 to :data:`WORKER_CAP` (checked before the run,
    as ``workers = N`` like the library's own check)."""
    q.add_argument("--workers", type=int, default=None, help=f"{help_text} (1 to {WORKER_CAP}, 4 per CPU)")
    q.add_argument("--executor", default="process", choices=("process", "dask"),
                   help="where the simulations run: a process pool on this machine (default) or a dask cluster "
                   "(the 'cluster' extra): --scheduler's, or a LocalCluster of --workers processes")
    q.add_argument("--scheduler", metavar="ADDRESS", help="--executor dask: the tcp://host:port of a running dask "
                   "scheduler (checked before the study starts; default: a LocalCluster of --workers processes)")
    q.no_effect("workers", lambda a: "with --scheduler" if a.scheduler else None,
                "the cluster at --scheduler has its workers")


def step_help():
    """--step's help: the default rule of ``choose_step``, with the numbers it uses."""
    from .drivetrain.solve.scenarios import MODE_CUTOFF
    from .drivetrain.description.settings import SolverSettings

    s = SolverSettings()
    return (f"fixed time step [s]. Default: {s.steps_per_period} steps per period of mesh harmonic "
            f"{s.mesh_harmonics} at the top speed (nominal, or the run-up's end) or {s.steps_per_mode_period} per "
            f"period of the highest natural frequency up to {MODE_CUTOFF:g} times that harmonic, whichever step is "
            "smaller (a run-up shortens it to end its ramp on a step); a given step must leave 20 steps per period "
            f"of that mode. The stiffness jumps are simulated as ramps {s.ramp_steps:g} steps wide")


def verbosity_args(parser, default):
    """--quiet / --verbose, on the top parser (``default`` INFO) and on every command (``default``
    SUPPRESS, so that a command's parser leaves the top parser's value alone)."""
    g = parser.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", dest="log_level", action="store_const", const=logging.WARNING, default=default,
                   help="only the command's output, warnings and errors: no progress bars, no info lines")
    g.add_argument("-v", "--verbose", dest="log_level", action="store_const", const=logging.DEBUG, default=default,
                   help="debug messages too, and the traceback of an error")


def build_parser(commands: dict) -> Parser:
    """The ``pbmva`` argument parser; ``commands`` maps each command name to its function."""
    from .drivetrain.description.settings import SolverSettings

    solver_defaults = SolverSettings()
    p = Parser(prog="pbmva", description="Gearbox torsional dynamics with time-varying mesh stiffness on EXUDYN, "
                "and phase bound magnetic vibration absorber (PBMVA) design.",
                epilog="Results go to stdout; the files written, progress, warnings and errors to stderr as "
                "'pbmva: ...'. -q/--quiet and -v/--verbose go before or after COMMAND.")
    p.add_argument("--version", action="version", version=f"pbmva-exudyn {__version__}")
    verbosity_args(p, logging.INFO)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help_text):
        func = commands[name]
        q = sub.add_parser(name, help=help_text, description=func.__doc__)
        # the command's own check of options that the others given leave without effect
        q.set_defaults(func=func, unused=q.unused)
        verbosity_args(q, argparse.SUPPRESS)
        return q

    def model_arg(q):
        q.add_argument("model", metavar="MODEL", help="model file (TOML), or the name of a shipped model "
                       "(see `pbmva models`)")

    def operating_args(q):
        q.add_argument("--speed", type=number(), metavar="RPM", help="drive shaft speed [rpm]; "
                       "for a run-up its end speed (default: the model's)")
        q.add_argument("--torque", type=float, action=NonNegative, metavar="NM",
                       help="load torque [Nm], >= 0 (default: the model's)")

    def dofs_arg(q):
        q.add_argument("--dofs", type=int, choices=(1, 6), help="kinematic level: 1, a spin per shaft; 6, shafts as "
                       "rigid bodies on the model's [[bearing]]s (default: the model's [model] dofs, else 1)")

    def absorber_args(q):
        g = q.add_mutually_exclusive_group()
        g.add_argument("--absorber", metavar="FILE", help="absorber JSON (PBMVA or TMD, as `pbmva optimize` writes)")
        g.add_argument("--tmd", nargs="?", const="den_hartog", metavar="VARIANT",
                       help="add the model's TMD: den_hartog (default, consistent tuning) or a named variant "
                       "of the model file such as 'paper'")
        g.add_argument("--none", action="store_true", help="the original system (default)")

    q = command("stiffness", "mesh stiffness table, JSON and plot (paper Fig. 3)")
    model_arg(q)
    q.add_argument("--json", metavar="FILE", help="write the numbers as JSON")
    q.add_argument("--plot", metavar="FILE", help="plot K_m and K_ave (PNG or SVG)")
    q.add_argument("--cycles", type=number(), default=3.0, help="mesh cycles shown in the plot (default 3)")
    q.no_effect("cycles", lambda a: None if a.plot else "without --plot", "they are the cycles the plot shows")

    q = command("simulate", "one run-up or nominal-point simulation")
    model_arg(q)
    q.add_argument("--scenario", choices=("runup", "nominal"), default="nominal",
                   help="runup: speed source ramp under load (Fig. 5); nominal: PI-controlled motor at the "
                   "operating point, evaluated over whole revolutions after settling (Fig. 7). Default nominal")
    operating_args(q)
    q.add_argument("--end-time", type=number(), metavar="S",
                   help="simulated time [s]; nominal: must cover settling + window (default settling + window); "
                   "runup: the ramp time (default the model's)")
    q.add_argument("--step", type=number(), metavar="S", help=step_help())
    q.add_argument("--revolutions", type=number(int, 1, strict=False),
                   help="nominal: whole revolutions of the order shaft in the window (default: the fewest that "
                   "resolve every mesh order, 1 for a single stage)")
    q.add_argument("--order-shaft", metavar="SHAFT",
                   help="nominal: the shaft whose revolutions count the window and the orders (default the drive "
                   "shaft)")
    for dest in ("revolutions", "order_shaft"):
        q.no_effect(dest, lambda a: "with --scenario runup" if a.scenario == "runup" else None,
                    "it sets the window of the nominal scenario")
    q.add_argument("--max-steps", type=number(), metavar="N",
                   help=f"refuse a run of more steps (default {solver_defaults.max_steps:.3g})")
    q.add_argument("--max-memory", type=number(), metavar="GB",
                   help=f"refuse a run whose stored results need more [GB] (default "
                   f"{solver_defaults.max_memory / 1e9:g})")
    q.add_argument("--formulation", choices=("symbolic", "python", "linear"), default="symbolic",
                   help="symbolic: compiled user functions (default); python: plain Python user functions "
                   "(cross-check, slower); linear: constant stiffness, no contact loss")
    dofs_arg(q)
    q.add_argument("--bodies", choices=("linear", "rigid"), help="at 6 DOF: the linear lateral model (faster, no "
                   "gyroscopic terms) or exudyn rigid bodies (default: the model's [model] bodies, else linear)")
    absorber_args(q)
    q.add_argument("--json", metavar="FILE", help="write the summary metrics as JSON")
    q.add_argument("--npz", metavar="FILE", help="write the result as NPZ: every time history, with a header of "
                   "units, settings, metrics, model and versions (Result.load reads it, `pbmva check` compares it)")
    q.add_argument("--plot", metavar="FILE", help="plot the contact force over time")

    q = command("draw", "the drivetrain graph of a model: shafts, gears, meshes, springs, absorbers, "
                "drive and load (PNG or SVG)")
    model_arg(q)
    absorber_args(q)
    q.add_argument("--plot", metavar="FILE", help="the figure (.png, .svg, or no suffix for both)")
    q.add_argument("--json", metavar="FILE", help="the graph as JSON: shafts, meshes (every planet mesh too), "
                   "shaft springs, planetary stages, connected components, speed ratios")

    q = command("tmd", "Den Hartog TMD tuning beside the paper's values")
    model_arg(q)
    q.add_argument("--speed", type=number(), metavar="RPM", help="tuning speed [rpm] (default nominal)")
    q.add_argument("--json", metavar="FILE", help="write the tuning as JSON")

    q = command("optimize", "PBMVA design over order combinations (paper Table 3)")
    model_arg(q)
    operating_args(q)
    q.add_argument("--orders", metavar="LIST", help="candidate orders, e.g. 25,50,75 (default: the model's)")
    q.add_argument("--combinations", default="all", metavar="all|singles|LIST",
                   help="all non-empty subsets (default), singles, or a list like '25;25+50'")
    q.add_argument("--backend", default="scipy", help="scipy (Nelder-Mead with restarts, the default), scipy-de "
                   "(differential evolution) or nomad (NOMAD 4 through PyNomadBBO)")
    q.add_argument("--cost", default="contact_force_p2p", help="contact_force_p2p (default), "
                   "transmitted_torque_p2p or contact_force_rms")
    from .absorbers.optimization import DEFAULT_BUDGET

    q.add_argument("--budget", type=int, default=None, help=f"evaluations per configuration (default "
                   f"{DEFAULT_BUDGET})")
    q.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    q.add_argument("--mesh", metavar="NAME", help="the mesh whose ripple the design minimises (default: of a "
                   "multi-stage model the worst of every mesh's p2p relative to its original)")
    q.add_argument("--objective", default="point", choices=("point", "map", "weighted", "minimax"),
                   help="point: the operating point (default); map or weighted: the time-weighted mean of "
                   "p2p / p2p_original over --speeds x --torques; minimax: the worst point of that map")
    q.add_argument("--speeds", default="0.5,0.75,1.0", metavar="FRACTIONS",
                   help="map design: speed fractions of nominal (default %(default)s)")
    q.add_argument("--torques", default="0.5,0.75,1.0", metavar="FRACTIONS",
                   help="map design or schedule: torque fractions of nominal (default %(default)s)")
    q.add_argument("--weights", metavar="FILE", help="map design: a load spectrum (operating-time share per "
                   "point of this grid, as models/wind_turbine_load_spectrum.json); uniform without it")
    q.add_argument("--never-worse", action="store_true", help="map design: no point above the original")
    q.add_argument("--schedule", action="store_true", help="a load-scheduled PBMVA: one design per --torques "
                   "level at nominal speed, interpolated in between")
    q.add_argument("--damping-scales", metavar="SCALES", help="a design robust to the mesh damping: over these "
                   "factors on every mesh's damping ratio, e.g. 0.5,1,2 (--objective point or minimax: the worst "
                   "scale at the operating point or over the map; weighted: their mean over the map)")
    workers_arg(q, "parallel worker processes (default: CPU count)")
    q.add_argument("--out", default="optimize-out", metavar="DIR", help="output folder (default optimize-out); "
                   "a study in progress holds it, a second one on it is refused")
    g = q.add_mutually_exclusive_group()
    g.add_argument("--resume", action="store_true", help="continue from the evaluation log in --out")
    g.add_argument("--force", action="store_true", help="start afresh in a non-empty --out, writing over an "
                   "earlier study (without --resume or --force such an --out is refused)")
    q.add_argument("--no-progress", action="store_true", help="no progress bar")
    optimize_rules(q)

    q = command("identify", "mesh damping ratio fitted to a measured run-up order curve")
    model_arg(q)
    q.add_argument("--measured", required=True, metavar="CSV", help="the measured order curve: columns "
                   "speed_rpm,amplitude_N (as `pbmva runup --json` reports order_slices)")
    q.add_argument("--order", required=True, type=number(), metavar="N", help="the order of the curve [-]")
    q.add_argument("--mesh", metavar="NAME", help="the mesh whose contact force was measured (default the first)")
    q.add_argument("--to", type=number(), metavar="RPM", help="end speed of the run-up [rpm] (default: the model's)")
    q.add_argument("--ramp-time", type=number(), metavar="S", help="ramp time [s] (default: the model's)")
    q.add_argument("--controlled", action="store_true", help="a PI-controlled run-up, as `pbmva runup --controlled`")
    q.add_argument("--json", metavar="FILE", help="write the fit as JSON (damping_ratio, its std and interval)")

    q = command("runup", "run-up of one system with waterfall and order slices")
    model_arg(q)
    absorber_args(q)
    q.add_argument("--to", type=number(), metavar="RPM", help="end speed [rpm] (default: the model's)")
    q.add_argument("--ramp-time", type=number(), metavar="S", help="ramp time [s] (default: the model's)")
    q.add_argument("--controlled", action="store_true", help="PI-controlled motor following the ramp instead "
                   "of an ideal speed source")
    q.add_argument("--waterfall", metavar="FILE", help="write the frequency-speed waterfall (PNG or SVG)")
    q.add_argument("--json", metavar="FILE", help="write order slices and metrics as JSON")
    q.add_argument("--mesh", metavar="NAME", help="the mesh whose contact force is analysed (default the first)")

    q = command("sweep", "steady-state sweep over speed and torque of one system")
    model_arg(q)
    absorber_args(q)
    q.add_argument("--speeds", default="0.5,0.6,0.7,0.8,0.9,1.0", metavar="FRACTIONS",
                   help="speed fractions of the model's nominal speed, e.g. 0.5,0.75,1.0 (default %(default)s)")
    q.add_argument("--torques", default="1.0", metavar="FRACTIONS",
                   help="load torque fractions of the model's nominal torque, e.g. 0.5,1.0 (default %(default)s)")
    workers_arg(q, "parallel worker processes (default: CPU count; a small sweep runs in this process)")
    q.add_argument("--json", metavar="FILE", help="write the sweep as JSON")
    q.add_argument("--plot", metavar="FILE", help="plot contact-force p2p against speed")
    q.add_argument("--no-progress", action="store_true", help="no progress bar")

    q = command("reproduce", "the paper study on the shipped models, with report.md/html")
    q.add_argument("--out", default="pbmva-results", metavar="DIR", help="output folder (default pbmva-results); "
                   "a run in progress holds it, a second one on it is refused")
    q.add_argument("--force", action="store_true", help="run again in an --out that holds an earlier report, "
                   "writing over it (refused without)")
    q.add_argument("--quick", action="store_true", help="reduced study: short budgets, coarse grids")
    workers_arg(q, "parallel worker processes (default: CPU count)")
    q.add_argument("--no-progress", action="store_true", help="no progress bars")

    q = command("check", "compare a saved result with a reference, metric by metric (regression test)")
    q.add_argument("new", metavar="NEW", help="the new result: a file of Result.save (.npz or .json), save_sweep, "
                   "save_runup or save_table")
    q.add_argument("--against", required=True, metavar="REFERENCE", help="the reference, a file of the same kind")
    q.add_argument("--rtol", type=number(low=0, strict=False), default=0.005,
                   help="relative tolerance [-] of every metric (default 0.005, 0.5 %%)")
    q.add_argument("--atol", type=number(low=0, strict=False), default=0.0,
                   help="absolute tolerance [unit of each metric] added to it (default 0)")
    q.add_argument("--metrics", metavar="LIST", help="compare only these metrics, e.g. contact_force_p2p_N,"
                   "order_amplitudes_N/25 (default: every metric of the reference)")
    q.add_argument("--update", action="store_true", help="make NEW the reference, on purpose: after the table "
                   "(if REFERENCE exists), copy NEW onto REFERENCE (atomic write) and exit 0")

    q = command("modes", "linear modes of a model: frequencies, damping ratios, dominant shafts")
    model_arg(q)
    dofs_arg(q)
    absorber_args(q)
    q.add_argument("--grounded", action="append", metavar="SHAFT", help="hold a shaft at rest (a stiff drive or "
                   "brake); may be given more than once (default: none held)")
    q.add_argument("--json", metavar="FILE", help="the modes with their energy shares as JSON")
    q.add_argument("--plot", metavar="FILE", help="the energy shares per shaft and element of every mode (.png, "
                   ".svg, or no suffix for both)")

    q = command("campbell", "Campbell diagram at 6 DOF: the modes over speed with their whirl, the mesh-order "
                "lines and their crossings")
    model_arg(q)
    q.add_argument("--speeds", required=True, metavar="RPM,...", help="speeds of the model's drive shaft [rpm], "
                   "rising, each >= 0, e.g. 0,250,500,750,1000")
    q.add_argument("--plot", metavar="FILE", help="the diagram (PNG or SVG)")
    q.add_argument("--json", metavar="FILE", help="the modes at each speed, the order lines and crossings as JSON")

    command("models", "list the shipped model files")
    return p


def _point_design(args):
    """How the options make ``optimize`` a design at the operating point, or None for a map design."""
    if args.objective != "point" or args.schedule:
        return None
    return "with --objective point" + ("" if "objective" in getattr(args, "given", {}) else " (the default)")


def _map_design(args):
    """How the options make ``optimize`` a map design (or a schedule), or None."""
    return "with --schedule" if args.schedule else (f"with --objective {args.objective}"
                                                    if args.objective != "point" else None)


def optimize_rules(q):
    """The options of ``optimize`` that one kind of design takes and another would drop."""
    point = "a point design simulates the operating point alone (--objective map, weighted or minimax designs over " \
            "--speeds x --torques)"
    for dest in ("speeds", "torques", "weights"):
        q.no_effect(dest, _point_design, point)
    # over damping scales a point design keeps every scale at or below the original
    q.no_effect("never_worse", lambda a: None if getattr(a, "damping_scales", None) else _point_design(a), point)
    for dest in ("speed", "torque", "combinations", "mesh"):
        q.no_effect(dest, _map_design, "a map design or a schedule takes its points from --speeds and --torques "
                    "and designs one configuration (--orders)")
    q.no_effect("cost", lambda a: _map_design(a) or ("with --damping-scales" if getattr(a, "damping_scales", None)
                                                     else None),
                "a map design, a schedule or a design over damping scales minimises the contact-force p2p")
    schedule = lambda a: "with --schedule" if a.schedule else None  # noqa: E731
    q.no_effect("objective", lambda a: schedule(a) if a.objective != "point" else None,
                "a schedule designs each torque level at its own operating point")
    q.no_effect("never_worse", schedule, "a schedule designs each torque level at its own operating point")
    q.no_effect("resume", schedule, "a schedule keeps no evaluation log to resume from")
