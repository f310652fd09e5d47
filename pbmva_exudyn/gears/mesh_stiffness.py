"""Time-varying mesh stiffness: Cai-Hayashi for spur pairs (paper eqs. 2, 3, 5-8), sliced for helical pairs.

The mesh position is ``z theta / (2 pi)`` in mesh cycles, ``s`` its fractional part. A
tooth pair in contact for ``eps`` cycles contributes ``k1(u)`` at ``u`` in [0, 1] along its
contact; two pairs carry the load while ``s < eps - 1``. The normalised stiffness averages
exactly 1 over a cycle, so ``K_m = K_ave Kn`` has mean ``K_ave``.

Helical pairs use the thin-slice model: the face width is cut into infinitely many thin spur
gears, the slice at the far face lagging the near one by the overlap ratio ``eps_beta`` in mesh
position, and the slices act in parallel, so ``Kn`` is the spur curve averaged over a window of
``eps_beta`` cycles, ``Kn(s) = 1 + (P(s) - P(s - eps_beta)) / eps_beta`` with ``P`` the periodic
antiderivative of ``Kn_spur - 1`` (piecewise cubic). Cai (1995, "Simulation on the rotational
vibration of helical gears in consideration of the tooth separation phenomenon", ASME J. Mech.
Des. 117(3) 460-469) builds a helical pair's stiffness from the spur pair's along the inclined
contact line; the thin-slice (or "slice") method of tooth contact analysis does the same
numerically. Here the slices have no stiffness of their own beyond the spur curve, which gives
a closed form that one expression tree evaluates every time step. Its mean is exactly 1, its ripple
vanishes at integer ``eps_beta`` and it tends to the spur curve as ``eps_beta -> 0``. Limits: the
slices do not share load along a contact line (no elastic coupling between slices), the face
has no lead crowning or end relief, and the spur curve has no tip relief.

:func:`normalised_stiffness` uses only arithmetic, ``<`` and the operations of an
:class:`Ops` object, so that the same code evaluates numpy arrays (:data:`NUMPY_OPS`) or
records an exudyn symbolic expression (:func:`symbolic_ops`) that the simulator evaluates
compiled in C++.
"""

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

#: Contact ratios the one/two pair model covers, ``lower <= eps < upper``.
CONTACT_RATIO_RANGE = (1.0, 2.0)


@dataclass(frozen=True)
class Ops:
    """The non-arithmetic operations :func:`normalised_stiffness` needs.

    Attributes
    ----------
    mod : callable
        ``mod(x, y)`` with the sign of ``y`` (numpy semantics).
    where : callable
        ``where(cond, a, b)``: ``a`` where ``cond`` holds, else ``b``.
    clip01 : callable
        ``clip01(x)``: ``x`` limited to [0, 1].
    """

    mod: Callable
    where: Callable
    clip01: Callable


NUMPY_OPS = Ops(mod=np.mod, where=np.where, clip01=lambda x: np.clip(x, 0.0, 1.0))


def symbolic_ops() -> Ops:
    """Operations building exudyn symbolic expressions (``exudyn.symbolic``).

    Expressions are only recorded while ``exudyn.symbolic.GetRecording()`` is true
    (exudyn's default); otherwise they collapse to their current values.

    Returns
    -------
    Ops

    Examples
    --------
    >>> import exudyn
    >>> x = exudyn.symbolic.Real('x', 0.0)
    >>> expr = normalised_stiffness(x, 1.75, symbolic_ops())
    >>> x.SetValue(3.2)
    >>> bool(abs(expr.Evaluate() - normalised_stiffness(3.2, 1.75)) < 1e-12)
    True
    """
    import exudyn

    esym = exudyn.symbolic

    def real(value):
        return value if isinstance(value, esym.Real) else esym.Real(float(value))

    def mod(x, y):
        # floor gives numpy's sign convention (esym.mod is C fmod) in few nodes, which matters
        # because the expression tree evaluates every use of the result again
        x = real(x)
        return x - esym.floor(x) if y == 1.0 else x - y * esym.floor(x / y)

    def where(cond, a, b):
        return esym.IfThenElse(real(cond), real(a), real(b))

    def clip01(x):
        # min/max use their argument once; a pair of IfThenElse would evaluate it three times
        return esym.min(esym.Real(1.0), esym.max(esym.Real(0.0), real(x)))

    return Ops(mod=mod, where=where, clip01=clip01)


def _check_ratios(contact_ratio, overlap_ratio):
    lower, upper = CONTACT_RATIO_RANGE
    if not lower <= contact_ratio < upper:
        raise ValueError(f"contact_ratio must be in [{lower}, {upper}), got {contact_ratio!r}")
    if not 0.0 <= overlap_ratio < math.inf:
        raise ValueError(f"overlap_ratio must be finite and >= 0, got {overlap_ratio!r}")


