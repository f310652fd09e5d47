"""``pbmva reproduce`` section on the NREL 5 MW three-stage gearbox (``models/nrel_5mw_gearbox.toml``).

Its ISO 6336 stiffness against the KISSsoft reports of its source, its torsional modes against the
published drivetrain frequencies, and a nominal run with every mesh's force. The reference numbers
are those printed by the source, the public repository gfsReboucas/Drivetrain at commit 4a88df3:
the KISSsoft reports ``@NREL_5MW/stage_01.rtf``, ``stage_02.rtf``, ``stage_03.rtf`` and the frequencies
``@NREL_5MW/NREL_5MW.m`` quotes (Jonkman et al. 2009, Table 9-1; Anaya-Lara et al. 2019, p. 45) or
computes (its 2-DOF ``Dynamic_Formulation.m``).

Example
-------
>>> sorted(KISSSOFT)[0], KISSSOFT["stage3"]
('stage1.ring-planet', (13.832, 18.632, 1.463))
"""

from __future__ import annotations

from ...drivetrain.plant.mode_table import mode_table
from ...drivetrain.plant.plant import resolve
from ...drivetrain.solve.scenarios import nominal
from ...files import write_json

MODEL = "nrel_5mw_gearbox"

KISSSOFT = {"stage1.sun-planet": (12.362, 13.426, 1.115), "stage1.ring-planet": (13.289, 16.063, 1.278),
            "stage2.sun-planet": (12.240, 15.640, 1.370), "stage2.ring-planet": (14.053, 20.563, 1.618),
            "stage3": (13.832, 18.632, 1.463)}
"""Mesh family -> c', c_gamma_alpha [N/(mm um)] and eps_alpha [-] as the KISSsoft reports print them."""

PUBLISHED_HZ = {"free": (("source's 2-DOF model (Dynamic_Formulation.m)", 2.27549207),
                         ("Anaya-Lara et al. 2019, p. 45, rigid gearbox", 2.18)),
                "generator held": (("Jonkman et al. 2009, Table 9-1, FAST", 0.6205),
                                   ("Jonkman et al. 2009, Table 9-1, ADAMS", 0.6094))}
"""The first torsional mode [Hz], free and with the generator held, as the source quotes or computes it."""


def _first_elastic(table) -> float:
    return next(m.natural_frequency for m in table.modes if m.natural_frequency > 0)


def stiffness_rows(drivetrain) -> list:
    """Per mesh family: ours and KISSsoft's c', c_gamma_alpha and eps_alpha, with the differences."""
    plant = resolve(drivetrain)
    rows = []
    for family, (c_single, c_gamma, eps) in KISSSOFT.items():
        p = plant.mesh(family if family == "stage3" else f"{family}1")
        rows.append({"mesh": family, "c_single": p.iso.single_stiffness, "c_single_kisssoft": c_single,
                     "c_gamma_alpha": p.iso.mesh_stiffness, "c_gamma_alpha_kisssoft": c_gamma,
                     "eps_alpha": p.contact_ratio, "eps_alpha_kisssoft": eps})
    return rows


