"""The ``pbmva`` commands that run a model (simulate, tmd, optimize, identify, runup, sweep, reproduce,
check) and the helpers every command shares (the model, operating point, solver settings and absorber
of the options, option lists, the stdout tables); the commands that only look at a model are in
:mod:`pbmva_exudyn.cli_model_commands`, and :data:`pbmva_exudyn.cli.COMMANDS` names them all.

:mod:`pbmva_exudyn.cli` runs them: it parses the command line, checks the outputs, sets up logging,
the executor and Ctrl-C, and turns failures into one line and an exit status.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from pathlib import Path

logger = logging.getLogger(__name__)


EXIT_SOLVER = 1
EXIT_OUT_OF_TOLERANCE = 1


class InputError(ValueError):
    """A bad command-line value."""


def _progress(args) -> bool:
    """Progress bars unless --no-progress or --quiet (tqdm shows them only on a terminal)."""
    return not getattr(args, "no_progress", False) and args.log_level <= logging.INFO


def _wrote(*paths):
    """One INFO line per file written."""
    for path in paths:
        logger.info("wrote %s", path)


def _load(args):
    from .drivetrain.files.model_file import load_model

    model = load_model(args.model)
    logger.debug("model %s from %s", model.name, model.path)
    return model


def _operating_point(model, args):
    from .drivetrain.description.settings import RPM

    op = model.operating_point
    if getattr(args, "speed", None) is not None:
        op = dataclasses.replace(op, speed=args.speed * RPM)
    if getattr(args, "torque", None) is not None:
        op = dataclasses.replace(op, load_torque=args.torque)
    return op


def _solver(args):
    from .drivetrain.description.settings import SolverSettings

    defaults = SolverSettings()
    return SolverSettings(step=getattr(args, "step", None), formulation=getattr(args, "formulation", "symbolic"),
                          max_steps=getattr(args, "max_steps", None) or defaults.max_steps,
                          max_memory=(getattr(args, "max_memory", None) or defaults.max_memory / 1e9) * 1e9,
                          progress=args.log_level <= logging.INFO)


def _dofs(args, model, plant, time_domain: bool = True) -> int:
    """The kinematic level of --dofs or the model file, checked on ``plant`` for a run (``time_domain``) or
    for the linear analyses (one line naming the file)."""
    from .drivetrain.description.components import DrivetrainError
    from .drivetrain.plant.lateral_model import check_sixdof

    dofs = getattr(args, "dofs", None) or model.dofs
    if dofs == 6:
        try:
            check_sixdof(plant, time_domain)
        except DrivetrainError as err:
            raise InputError(f"--dofs 6: {model.path}: {err}") from None
    return dofs


def _plant_with_absorber(model, args):
    """The model's plant with the absorber chosen by --absorber / --tmd / --none."""
    plant = model.drivetrain
    if getattr(args, "absorber", None):
        from .absorbers.designs import load_absorber
        from .drivetrain.description.components import DrivetrainError

        try:
            plant = plant.replace(add=load_absorber(args.absorber, model))
        except DrivetrainError as err:
            raise InputError(f"--absorber {args.absorber!r}: {err.element.name!r} of its design: {err.field} = "
                             f"{err.value!r}: {err.problem} ({model.path})") from None
    elif getattr(args, "tmd", None):
        from .absorbers.designs import tmd_for_model

        plant = plant.replace(add=[tmd_for_model(model, variant=args.tmd).element()])
    return plant


def _print_table(title, rows):
    """A command's table on stdout: its title line, then one ``quantity  value`` line per row."""
    print(title)
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        text = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"  {key:<{width}}  {text}")


def _write_result(result, args):
    from .drivetrain.results.plots import save_figure
    from .files import write_json

    summary = result.summary()
    if args.json:
        write_json(args.json, summary)
        _wrote(args.json)
    if args.npz:
        result.save(args.npz)
        _wrote(args.npz)
    if args.plot:
        _wrote(*save_figure(result.plot(), args.plot))
    return summary


