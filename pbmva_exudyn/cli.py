"""The ``pbmva`` command line: ``pbmva --help`` lists the subcommands.

Every input problem ends in one line ``pbmva: error: ...`` and exit status 2; a solver
failure in one line with the time reached and exit status 1; never a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

from .version import __version__

EXIT_INPUT, EXIT_SOLVER = 2, 1


class InputError(ValueError):
    """A bad command-line value."""


def _positive(kind):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value
    return parse


def _load(args):
    from .drivetrain.model_file import load_model

    return load_model(args.model)


def _operating_point(model, args):
    from .drivetrain.settings import RPM

    op = model.operating_point
    if getattr(args, "speed", None) is not None:
        op = dataclasses.replace(op, speed=args.speed * RPM)
    if getattr(args, "torque", None) is not None:
        op = dataclasses.replace(op, load_torque=args.torque)
    return op


def _solver(args):
    from .drivetrain.settings import SolverSettings

    return SolverSettings(step=getattr(args, "step", None), formulation=getattr(args, "formulation", "symbolic"))


def _plant_with_absorber(model, args):
    """The model's plant with the absorber chosen by --absorber / --tmd / --none."""
    plant = model.drivetrain
    if getattr(args, "absorber", None):
        from .absorbers.designs import load_absorber

        plant = plant.replace(add=load_absorber(args.absorber, model))
    elif getattr(args, "tmd", None):
        from .absorbers.designs import tmd_for_model

        plant = plant.replace(add=[tmd_for_model(model, variant=args.tmd).element()])
    return plant


def _print_table(rows):
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        text = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"  {key:<{width}}  {text}")


def cmd_stiffness(args):
    """Mesh stiffness of every mesh of a model (ISO 6336-1 average, Cai-Hayashi K_m)."""
    from .drivetrain.gear_pair import resolve_meshes
    from .drivetrain.plots import plot_mesh_stiffness
    from .files import write_json

    model = _load(args)
    summaries = [p.stiffness_summary() for p in resolve_meshes(model.drivetrain)]
    for s in summaries:
        print(f"{model.name}: mesh {s['mesh']}")
        _print_table([("contact ratio [-]", f"{s['contact_ratio']:.4f}"),
                      ("c' single stiffness [N/(mm um)]", f"{s['single_stiffness_N_per_mm_um']:.4f}"),
                      ("c_gamma_alpha mesh stiffness [N/(mm um)]", f"{s['mesh_stiffness_N_per_mm_um']:.4f}"),
                      ("K_ave [N/um]", f"{s['k_ave_N_per_m'] / 1e6:.2f}"),
                      ("K_m min / max [N/um]", f"{s['k_min_N_per_m'] / 1e6:.2f} / {s['k_max_N_per_m'] / 1e6:.2f}"),
                      ("mesh mode of the pair alone [Hz]", f"{s['natural_frequency_Hz']:.1f}")])
    if args.json:
        write_json(args.json, summaries[0] if len(summaries) == 1 else {"meshes": summaries})
    if args.plot:
        plot_mesh_stiffness(model.drivetrain, path=args.plot, cycles=args.cycles)
    return 0


def _write_result(result, args, extra=None):
    from .files import write_json

    summary = dict(result.summary(), **(extra or {}))
    if args.json:
        write_json(args.json, summary)
    if getattr(args, "npz", None):
        result.save_npz(args.npz)
    if args.plot:
        result.plot(path=args.plot)
    return summary


