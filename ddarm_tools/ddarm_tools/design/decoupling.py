"""Inertia decoupling report (Youcef-Toumi ch. 3-6; SOURCES §1B, §1C).

Samples the joint-space inertia H(q) (kg m²) of an arm over a grid of its workspace and reports
the coupling ``|h_ij| / sqrt(h_ii h_jj)`` (dimensionless, <= 1 for a positive-definite H) and the
spread of every diagonal term. For six-bar (``parallel_drive``) arms it adds the coefficients of
(6.4) from ddarm_description and, when they do not vanish, the thesis's mass redistribution
(6.3)/(6.5) that decouples the set.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from .errors import DesignInputError


def workspace_grid(arm, points_per_joint: int) -> np.ndarray:
    """Configurations (rad) on a regular grid of the joint limits that satisfy every limit."""
    if points_per_joint < 2:
        raise DesignInputError(f"grid needs >= 2 points per joint, got {points_per_joint}")
    axes = [np.linspace(lo, hi, points_per_joint) for lo, hi in zip(arm.lower, arm.upper)]
    grid = np.array([q for q in itertools.product(*axes) if arm.within_limits(np.array(q))])
    if len(grid) == 0:
        raise DesignInputError(f"{arm.name}: no grid configuration lies inside the joint limits")
    return grid


@dataclass(frozen=True)
class InertiaSurvey:
    """H over a workspace grid: configurations (rad), H (kg m²) and the derived measures."""
    configurations: np.ndarray
    inertia: np.ndarray

    @property
    def coupling(self) -> np.ndarray:
        """|h_ij| / sqrt(h_ii h_jj) at every configuration, shape (N, n, n), zero diagonal."""
        diag = np.sqrt(np.einsum("kii->ki", self.inertia))
        ratio = np.abs(self.inertia) / (diag[:, :, None] * diag[:, None, :])
        ratio[:, np.arange(ratio.shape[1]), np.arange(ratio.shape[1])] = 0.0
        return ratio

    @property
    def max_coupling(self) -> float:
        return float(self.coupling.max())

    @property
    def diagonal_range(self) -> np.ndarray:
        """(min, max) of every h_ii over the grid, shape (n, 2), kg m²."""
        diag = np.einsum("kii->ki", self.inertia)
        return np.column_stack([diag.min(axis=0), diag.max(axis=0)])

    @property
    def diagonal_variation(self) -> np.ndarray:
        """(max - min) / mean of every h_ii over the grid (dimensionless)."""
        diag = np.einsum("kii->ki", self.inertia)
        return np.ptp(diag, axis=0) / diag.mean(axis=0)


def survey_inertia(arm, points_per_joint: int = 7) -> InertiaSurvey:
    grid = workspace_grid(arm, points_per_joint)
    return InertiaSurvey(grid, np.array([arm.inertia_matrix(q) for q in grid]))


def thesis_redistribution(params):
    """The (6.3)/(6.5) mass redistribution of a parallel_drive set, masses per link unchanged
    except that the two coupler halves share their total mass equally:

    - coupler and counter-coupler identical (equal mass, equal mass-centre distance), which with
      a forearm balanced about the elbow (g6 = 0) makes (6.2) hold, (6.3);
    - without a counter-coupler (a five-bar) the forearm mass centre moves behind the elbow,
      g6 = -m5 l3 g5 / (m6 l2), so that (6.2) holds;
    - with a base yaw joint also g2 = g3 = 0 and the lateral offset a2 = (m4 g4 + m5 g5) a3 /
      (m6 l2) of the lower arm and forearm, (6.5).
    Centroidal inertias are kept (the counterweights are taken as point masses on the link axes
    whose own moments are neglected). Returns the new ArmParameters and a list of
    (link, field, old, new) changes.
    """
    if params.kind != "parallel_drive":
        raise DesignInputError(f"{params.name}: the thesis redistribution applies to parallel_drive arms")
    links = dict(params.links)
    upper, crank, coupler, forearm = (params.role(r) for r in ("upper_arm", "crank", "coupler", "forearm"))
    counter = params.role("counter_coupler")
    l2, l3 = upper.length_m, crank.length_m
    if counter is not None:
        mass, com = 0.5 * (counter.mass_kg + coupler.mass_kg), 0.5 * (counter.com_m + coupler.com_m)
        links[counter.name] = replace(counter, mass_kg=mass, com_m=com)
        links[coupler.name] = replace(coupler, mass_kg=mass, com_m=com)
        g6 = 0.0
    else:
        g6 = -coupler.mass_kg * l3 * coupler.com_m / (forearm.mass_kg * l2)
    links[forearm.name] = replace(forearm, com_m=g6)
    if params.base_yaw:
        links[upper.name] = replace(upper, com_m=0.0)
        links[crank.name] = replace(crank, com_m=0.0)
        halves = [links[coupler.name]] + ([links[counter.name]] if counter is not None else [])
        moment = sum(h.mass_kg * h.com_m for h in halves)
        a2 = moment * coupler.lateral_m / (forearm.mass_kg * l2)
        links[upper.name] = replace(links[upper.name], lateral_m=-a2)
        links[forearm.name] = replace(links[forearm.name], lateral_m=-a2)
    changes = []
    for name, new in links.items():
        old = params.links[name]
        for field in ("mass_kg", "com_m", "lateral_m"):
            if getattr(old, field) != getattr(new, field):
                changes.append((name, field, getattr(old, field), getattr(new, field)))
    return replace(params, links=links, name=f"{params.name}_redistributed"), changes