def cmd_simulate(args):
    """One scenario run of a model, with an optional absorber."""
    from .drivetrain.results.results import unresolved_orders
    from .drivetrain.solve import scenarios

    model = _load(args)
    op = _operating_point(model, args)
    plant = _plant_with_absorber(model, args)
    solver = dataclasses.replace(_solver(args), dofs=_dofs(args, model, plant),
                                 bodies=getattr(args, "bodies", None) or model.bodies)
    if solver.bodies == "rigid" and solver.dofs != 6:
        raise InputError("--bodies rigid: rigid bodies are the 6-DOF level's; add --dofs 6 (or [model] dofs = 6)")
    if args.scenario == "nominal":
        result = scenarios.nominal(plant, op, model.controller, solver, end_time=args.end_time,
                                   revolutions=args.revolutions, order_shaft=args.order_shaft)
    else:
        runup = model.runup
        if args.end_time is not None:
            runup = dataclasses.replace(runup, ramp_time=args.end_time)
        if args.speed is not None:
            runup = dataclasses.replace(runup, end_speed=op.speed)
        result = scenarios.runup(plant, op, runup, solver)
    m = _write_result(result, args)
    meshes = m["meshes"]
    for name, mesh in meshes.items():
        rows = [("contact force mean [kN]", mesh["contact_force_mean_N"] / 1e3),
                ("contact force p2p [kN]", mesh["contact_force_p2p_N"] / 1e3),
                *([("  long-time p2p error estimate [kN]", mesh["contact_force_p2p_error_N"] / 1e3),
                   ("  converged (error <= 1 %)", "yes" if mesh["p2p_converged"] else "no")]
                  if "contact_force_p2p_error_N" in mesh else []),
                ("transmitted torque p2p [kNm]", mesh["transmitted_torque_p2p_Nm"] / 1e3),
                ("contact loss [% of window]", 100 * mesh["contact_loss_fraction"])]
        amplitudes = mesh.get("order_amplitudes_N") or {}
        shaft = mesh.get("order_shaft")
        rows += [(f"order {o} amplitude [kN] ({shaft})", a / 1e3) for o, a in amplitudes.items()]
        if "order_analysis_error" in mesh:
            rows.append(("order amplitudes", "none (see the warning)"))
        title = f"mesh {name}" if len(meshes) > 1 else None
        _print_table(title or f"{model.name}: {args.scenario} scenario, {m['steps']} steps of {m['step_s']:.3g} s "
                     f"in {m['solve_time_s']:.2f} s", rows)
    unresolved = unresolved_orders(meshes)
    if unresolved:
        logger.warning("%s", unresolved)
    if len(meshes) > 1:
        print(f"{model.name}: {args.scenario} scenario, {len(meshes)} meshes, {m['steps']} steps of "
              f"{m['step_s']:.3g} s in {m['solve_time_s']:.2f} s"
              + (f", window {m['revolutions']} revolutions of {m['order_shaft']}" if "revolutions" in m else ""))
    if "kp_Nms_per_rad" in m:
        print(f"  PI gains Kp {m['kp_Nms_per_rad']:.4g} Nms/rad, Ki {m['ki_Nm_per_rad']:.4g} Nm/rad")
    for prefix, what in (("bearing", "bearing"), ("absorber_path", "magnetic coupling")):
        rows = [(f"{what} {name} {kind} mean / p2p [kN]", f"{m[f'{prefix}_force_mean_N'][name][kind] / 1e3:.4g} / "
                 f"{p2p / 1e3:.4g}") for name, parts in m.get(f"{prefix}_force_p2p_N", {}).items()
                for kind, p2p in parts.items()]
        if rows:
            _print_table(f"{what} forces on the housing (6 DOF)", rows)
    return 0


def cmd_tmd(args):
    """Den Hartog TMD of a model beside the paper's values."""
    from .absorbers.designs import tmd_summary
    from .files import write_json

    model = _load(args)
    s = tmd_summary(model, speed_rpm=args.speed)
    rows = [("mass ratio mu [-]", s["mu"]), ("f_TMD [Hz]", s["f_tmd_Hz"]),
            ("K_TMD [Nm/rad]", s["k_tmd_Nm_per_rad"]), ("c_TMD [Nms/rad]", s["c_tmd_Nms_per_rad"])]
    for name, v in s.get("variants", {}).items():
        rows.append((f"{name}: J, K, c", f"{v['inertia_kg_m2']:g} kg m^2, {v['k_tmd_Nm_per_rad']:.4g} Nm/rad, "
                                          f"{v['c_tmd_Nms_per_rad']:.5g} Nms/rad"))
    _print_table(f"{model.name}: Den Hartog TMD for order {s['target_order']:g} at {s['speed_rpm']:g} rpm", rows)
    if args.json:
        write_json(args.json, s)
        _wrote(args.json)
    return 0