def section_nrel(ctx):
    """The NREL 5 MW gearbox: ISO 6336 against KISSsoft, torsional modes against the published ones, a nominal run."""
    from ...drivetrain.files.model_file import load_model

    model = load_model(MODEL)
    dt = model.drivetrain
    stiffness = stiffness_rows(dt)
    free, held = mode_table(dt), mode_table(dt, grounded=(model.operating_point.drive_shaft,))
    result = nominal(dt, model.operating_point, model.controller)
    meshes = result.mesh_metrics()
    data = {"stiffness": stiffness, "modes": free.to_json(), "modes_generator_held": held.to_json(),
            "nominal": result.summary(), "first_orders": {name: result.default_orders(name)[0] for name in meshes}}
    write_json(ctx.path("nrel_5mw.json"), data)
    figure = ctx.path("fig_nrel_5mw.png")
    plot_nrel(data, figure)
    report = ctx.report
    report.heading("A three-stage wind-turbine gearbox: the NREL 5 MW reference gearbox")
    report.paragraph(
        "Two planetary stages (3 planets, ring fixed, carrier in, sun out) and a parallel helical stage (10 deg), "
        "ratio 4625/48 = 96.35, from the public gfsReboucas/Drivetrain repository (Nejad, Guo, Gao, Moan, Wind "
        "Energy 19 (2016) 1089-1106); docs/nrel_5mw.md gives the data, sources and assumptions. ISO 6336-1 "
        "method B with the reports' C_R against KISSsoft [N/(mm um)]:")
    report.table(["mesh", "c' ours", "c' KISSsoft", "diff. [%]", "c_gamma_alpha ours", "KISSsoft", "diff. [%]",
                  "eps_alpha ours", "KISSsoft"],
                 [[r["mesh"], f"{r['c_single']:.3f}", f"{r['c_single_kisssoft']:.3f}",
                   f"{100 * (r['c_single'] / r['c_single_kisssoft'] - 1):+.3f}", f"{r['c_gamma_alpha']:.3f}",
                   f"{r['c_gamma_alpha_kisssoft']:.3f}",
                   f"{100 * (r['c_gamma_alpha'] / r['c_gamma_alpha_kisssoft'] - 1):+.3f}",
                   f"{r['eps_alpha']:.4f}", f"{r['eps_alpha_kisssoft']:.3f}"] for r in stiffness])
    ours = {"free": _first_elastic(free), "generator held": _first_elastic(held)}
    report.paragraph("First torsional mode against the published and the source's numbers [Hz]:")
    report.table(["case", "ours", "reference", "value", "diff. [%]"],
                 [[case, f"{ours[case]:.4f}", source, f"{value:.4f}", f"{100 * (ours[case] / value - 1):+.1f}"]
                  for case, references in PUBLISHED_HZ.items() for source, value in references])
    report.paragraph("The linear modes (meshes at K_ave), with the shafts that carry most of each mode's kinetic "
                     "energy and the elements that store most of its strain energy:")
    report.table(["mode", "f_n [Hz]", "zeta [-]", "dominant shafts", "strained elements"],
                 [[str(i), f"{m.natural_frequency:.4g}", ">= 1" if m.overdamped else f"{m.damping_ratio:.3f}",
                   ", ".join(m.dominant_shafts()), ", ".join(m.dominant_elements())]
                  for i, m in enumerate(free.modes, 1)])
    s = result.settings
    report.paragraph(
        f"Nominal run at {model.operating_point.speed_rpm:.1f} rpm of the generator and "
        f"{model.operating_point.load_torque / 1e6:.3f} MNm on the rotor: {s['steps']} steps of {s['step_s']:.3g} s "
        f"in {s['solve_time_s']:.1f} s, window {s['revolutions']} revolutions of the {s['order_shaft']} shaft, "
        "which holds at least one whole stiffness cycle of every mesh. Per mesh (planet 1 of each stage, whose "
        "other planets run the same cycle shifted by their mesh phase):")
    shown = [name for name in meshes if name == "stage3" or name.endswith("planet1")]
    report.table(["mesh", "mean [kN]", "p2p [kN]", "p2p / mean [%]", "axial mean [kN]", "first order amplitude [kN]"],
                 [[name, f"{meshes[name]['contact_force_mean_N'] / 1e3:.1f}",
                   f"{meshes[name]['contact_force_p2p_N'] / 1e3:.1f}",
                   f"{100 * meshes[name]['contact_force_p2p_N'] / meshes[name]['contact_force_mean_N']:.1f}",
                   f"{meshes[name]['axial_force_mean_N'] / 1e3:.1f}", _first_order(meshes[name])] for name in shown])
    report.figure(figure, "The NREL 5 MW gearbox at its nominal point: contact-force mean and p2p of every mesh, "
                  "and each mesh's first order on the order shaft, filled where the window resolves its amplitude")
    unresolved = s.get("unresolved_orders", {})
    if unresolved:
        longest = max(unresolved, key=unresolved.get)
        seconds = unresolved[longest] * (result.window[1] - result.window[0]) / s["revolutions"]
        report.paragraph(
            f"The orders of {len(unresolved)} meshes are not whole on the {s['order_shaft']} shaft ({longest}'s would "
            f"need {unresolved[longest]:g} revolutions, {seconds:.0f} s): their "
            "amplitudes are left out with a message naming a shaft on which they are whole, and `pbmva simulate "
            "--order-shaft` counts them there.")


def plot_nrel(data, path):
    """Every mesh's contact-force mean and p2p, and its first mesh order on the order shaft with the
    amplitude where the window resolves it (``data`` as ``nrel_5mw.json`` holds it)."""
    import numpy as np
    from matplotlib.figure import Figure

    from ...drivetrain.results.plots import save_figure

    nominal_ = data["nominal"]
    meshes, orders = nominal_["meshes"], data["first_orders"]
    names = list(meshes)
    x = np.arange(len(names))
    fig = Figure(figsize=(12, 4.6), layout="constrained")
    axes = fig.subplots(1, 2)
    mean = [meshes[n]["contact_force_mean_N"] / 1e3 for n in names]
    p2p = [meshes[n]["contact_force_p2p_N"] / 1e3 for n in names]
    axes[0].bar(x - 0.2, mean, 0.4, label="mean", color="0.7")
    axes[0].bar(x + 0.2, p2p, 0.4, label="peak-to-peak", color="tab:blue")
    axes[0].set(ylabel="contact force [kN]", title="Contact force of every mesh over the window")
    axes[0].set_ylim(0, 1.25 * max(mean + p2p))
    axes[0].legend(loc="upper right", fontsize="small", ncols=2)
    shaft, revolutions = nominal_["order_shaft"], nominal_["revolutions"]
    resolved = [n for n in names if meshes[n].get("order_amplitudes_N")]
    for group, marker, fill in ((resolved, "o", "tab:blue"), ([n for n in names if n not in resolved], "o", "none")):
        axes[1].semilogy([names.index(n) for n in group], [orders[n] for n in group], marker, ls="none", ms=8,
                         mfc=fill, mec="tab:blue",
                         label="amplitude resolved" if group is resolved else
                         f"not resolved in {revolutions} revolution{'s' * (revolutions != 1)}")
    for n in resolved:
        order, amplitude = next(iter(meshes[n]["order_amplitudes_N"].items()))
        axes[1].annotate(f"{amplitude / 1e3:.1f} kN", (names.index(n), orders[n]), xytext=(0, 8),
                         textcoords="offset points", ha="center", fontsize="small")
    axes[1].axhline(1.0 / revolutions, color="0.5", ls=":", label="one cycle per window")
    axes[1].set_ylim(0.5 / revolutions, 8 * max(orders.values()))
    axes[1].set(ylabel=f"cycles per {shaft} revolution", title=f"First mesh order on the {shaft} shaft")
    axes[1].legend(loc="upper right", fontsize="small")
    for ax in axes:
        ax.set_xticks(x, names, rotation=60, ha="right", fontsize="small")
        ax.grid(True, alpha=0.3)
    return save_figure(fig, path)


def _first_order(metrics) -> str:
    amplitudes = metrics.get("order_amplitudes_N")
    if not amplitudes:
        return "- (unresolved)"
    order, value = next(iter(amplitudes.items()))
    return f"{value / 1e3:.1f} (order {order})"

