"""The ``pbmva`` commands that look at a model without running it through time: ``stiffness``,
``draw``, ``modes``, ``campbell`` and ``models``. They share the option helpers of
:mod:`pbmva_exudyn.cli_commands`.
"""

from __future__ import annotations

import math
from pathlib import Path

from .cli_commands import InputError, _dofs, _items, _load, _plant_with_absorber, _print_table, _wrote


def cmd_stiffness(args):
    """Mesh stiffness of every mesh of a model (ISO 6336-1 average, Cai-Hayashi K_m)."""
    from .drivetrain.plant.mesh_resolution import resolve_meshes
    from .drivetrain.results.plots import plot_mesh_stiffness, save_figure
    from .files import write_json

    model = _load(args)
    summaries = [p.stiffness_summary() for p in resolve_meshes(model.drivetrain)]
    for s in summaries:
        rows = [("contact ratio [-]", f"{s['contact_ratio']:.4f}"),
                ("c' single stiffness [N/(mm um)]", f"{s['single_stiffness_N_per_mm_um']:.4f}"),
                ("c_gamma_alpha mesh stiffness [N/(mm um)]", f"{s['mesh_stiffness_N_per_mm_um']:.4f}"),
                ("K_ave [N/um]", f"{s['k_ave_N_per_m'] / 1e6:.2f}"),
                ("K_m min / max [N/um]", f"{s['k_min_N_per_m'] / 1e6:.2f} / {s['k_max_N_per_m'] / 1e6:.2f}"),
                ("mesh mode of the pair alone [Hz]", f"{s['natural_frequency_Hz']:.1f}")]
        _print_table(f"{model.name}: mesh {s['mesh']}", rows)
    if args.json:
        write_json(args.json, summaries[0] if len(summaries) == 1 else {"meshes": summaries})
        _wrote(args.json)
    if args.plot:
        _wrote(*save_figure(plot_mesh_stiffness(model.drivetrain, cycles=args.cycles), args.plot))
    return 0


def cmd_draw(args):
    """Draw the drivetrain graph of a model: shafts, gears, meshes, springs, absorbers, drive and load."""
    from .drivetrain.results.topology import plot_topology, topology_graph
    from .files import write_json

    if not (args.plot or args.json):
        raise InputError("draw: give --plot FILE, --json FILE or both")
    model = _load(args)
    drivetrain = _plant_with_absorber(model, args)
    if args.plot:
        plot_topology(drivetrain, path=args.plot, operating_point=model.operating_point)
        suffix = Path(args.plot).suffix
        _wrote(*([args.plot] if suffix else [f"{args.plot}.png", f"{args.plot}.svg"]))
    if args.json:
        write_json(args.json, topology_graph(drivetrain, model.operating_point))
        _wrote(args.json)
    return 0


def cmd_modes(args):
    """Linear modes of a model (meshes at K_ave): natural frequency, damping ratio, and the shafts and
    elements each mode moves and strains, by their shares of its kinetic and strain energy."""
    from .drivetrain.plant.mode_table import mode_table
    from .files import write_json

    model = _load(args)
    plant = _plant_with_absorber(model, args)
    grounded = tuple(args.grounded or ())
    for shaft in grounded:
        if shaft not in plant.shafts:
            raise InputError(f"--grounded {shaft!r}: not a shaft of {model.name!r} (shafts: {', '.join(plant.shafts)})")
    dofs = _dofs(args, model, plant, time_domain=False)
    if dofs == 6:
        from .drivetrain.plant.lateral_model import format_table, sixdof_mode_table, table_json

        table = sixdof_mode_table(plant, grounded)
        text, data = format_table(table), table_json(table)
    else:
        table = mode_table(plant, grounded)
        text, data = table.format(), table.to_json()
    held = f", {', '.join(grounded)} held" if grounded else ""
    print(f"{model.name}: {len(table.modes)} mode{'' if len(table.modes) == 1 else 's'}{held}"
          + (" (6 DOF)" if dofs == 6 else ""))
    print(text)
    if args.json:
        write_json(args.json, {"model": model.name, **data, **({"dofs": 6} if dofs == 6 else {})})
        _wrote(args.json)
    if args.plot:
        from .drivetrain.results.plots import plot_mode_shares

        plot_mode_shares(table, args.plot)
        _wrote(*([args.plot] if Path(args.plot).suffix else [f"{args.plot}.png", f"{args.plot}.svg"]))
    return 0


def cmd_campbell(args):
    """The modes of a model at 6 DOF over the speeds of its drive shaft: natural frequencies with the
    gyroscopic moments of the spinning gear bodies, each named forward, backward or no whirl, with the
    mesh-order lines and where they cross the modes (undamped; at 0 rpm the modes of `pbmva modes --dofs 6`)."""
    from .drivetrain.plant.campbell import campbell, plot_campbell
    from .files import write_json

    model = _load(args)
    items = _items(args.speeds, "--speeds")
    try:
        speeds = [float(s) for s in items]
    except ValueError:
        raise InputError(f"--speeds {args.speeds!r}: must be numbers [rpm] separated by commas") from None
    if any(not (math.isfinite(s) and 0 <= s <= 1e5) for s in speeds) or speeds != sorted(set(speeds)):
        raise InputError(f"--speeds {args.speeds!r}: must be rising speeds in [0, 1e5] rpm")
    args.dofs = 6
    _dofs(args, model, model.drivetrain, time_domain=False)
    diagram = campbell(model.drivetrain, model.operating_point.drive_shaft, speeds)
    print(f"{model.name}: Campbell diagram (6 DOF), {len(diagram.points[0].modes)} modes")
    print(diagram.format())
    if args.plot:
        plot_campbell(diagram, args.plot)
        _wrote(args.plot)
    if args.json:
        write_json(args.json, {"model": model.name, **diagram.to_json()})
        _wrote(args.json)
    return 0


def cmd_models(args):
    """List the model files shipped with the package."""
    from .drivetrain.files.model_file import shipped_models

    for name in shipped_models():
        print(name)
    return 0