def cmd_optimize(args):
    """Design PBMVAs over combinations of candidate orders (paper Table 3)."""
    from .study.design_study import run_design_study

    orders = None if args.orders is None else _orders(args.orders)
    for option in ("speeds", "torques"):
        _items(getattr(args, option), f"--{option}")
    if args.combinations not in ("all", "singles"):
        for part in _items(args.combinations, "--combinations", ";"):
            _items(part, "--combinations", "+")
    model = _load(args)
    if args.damping_scales is not None:
        return _optimize_robust(args, model, orders)
    if args.objective != "point" or args.schedule:
        from .study.map_command import run_map_design

        objective = "weighted" if args.objective in ("map", "point") else args.objective
        run_map_design(model, args.out, args.speeds, args.torques, args.weights, objective=objective,
                       never_worse=args.never_worse, schedule=args.schedule, orders=orders, budget=args.budget,
                       workers=args.workers, resume=args.resume, overwrite=args.force, progress=_progress(args),
                       seed=args.seed, backend=args.backend)
        print((Path(args.out) / "table.md").read_text(), end="")
        return 0
    run_design_study(model, orders=orders, combinations=args.combinations, backend=args.backend,
                     budget=args.budget, workers=args.workers, out_dir=args.out, resume=args.resume,
                     seed=args.seed, progress=_progress(args), cost=args.cost, speed_rpm=args.speed,
                     torque_Nm=args.torque, overwrite=args.force, mesh=args.mesh)
    print((Path(args.out) / "table.md").read_text(), end="")
    return 0


def _optimize_robust(args, model, orders):
    """``optimize --damping-scales``: one configuration over damping scales (and the map with --objective)."""
    from .absorbers.damping.robust import run_robust_design

    given = [option for option, value in (("--schedule", args.schedule), ("--mesh", args.mesh), ("--speed", args.speed),
                                          ("--torque", args.torque)) if value] + (
        ["--combinations"] if args.combinations != "all" else [])
    if given:
        raise InputError(f"{given[0]}: a design over --damping-scales designs one configuration (--orders) at the "
                         "operating point or over --speeds x --torques; leave it out")
    on_map = args.objective != "point"
    run_robust_design(model, args.out, args.damping_scales,
                      objective="minimax" if args.objective in ("point", "minimax")
                      else "weighted", speeds=args.speeds if on_map else (1.0,),
                      torques=args.torques if on_map else (1.0,), weights=args.weights, orders=orders,
                      never_worse=args.never_worse, budget=args.budget, workers=args.workers, resume=args.resume,
                      overwrite=args.force, progress=_progress(args), seed=args.seed, backend=args.backend)
    print((Path(args.out) / "table.md").read_text(), end="")
    return 0


def cmd_identify(args):
    """Fit the mesh damping ratio to a measured run-up order curve (and give its uncertainty)."""
    from .absorbers.damping.identify import identify
    from .drivetrain.description.settings import RPM

    model = _load(args)
    runup = model.runup
    if args.to is not None:
        runup = dataclasses.replace(runup, end_speed=args.to * RPM)
    if args.ramp_time is not None:
        runup = dataclasses.replace(runup, ramp_time=args.ramp_time)
    r = identify(model, args.measured, args.order, args.mesh, args.json, runup, args.controlled)
    print(f"mesh {r['mesh']}, order {r['order']:g}: damping ratio {r['damping_ratio']:.4g} +- "
          f"{r['damping_ratio_std']:.2g} (95 %: {r['interval_95'][0]:.4g}-{r['interval_95'][1]:.4g}; the model's "
          f"{r['model_damping_ratio']:.4g}), rms log residual {r['rms_log_residual']:.3g}, {r['runups']} run-ups")
    if args.json:
        _wrote(args.json)
    return 0