def cmd_simulate(args):
    """One scenario run of a model, with an optional absorber."""
    from .drivetrain import scenarios

    model = _load(args)
    op = _operating_point(model, args)
    plant = _plant_with_absorber(model, args)
    if args.scenario == "nominal":
        result = scenarios.nominal(plant, op, model.controller, _solver(args), end_time=args.end_time,
                                   revolutions=args.revolutions)
    else:
        runup = model.runup
        if args.end_time is not None:
            runup = dataclasses.replace(runup, ramp_time=args.end_time)
        if args.speed is not None:
            runup = dataclasses.replace(runup, end_speed=op.speed)
        result = scenarios.runup(plant, op, runup, _solver(args))
    m = _write_result(result, args)
    print(f"{model.name}: {args.scenario} scenario, {m['steps']} steps of {m['step_s']:.3g} s "
          f"in {m['solve_time_s']:.2f} s")
    rows = [("contact force mean [kN]", m["contact_force_mean_N"] / 1e3),
            ("contact force p2p [kN]", m["contact_force_p2p_N"] / 1e3),
            ("transmitted torque p2p [kNm]", m["transmitted_torque_p2p_Nm"] / 1e3),
            ("contact loss [% of window]", 100 * m["contact_loss_fraction"])]
    rows += [(f"order {o} amplitude [kN]", a / 1e3) for o, a in m.get("order_amplitudes_N", {}).items()]
    if "kp_Nms_per_rad" in m:
        rows.append(("PI gains Kp [Nms/rad], Ki [Nm/rad]", f"{m['kp_Nms_per_rad']:.4g}, {m['ki_Nm_per_rad']:.4g}"))
    _print_table(rows)
    return 0


def cmd_tmd(args):
    """Den Hartog TMD of a model beside the paper's values."""
    from .absorbers.designs import tmd_summary
    from .files import write_json

    model = _load(args)
    s = tmd_summary(model, speed_rpm=args.speed)
    print(f"{model.name}: Den Hartog TMD for order {s['target_order']:g} at {s['speed_rpm']:g} rpm")
    rows = [("mass ratio mu [-]", s["mu"]), ("f_TMD [Hz]", s["f_tmd_Hz"]),
            ("K_TMD [Nm/rad]", s["k_tmd_Nm_per_rad"]), ("c_TMD [Nms/rad]", s["c_tmd_Nms_per_rad"])]
    for name, v in s.get("variants", {}).items():
        rows.append((f"{name}: J, K, c", f"{v['inertia_kg_m2']:g} kg m^2, {v['k_tmd_Nm_per_rad']:.4g} Nm/rad, "
                                          f"{v['c_tmd_Nms_per_rad']:.5g} Nms/rad"))
    _print_table(rows)
    if args.json:
        write_json(args.json, s)
    return 0


def cmd_optimize(args):
    """Design PBMVAs over combinations of candidate orders (paper Table 3)."""
    from .study.design_study import run_design_study

    model = _load(args)
    orders = _int_list(args.orders, "--orders") if args.orders else None
    run_design_study(model, orders=orders, combinations=args.combinations, backend=args.backend,
                     budget=args.budget, workers=args.workers, out_dir=args.out, resume=args.resume,
                     seed=args.seed, progress=not args.no_progress, cost=args.cost, speed_rpm=args.speed,
                     torque_Nm=args.torque)
    out = Path(args.out)
    print((out / "table.md").read_text(), end="")
    print(f"written to {out}/: table.md, table.csv, table.json, best_absorber.json, study.json, validation_*.png, "
          "evaluations.jsonl")
    return 0


def cmd_runup(args):
    """Run-up of one system with order analysis and a waterfall."""
    from .study.commands import runup_study

    model = _load(args)
    runup_study(model, _plant_with_absorber(model, args), to_rpm=args.to, ramp_time=args.ramp_time,
                waterfall=args.waterfall, json_path=args.json, controlled=args.controlled)
    return 0


def cmd_sweep(args):
    """Nominal-scenario sweep over speeds and torques of one system."""
    from .study.commands import sweep_study

    model = _load(args)
    speeds = [float(v) for v in _number_list(args.speeds, "--speeds")]
    torques = [float(v) for v in _number_list(args.torques, "--torques")]
    sweep_study(model, _plant_with_absorber(model, args), speed_fractions=speeds, torque_fractions=torques,
                workers=args.workers, json_path=args.json, plot=args.plot, progress=not args.no_progress)
    return 0


