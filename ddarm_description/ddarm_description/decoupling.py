"""Decoupling conditions of the MIT six-bar (thesis (6.2)-(6.5), SOURCES §1C).

With the link roles of ``parallel_drive`` (thesis numbering: 2 upper arm, 3 crank, 4 counter
coupler, 5 coupler, 6 forearm), lateral offsets y_i and mass-centre distances g_i:

    G12 = c12 sin α2,  c12 = m2 y2 g2 - m4 y4 g4 + m5 y5 g5 + m6 y6 l2
    G13 = c13 sin α3,  c13 = m3 y3 g3 + m4 y4 l3 + m5 y5 l3 + m6 y6 g6
    G23 = c23 cos(α3 - α2),  c23 = m5 l3 g5 + m6 l2 g6 - m4 l3 g4

With the thesis's y2 = y6 = -a2, y3 = y5 = +a3, y4 = -a3 these are the rows of (6.4); c13 also
carries the link-3 term m3 a3 g3 that the thesis drops by assuming g3 = 0 (SOURCES §3B-7).

A mass centre off its link's axis by n_i (``com_normal_m``, in the plane, towards the axis turned
by +90°; the thesis's links have none) adds the terms in quadrature:

    G12 += d12 cos α2,  d12 = m2 y2 n2 + m4 y4 n4 + m5 y5 n5
    G13 += d13 cos α3,  d13 = m3 y3 n3 + m6 y6 n6
    G23 += s23 sin(α3 - α2),  s23 = m5 l3 n5 + m4 l3 n4 - m6 l2 n6

so a balance error across the forearm couples joints 2 and 3 most where (6.1)'s c23 term vanishes,
at α3 - α2 = ±90° (test ``test_off_axis_mass_centres_add_the_quadrature_terms``).

A link whose principal direction is off its joint axis (``inertia_products_kg_m2``: I_xy, I_xz,
I_yz in its frame; the thesis's decoupling assumes none, YT §3.5, §6.2.3) couples the base by its
centroidal rotation, in the same two quadratures, summed over the links turning with α2 (2, 4, 5)
and with α3 (3, 6):

    c12 -= Σ I_xy,  d12 -= Σ I_yz   (links 2, 4, 5);   c13 -= Σ I_xy,  d13 -= Σ I_yz   (links 3, 6)

I_xz enters only the base's own inertia G11, and no product enters G23.
"""
from __future__ import annotations

from dataclasses import dataclass

from .params import ArmParameters


@dataclass(frozen=True)
class DecouplingResiduals:
    """Coefficients of the off-diagonal inertia terms (kg m²) and the (6.5) ratio."""
    c12: float | None         # None without a base yaw joint (no base coupling exists)
    c13: float | None
    c23: float
    ratio_6_5: float | None   # (m6/m4)(l2/g4)(a2/a3); 2 when decoupled with identical links 4, 5
    d12: float | None = None  # the terms of mass centres off their links' axes (module docstring)
    d13: float | None = None
    s23: float = 0.0

    def max_abs(self) -> float:
        return max(abs(c) for c in (self.c12, self.c13, self.c23, self.d12, self.d13, self.s23) if c is not None)


def decoupling_residuals(params: ArmParameters) -> DecouplingResiduals:
    if params.kind != "parallel_drive":
        raise ValueError(f"{params.name}: decoupling conditions (6.2)-(6.5) apply to parallel_drive arms")
    up, cr, co, fa = (params.role(r) for r in ("upper_arm", "crank", "coupler", "forearm"))
    cc = params.role("counter_coupler")
    m4, y4, g4 = (cc.mass_kg, cc.lateral_m, cc.com_m) if cc is not None else (0.0, 0.0, 0.0)
    l2, l3 = up.length_m, cr.length_m
    c12 = (up.mass_kg * up.lateral_m * up.com_m - m4 * y4 * g4 + co.mass_kg * co.lateral_m * co.com_m
           + fa.mass_kg * fa.lateral_m * l2)
    c13 = (cr.mass_kg * cr.lateral_m * cr.com_m + m4 * y4 * l3 + co.mass_kg * co.lateral_m * l3
           + fa.mass_kg * fa.lateral_m * fa.com_m)
    c23 = co.mass_kg * l3 * co.com_m + fa.mass_kg * l2 * fa.com_m - m4 * l3 * g4
    n4 = cc.com_normal_m if cc is not None else 0.0
    d12 = up.mass_kg * up.lateral_m * up.com_normal_m + m4 * y4 * n4 + co.mass_kg * co.lateral_m * co.com_normal_m
    d13 = cr.mass_kg * cr.lateral_m * cr.com_normal_m + fa.mass_kg * fa.lateral_m * fa.com_normal_m
    s23 = co.mass_kg * l3 * co.com_normal_m + m4 * l3 * n4 - fa.mass_kg * l2 * fa.com_normal_m
    # a product of inertia about the link's own axes adds to the same residual as its mass moment
    products_12 = [link.inertia_products_kg_m2 for link in (up, cc, co) if link is not None]
    products_13 = [link.inertia_products_kg_m2 for link in (cr, fa)]
    c12 -= sum(ixy for ixy, _, _ in products_12)
    d12 -= sum(iyz for _, _, iyz in products_12)
    c13 -= sum(ixy for ixy, _, _ in products_13)
    d13 -= sum(iyz for _, _, iyz in products_13)
    ratio = None
    if cc is not None and g4 != 0.0 and co.lateral_m != 0.0:
        a2, a3 = -fa.lateral_m, co.lateral_m
        ratio = (fa.mass_kg / m4) * (l2 / g4) * (a2 / a3)
    if not params.base_yaw:
        return DecouplingResiduals(None, None, c23, None, s23=s23)
    return DecouplingResiduals(c12, c13, c23, ratio, d12, d13, s23)
