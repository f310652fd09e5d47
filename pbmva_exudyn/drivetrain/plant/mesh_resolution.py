"""The meshes of a drivetrain resolved into :class:`~pbmva_exudyn.drivetrain.plant.gear_pair.MeshParameters`.

:func:`resolve_mesh` turns a :class:`~pbmva_exudyn.drivetrain.description.components.GearMesh` into the base
radii, ISO 6336 average stiffness, contact and overlap ratios and damping of its pair;
:func:`resolve_stage` the 2N planet meshes of a planetary stage; :func:`resolve_meshes` all of a
drivetrain's. :func:`~pbmva_exudyn.drivetrain.plant.plant.resolve` keeps their result per description.

Example
-------
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> dt = load_model("models/wind_turbine.toml").drivetrain
>>> p = resolve_mesh(dt, dt.of_type(GearMesh)[0])
>>> round(p.contact_ratio, 4)
1.7415
"""

from __future__ import annotations

import math

from ...gears import geometry, internal, iso6336
from ..description.components import Drivetrain, GearMesh, PlanetaryStage
from .gear_pair import MeshParameters


def equivalent_mass(radius_a: float, inertia_a: float, radius_b: float, inertia_b: float, *more: float) -> float:
    """``m_eq = 1 / sum_i (lever_i^2 / J_i)`` along the line of action [kg].

    Pairs ``(lever, inertia)``: two for a fixed-axis pair (the base radii), three for a planet mesh.

    >>> round(equivalent_mass(0.1, 1.0, 0.2, 4.0), 6)
    50.0
    """
    pairs = (radius_a, inertia_a, radius_b, inertia_b) + more
    return 1.0 / sum(lever**2 / inertia for lever, inertia in zip(pairs[::2], pairs[1::2]))


def resolve_mesh(drivetrain: Drivetrain, mesh: GearMesh, include_absorbers: bool = True) -> MeshParameters:
    """Numbers of a mesh within its drivetrain.

    ``equivalent_mass`` takes the whole inertia of each shaft; the damping takes the m_eq of
    the mesh's ``damping_basis`` (the gear blanks by default, see :class:`GearMesh`).
    """
    driver, driven = drivetrain[mesh.driver], drivetrain[mesh.driven]
    eps = mesh.contact_ratio
    if eps is None:
        eps = geometry.contact_ratio(driver.geometry, driven.geometry)
    iso = iso6336.iso_mesh_stiffness(driver.geometry, driven.geometry, contact_ratio=eps,
                                     c_m=mesh.theoretical_factor, c_r=mesh.blank_factor,
                                     c_b=mesh.basic_rack_factor)
    rb_a, rb_b = driver.geometry.base_radius, driven.geometry.base_radius
    m_eq = equivalent_mass(rb_a, drivetrain.shaft_inertia(driver.shaft, include_absorbers),
                           rb_b, drivetrain.shaft_inertia(driven.shaft, include_absorbers))
    m_damping = m_eq if mesh.damping_basis == "shafts" else equivalent_mass(
        rb_a, driver.blank_inertia, rb_b, driven.blank_inertia)
    return MeshParameters(
        name=mesh.name, driver_shaft=driver.shaft, driven_shaft=driven.shaft,
        driver_radius=rb_a, driven_radius=rb_b, driver_teeth=driver.geometry.teeth,
        shafts=(driver.shaft, driven.shaft), levers=(rb_a, -rb_b), teeth=driver.geometry.teeth,
        reference_shaft=driver.shaft, frame_shaft=None,
        contact_ratio=eps, overlap_ratio=geometry.overlap_ratio(driver.geometry, driven.geometry),
        base_helix_angle=driver.geometry.base_helix_angle, k_ave=iso.k_ave,
        damping=2.0 * mesh.damping_ratio * math.sqrt(iso.k_ave * m_damping),
        equivalent_mass=m_eq, damping_basis=mesh.damping_basis, damping_mass=m_damping, backlash=mesh.backlash,
        constant_stiffness=mesh.constant_stiffness, iso=iso)