def _cai_hayashi_coefficients(contact_ratio):
    """``scale, a1, a2`` of ``k1(s / eps) = scale (0.55 + a1 s + a2 s^2)`` in the mesh position s."""
    return 1.0 / (0.85 * contact_ratio), 1.8 / contact_ratio, -1.8 / contact_ratio**2


def _across_face(mesh_position, overlap_ratio, antiderivative, ops):
    """Mean over the face, ``(F(s) - F(s - eps_beta)) / eps_beta``, of the slices' values.

    ``antiderivative`` is the antiderivative from 0 of (a spur quantity less its cycle mean) on
    [0, 1), zero at both ends, so that its periodic extension needs only the fractional part.
    """
    if isinstance(mesh_position, (list, tuple)):
        mesh_position = np.asarray(mesh_position, dtype=float)
    near = antiderivative(ops.mod(mesh_position, 1.0))
    # the far face's own mod: from s it would cost a comparison and a second use of s
    far = antiderivative(ops.mod(mesh_position - overlap_ratio, 1.0))
    return (near - far) * (1.0 / overlap_ratio)


def _stiffness_antiderivative(contact_ratio, ops):
    """``P(s) = integral_0^s (Kn_spur - 1)`` on [0, 1) as a function of s: one cubic per pair count."""
    scale, a1, a2 = _cai_hayashi_coefficients(contact_ratio)
    # integrated term by term: k1(s/eps) of the leading pair and k1((s+1)/eps) of the trailing one
    lead = (scale * 0.55 - 1.0, scale * a1 / 2.0, scale * a2 / 3.0)
    trail = (scale * (0.55 + a1 + a2), scale * (a1 + 2.0 * a2) / 2.0, scale * a2 / 3.0)
    both = tuple(p + q for p, q in zip(lead, trail))
    leaving = contact_ratio - 1.0
    # what the trailing pair added before it left at s = eps - 1
    trail_total = leaving * (trail[0] + leaving * (trail[1] + leaving * trail[2]))

    def antiderivative(s):
        return ops.where(s < leaving, s * (both[0] + s * (both[1] + s * both[2])),
                         trail_total + s * (lead[0] + s * (lead[1] + s * lead[2])))

    return antiderivative


def single_pair_stiffness(u, contact_ratio):
    """Normalised stiffness of one tooth pair, k1(u) = (-1.8 u^2 + 1.8 u + 0.55) / (0.85 eps) [-].

    Parameters
    ----------
    u : float or array_like or exudyn symbolic Real
        Position along the pair's contact, 0 at the start, 1 at the end [-].
    contact_ratio : float
        Transverse contact ratio eps [-].

    Examples
    --------
    >>> round(single_pair_stiffness(0.5, 1.7), 6)  # peak: 1 / (0.85 eps)
    0.692042
    """
    # 0.85 is the mean of the quadratic on [0, 1]: each pair averages 1/eps over its contact
    return (-1.8 * u * u + 1.8 * u + 0.55) / (0.85 * contact_ratio)