def cmd_reproduce(args):
    """The paper study in one command, on the shipped models."""
    from .study.paper import reproduce

    reproduce(args.out, quick=args.quick, workers=args.workers, progress=not args.no_progress)
    return 0


def cmd_models(args):
    """List the model files shipped with the package."""
    from .drivetrain.model_file import shipped_models

    for name in shipped_models():
        print(name)
    return 0


def _number_list(text, option):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"{option} must be a comma-separated list of numbers, got {text!r}") from None
    if not values or any(not math.isfinite(v) or v <= 0 for v in values):
        raise InputError(f"{option} values must be > 0, got {text!r}")
    return values


def _int_list(text, option):
    values = _number_list(text, option)
    if any(not v.is_integer() for v in values):
        raise InputError(f"{option} must be whole numbers, got {text!r}")
    return [int(v) for v in values]


def _parser():
    p = argparse.ArgumentParser(prog="pbmva", description="Gearbox torsional dynamics with time-varying mesh "
                                "stiffness on EXUDYN, and phase bound magnetic vibration absorber (PBMVA) design.")
    p.add_argument("--version", action="version", version=f"pbmva-exudyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, func, help_text):
        q = sub.add_parser(name, help=help_text, description=func.__doc__)
        q.set_defaults(func=func)
        return q

    def model_arg(q):
        q.add_argument("model", metavar="MODEL", help="model file (TOML), or the name of a shipped model "
                       "(see `pbmva models`)")

    def operating_args(q):
        q.add_argument("--speed", type=_positive(float), metavar="RPM", help="drive shaft speed [rpm]; "
                       "for a run-up its end speed (default: the model's)")
        q.add_argument("--torque", type=float, metavar="NM", help="load torque [Nm] (default: the model's)")

    def absorber_args(q):
        g = q.add_mutually_exclusive_group()
        g.add_argument("--absorber", metavar="FILE", help="absorber JSON (PBMVA or TMD, as `pbmva optimize` writes)")
        g.add_argument("--tmd", nargs="?", const="den_hartog", metavar="VARIANT",
                       help="add the model's TMD: den_hartog (default, consistent tuning) or a named variant "
                       "of the model file such as 'paper'")
        g.add_argument("--none", action="store_true", help="the original system (default)")

    q = command("stiffness", cmd_stiffness, "mesh stiffness table, JSON and plot (paper Fig. 3)")
    model_arg(q)
    q.add_argument("--json", metavar="FILE", help="write the numbers as JSON")
    q.add_argument("--plot", metavar="FILE", help="plot K_m and K_ave (PNG or SVG)")
    q.add_argument("--cycles", type=_positive(float), default=3.0, help="mesh cycles shown in the plot (default 3)")

    q = command("simulate", cmd_simulate, "one run-up or nominal-point simulation")
    model_arg(q)
    q.add_argument("--scenario", choices=("runup", "nominal"), default="nominal",
                   help="runup: speed source ramp under load (Fig. 5); nominal: PI-controlled motor at the "
                   "operating point, evaluated over whole revolutions after settling (Fig. 7). Default nominal")
    operating_args(q)
    q.add_argument("--end-time", type=_positive(float), metavar="S",
                   help="simulated time [s]; nominal: must cover settling + window; runup: the ramp time")
    q.add_argument("--step", type=_positive(float), metavar="S", help="time step [s] (default: from the highest "
                   "frequency of interest, 20 steps a period)")
    q.add_argument("--revolutions", type=int, default=2, help="nominal: whole revolutions in the window (default 2)")
    q.add_argument("--formulation", choices=("symbolic", "python", "linear"), default="symbolic",
                   help="symbolic: compiled user functions (default); python: plain Python user functions "
                   "(cross-check, slower); linear: constant stiffness, no contact loss")
    absorber_args(q)
    q.add_argument("--json", metavar="FILE", help="write the summary metrics as JSON")
    q.add_argument("--npz", metavar="FILE", help="write all time histories as NPZ")
    q.add_argument("--plot", metavar="FILE", help="plot the contact force over time")

    q = command("tmd", cmd_tmd, "Den Hartog TMD tuning beside the paper's values")
    model_arg(q)
    q.add_argument("--speed", type=_positive(float), metavar="RPM", help="tuning speed [rpm] (default nominal)")
    q.add_argument("--json", metavar="FILE", help="write the tuning as JSON")

    q = command("optimize", cmd_optimize, "PBMVA design over order combinations (paper Table 3)")
    model_arg(q)
    operating_args(q)
    q.add_argument("--orders", metavar="LIST", help="candidate orders, e.g. 25,50,75 (default: the model's)")
    q.add_argument("--combinations", default="all", metavar="all|singles|LIST",
                   help="all non-empty subsets (default), singles, or a list like '25;25+50'")
    q.add_argument("--backend", default="scipy", help="scipy (Nelder-Mead with restarts), scipy-de "
                   "(differential evolution) or nomad (NOMAD 4 through PyNomadBBO)")
    q.add_argument("--cost", default="contact_force_p2p", help="contact_force_p2p (default), "
                   "transmitted_torque_p2p or contact_force_rms")
    q.add_argument("--budget", type=int, default=None, help="evaluations per configuration")
    q.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    q.add_argument("--workers", type=int, default=None, help="parallel worker processes (default: CPU count)")
    q.add_argument("--out", default="optimize-out", metavar="DIR", help="output folder (default optimize-out)")
    q.add_argument("--resume", action="store_true", help="continue from the evaluation log in --out")
    q.add_argument("--no-progress", action="store_true", help="no progress bar")

    q = command("runup", cmd_runup, "run-up of one system with waterfall and order slices")
    model_arg(q)
    absorber_args(q)
    q.add_argument("--to", type=_positive(float), metavar="RPM", help="end speed [rpm] (default: the model's)")
    q.add_argument("--ramp-time", type=_positive(float), metavar="S", help="ramp time [s] (default: the model's)")
    q.add_argument("--controlled", action="store_true", help="PI-controlled motor following the ramp instead "
                   "of an ideal speed source")
    q.add_argument("--waterfall", metavar="FILE", help="write the frequency-speed waterfall (PNG or SVG)")
    q.add_argument("--json", metavar="FILE", help="write order slices and metrics as JSON")

    q = command("sweep", cmd_sweep, "steady-state sweep over speed and torque of one system")
    model_arg(q)
    absorber_args(q)
    q.add_argument("--speeds", default="0.5,0.6,0.7,0.8,0.9,1.0", metavar="LIST",
                   help="speed fractions of nominal (default 0.5,...,1.0)")
    q.add_argument("--torques", default="1.0", metavar="LIST", help="torque fractions of nominal (default 1.0)")
    q.add_argument("--workers", type=int, default=None, help="parallel worker processes")
    q.add_argument("--json", metavar="FILE", help="write the sweep as JSON")
    q.add_argument("--plot", metavar="FILE", help="plot contact-force p2p against speed")
    q.add_argument("--no-progress", action="store_true", help="no progress bar")

    q = command("reproduce", cmd_reproduce, "the paper study on the shipped models, with report.md/html")
    q.add_argument("--out", default="pbmva-results", metavar="DIR", help="output folder (default pbmva-results)")
    q.add_argument("--quick", action="store_true", help="reduced study: short budgets, coarse grids")
    q.add_argument("--workers", type=int, default=None, help="parallel worker processes")
    q.add_argument("--no-progress", action="store_true", help="no progress bars")

    command("models", cmd_models, "list the shipped model files")
    return p


def main(argv=None) -> int:
    """Entry point of the ``pbmva`` console script."""
    from .drivetrain.builder import SolverError

    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except SolverError as err:
        print(f"pbmva: solver failure: {err}", file=sys.stderr)
        return EXIT_SOLVER
    except (ValueError, OSError) as err:
        # ModelFileError, ScenarioError, InputError and option checks are all ValueErrors
        print(f"pbmva: error: {err}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("pbmva: interrupted; finished evaluations are kept (rerun with --resume)", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