def cmd_runup(args):
    """Run-up of one system with order analysis and a waterfall."""
    from .study.commands import runup_study, runup_table

    model = _load(args)
    data = runup_study(model, _plant_with_absorber(model, args), to_rpm=args.to, ramp_time=args.ramp_time,
                       waterfall=args.waterfall, json_path=args.json, controlled=args.controlled, mesh=args.mesh)
    _print_table(*runup_table(data))
    if data["note"]:
        print(f"  note: {data['note']}")
    return 0


def cmd_sweep(args):
    """Nominal-scenario sweep over speeds and torques of one system."""
    from .study.commands import sweep_failure, sweep_study, sweep_table

    model = _load(args)
    speeds = [float(v) for v in _number_list(args.speeds, "--speeds")]
    torques = [float(v) for v in _number_list(args.torques, "--torques")]
    data = sweep_study(model, _plant_with_absorber(model, args), speed_fractions=speeds, torque_fractions=torques,
                       workers=args.workers, json_path=args.json, plot=args.plot, progress=_progress(args))
    _print_table(*sweep_table(data))
    failure = sweep_failure(data)
    return 0 if failure is None else _failed(f"solver failure: {failure}", EXIT_SOLVER)


def cmd_reproduce(args):
    """The paper study in one command, on the shipped models."""
    from .study.reproduce.paper import reproduce

    reproduce(args.out, quick=args.quick, workers=args.workers, progress=_progress(args), overwrite=args.force)
    return 0


def cmd_check(args):
    """Compare a saved result with a reference metric by metric (a regression test): the table of
    each metric's value, reference and drift; exit 0 when every metric is within tolerance, 1 when
    one is not. --update makes the new file the reference, on purpose."""
    from .study.check import check_files, format_rows, summary, update_reference

    metrics = None if args.metrics is None else _items(args.metrics, "--metrics", what="metric")
    if not Path(args.new).is_file():
        raise InputError(f"NEW {args.new!r}: no such file")
    if not args.update or Path(args.against).exists():
        if not Path(args.against).is_file():
            raise InputError(f"--against {args.against!r}: no such file")
        rows, ok = check_files(args.new, args.against, rtol=args.rtol, metrics=metrics, atol=args.atol)
        print(format_rows(rows, f"{args.new} against {args.against}: {summary(rows)}"))
        if not args.update:
            return 0 if ok else EXIT_OUT_OF_TOLERANCE
    update_reference(args.new, args.against)
    logger.info("wrote %s: the reference is now a copy of %s", args.against, args.new)
    return 0


def _items(text, option, separator=",", what="value"):
    """The items of an option's list, stripped; a list with an empty item (``25,,50``, a separator at
    an end) or none is refused, not read as a shorter list."""
    items = [item.strip() for item in text.split(separator)]
    if not any(items):
        raise InputError(f"{option} {text!r}: names no {what}")
    if "" in items:
        raise InputError(f"{option} {text!r}: item {items.index('') + 1} is empty (a value is missing between "
                         f"two {separator!r} or at an end)")
    return items


def _number_list(text, option):
    items = _items(text, option)
    try:
        values = [float(v) for v in items]
    except ValueError:
        raise InputError(f"{option} must be a comma-separated list of numbers, got {text!r}") from None
    if any(not math.isfinite(v) or v <= 0 for v in values):
        raise InputError(f"{option} values must be > 0, got {text!r}")
    return values


def _orders(text, option="--orders"):
    """The whole orders of ``--orders``, each in the range of a magnetic spring's pole pairs (which an
    absorber file must keep, so ``simulate --absorber`` reads what ``optimize`` writes)."""
    from .drivetrain.files.model_schema import ORDER

    values = _number_list(text, option)
    if any(not v.is_integer() for v in values):
        raise InputError(f"{option} must be whole numbers, got {text!r}")
    for order in values:
        if ORDER(order):
            raise InputError(f"{option} {text!r}: order {int(order)} {ORDER(order)} (the pole pairs of a magnetic "
                             "spring)")
    return [int(v) for v in values]


def _failed(message, status):
    """Log the one-line ``message`` of a failure (with its traceback at DEBUG) and return the exit ``status``."""
    logger.error(message)
    logger.debug("where it failed:", exc_info=True)
    return status