def normalised_stiffness(mesh_position, contact_ratio, ops=NUMPY_OPS, transition=0.0, overlap_ratio=0.0):
    """Normalised mesh stiffness Kn [-] (paper eqs. 2, 3, 5; helical pairs by slices).

    Parameters
    ----------
    mesh_position : float or array_like or exudyn symbolic Real
        ``z theta / (2 pi)`` in mesh cycles, any real [-].
    contact_ratio : float
        Transverse contact ratio eps, in :data:`CONTACT_RATIO_RANGE` [-].
    ops : Ops, optional
        :data:`NUMPY_OPS` (default) or :func:`symbolic_ops`.
    transition : float, optional
        Width [mesh cycles] of a linear ramp, centred on each jump, over which a pair leaves
        or enters contact. 0 (default) is the paper's jump. The simulator makes it a couple
        of time steps wide (see
        ``pbmva_exudyn.drivetrain.description.settings.SolverSettings.ramp_steps``): a fixed step
        that straddles an exact jump puts its impulse at the wrong instant, an error of the first
        order in the step that scatters with where the jump falls, while a centred ramp keeps the
        impulse (and the mean) of the jump to the second order in its width.
        Not used when ``overlap_ratio > 0``: the helical curve has no jumps.
    overlap_ratio : float, optional
        Overlap ratio eps_beta >= 0 [-], see :func:`pbmva_exudyn.gears.geometry.overlap_ratio`.
        0 (default) is the spur curve; above 0 the spur curve averaged over ``eps_beta`` mesh
        cycles behind ``mesh_position`` (the slice model of the module docstring).

    Returns
    -------
    ndarray or exudyn symbolic Real
        Kn; its mean over one cycle is 1.

    Examples
    --------
    >>> round(float(normalised_stiffness(0.1, 1.75)), 4)  # two pairs in contact
    1.0872
    >>> round(float(normalised_stiffness(0.1, 1.75, overlap_ratio=1.0)), 12)  # whole cycles: flat
    1.0
    """
    _check_ratios(contact_ratio, overlap_ratio)
    if overlap_ratio:
        return 1.0 + _across_face(mesh_position, overlap_ratio, _stiffness_antiderivative(contact_ratio, ops), ops)
    s = ops.mod(mesh_position, 1.0)
    # k1(s/eps) and k1((s+1)/eps) as quadratics in s, in Horner form: the simulator
    # evaluates this expression every time step, and each use of s costs a mod
    scale, a1, a2 = _cai_hayashi_coefficients(contact_ratio)
    one_pair = scale * (0.55 + s * (a1 + a2 * s))
    # the trailing pair entered contact one cycle earlier
    trailing = scale * (0.55 + a1 + a2 + s * (a1 + 2.0 * a2 + a2 * s))
    if not transition:
        return ops.where(s < contact_ratio - 1.0, one_pair + trailing, one_pair)
    inverse = 1.0 / transition
    leaving = ops.clip01((contact_ratio - 1.0) * inverse - s * inverse + 0.5)
    # the ramp of the pair entering at s = 0 (= 1) is cut by the mod: its first half ends a
    # cycle, with the entering pair at k1(0) = 0.55 scale, and its second half starts the next
    entered = ops.clip01(s * inverse + 0.5)
    entering = ops.clip01(s * inverse - inverse + 0.5)
    return entered * one_pair + leaving * trailing + entering * (0.55 * scale)


def pairs_in_contact(mesh_position, contact_ratio, overlap_ratio=0.0) -> np.ndarray:
    """Number of tooth pairs in contact: 1 or 2 (spur), or its mean across the face (helical).

    Parameters
    ----------
    mesh_position : float or array_like
        ``z theta / (2 pi)`` in mesh cycles [-].
    contact_ratio : float
        Transverse contact ratio eps, in :data:`CONTACT_RATIO_RANGE` [-].
    overlap_ratio : float, optional
        Overlap ratio eps_beta >= 0 [-]; 0 (default) for spur gears.

    Returns
    -------
    ndarray of int, or ndarray of float if ``overlap_ratio > 0``
        For a helical pair the pair count averaged over the slices of the face, which is the
        total length of the contact lines times cos(beta_b) / b; its cycle mean is eps.

    Examples
    --------
    >>> pairs_in_contact([0.7, 0.8], 1.75).tolist()
    [2, 1]
    >>> pairs_in_contact([0.0, 0.4], 1.75, overlap_ratio=0.5).round(6).tolist()
    [1.5, 1.8]
    """
    _check_ratios(contact_ratio, overlap_ratio)
    leaving = contact_ratio - 1.0
    if overlap_ratio:
        # integral_0^s (pairs - eps) = s + min(s, eps - 1) - eps s
        return contact_ratio + _across_face(mesh_position, overlap_ratio,
                                            lambda s: np.minimum(s, leaving) - leaving * s, NUMPY_OPS)
    s = np.mod(mesh_position, 1.0)
    return np.where(s < leaving, 2, 1)


def mesh_stiffness(theta, teeth, contact_ratio, k_ave, overlap_ratio=0.0) -> np.ndarray:
    """Time-varying mesh stiffness K_m(theta) = K_ave Kn [N/m].

    Parameters
    ----------
    theta : float or array_like
        Rotation angle [rad] of the gear with ``teeth``.
    teeth : int
        Tooth number of that gear [-]; the mesh period is 2 pi / teeth.
    contact_ratio : float
        Transverse contact ratio eps [-].
    k_ave : float
        Average mesh stiffness [N/m], e.g. :attr:`iso6336.IsoMeshStiffness.k_ave`.
    overlap_ratio : float, optional
        Overlap ratio eps_beta >= 0 [-]; 0 (default) for spur gears.

    Returns
    -------
    ndarray
        K_m [N/m].

    Examples
    --------
    >>> theta = np.linspace(0.0, 2 * np.pi / 50, 10000, endpoint=False)
    >>> round(float(mesh_stiffness(theta, 50, 1.75, 4.5e8).mean() / 4.5e8), 3)
    1.0
    """
    position = teeth * np.asarray(theta, dtype=float) / (2 * math.pi)
    return k_ave * np.asarray(normalised_stiffness(position, contact_ratio, overlap_ratio=overlap_ratio))