def resolve_stage(drivetrain: Drivetrain, stage: PlanetaryStage, include_absorbers: bool = True) -> list:
    """The 2N planet meshes of a planetary stage (see :mod:`pbmva_exudyn.drivetrain.description.planetary`).

    Sun-planet meshes take ISO 6336 of the external pair, ring-planet meshes of the internal
    pair (:func:`pbmva_exudyn.gears.internal.iso_mesh_stiffness`), unless the stage gives their
    K_ave; ``equivalent_mass`` takes all inertia on the mesh's coordinates, the damping the two gear
    bodies (a ring without inertia of its own, or fixed, counts as rigid).
    """
    sun, planet, ring = stage.sun, stage.planet, stage.ring
    numbers = {}
    for kind, gear in (("sun", sun), ("ring", ring)):
        if kind == "sun":
            eps = geometry.contact_ratio(sun, planet)
            iso = iso6336.iso_mesh_stiffness(sun, planet, contact_ratio=eps, c_m=stage.theoretical_factor,
                                             c_r=stage.blank_factor)
        else:
            eps = internal.transverse_contact_ratio(planet, ring)
            iso = internal.iso_mesh_stiffness(planet, ring, contact_ratio=eps, c_m=stage.theoretical_factor,
                                              c_r=stage.blank_factor)
        body = stage.body_inertia(kind) if kind != stage.fixed else 0.0
        flexibility = planet.base_radius**2 / stage.planet_body_inertia
        flexibility += gear.base_radius**2 / body if body > 0 else 0.0
        zeta = stage.damping_ratio if kind == "sun" or stage.ring_damping_ratio is None else stage.ring_damping_ratio
        numbers[kind] = eps, iso, 1.0 / flexibility, zeta, geometry.overlap_ratio(gear, planet), gear.base_radius
    meshes = []
    for layout in stage.mesh_layouts():
        eps, iso, m_damping, zeta, overlap, rb_member = numbers[layout["kind"]]
        given = stage.mesh_stiffness if layout["kind"] == "sun" else (stage.ring_mesh_stiffness or stage.mesh_stiffness)
        k_ave = iso.k_ave if given is None else given
        inertias = [drivetrain.shaft_inertia(s, include_absorbers) for s in layout["shafts"]]
        m_eq = 1.0 / sum(lever**2 / j for lever, j in zip(layout["levers"], inertias))
        meshes.append(MeshParameters(
            name=layout["name"], driver_shaft=layout["driver_shaft"], driven_shaft=layout["driven_shaft"],
            driver_radius=planet.base_radius, driven_radius=rb_member, driver_teeth=planet.teeth,
            shafts=layout["shafts"], levers=layout["levers"], teeth=layout["teeth"],
            reference_shaft=layout["reference_shaft"], frame_shaft=layout["frame_shaft"], phase=layout["phase"],
            contact_ratio=eps, overlap_ratio=overlap, base_helix_angle=planet.base_helix_angle, k_ave=k_ave,
            damping=2.0 * zeta * math.sqrt(k_ave * m_damping), equivalent_mass=m_eq,
            damping_basis="gear_pair", damping_mass=m_damping, backlash=0.0,
            constant_stiffness=stage.constant_stiffness, iso=iso, stage=stage.name))
    return meshes


def resolve_meshes(drivetrain: Drivetrain, include_absorbers: bool = True) -> list[MeshParameters]:
    """:func:`resolve_mesh` for every mesh of the drivetrain in model order, then
    :func:`resolve_stage` for every planetary stage."""
    meshes = [resolve_mesh(drivetrain, m, include_absorbers) for m in drivetrain.of_type(GearMesh)]
    for stage in drivetrain.of_type(PlanetaryStage):
        meshes += resolve_stage(drivetrain, stage, include_absorbers)
    return meshes
