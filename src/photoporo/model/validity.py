"""Where the linear small-strain model leaves its range, measured at the nodes that matter.

The linear force balance makes (lambda + 2G) eps_kk - b p uniform in r (:mod:`.flow_mechanics`),
so the volumetric strain at a node follows from any cell's: at the drained wall (p = 0, u = 0)
eps_kk(R) = eps_rr(R) = C/(lambda + 2G), at the port (p = P_inj) eps_kk(r0) =
(C + b P_inj)/(lambda + 2G) with eps_tt(r0) = u0/r0. These node values do not depend on the
grid, unlike cell-centre samples, which miss the extremes at the walls by half a cell.
"""

from __future__ import annotations

import numpy as np

VALID_OPTION = ("mechanics='finite-strain' with permeability='kozeny-carman' keeps the porosity "
                "in (0, 1) there; docs/finite_strain.md")


def with_valid_option(msg: str) -> str:
    """A validity message with the option that stays valid appended."""
    return f"{msg} ({VALID_OPTION})"


def node_measures(grid, prm, P: float, p: np.ndarray, u: np.ndarray, eps: np.ndarray):
    """Biot pore volume and largest strain magnitude at the port and the drained wall.

    Args:
        grid: the :class:`photoporo.grid.RadialGrid`. prm: the Parameters. P: P_inj [Pa].
        p: cell pressures [Pa]. u: nodal displacements [m]. eps: cell volumetric strains [-].

    Returns:
        ((phi_eff_port, phi_eff_wall), (strain_port, strain_wall)) [-]: phi + b eps_kk + p/M and
        max(|eps_rr|, |eps_tt|, |eps_kk|) at r0 and at R.
    """
    H = prm.lam + 2.0 * prm.G
    b = prm.b
    eps_wall = (H * eps[-1] - b * p[-1]) / H
    eps_port = (H * eps[0] - b * p[0] + b * P) / H
    ett_port = u[0] / grid.r0
    phi_port = prm.phi + b * eps_port + P / prm.M
    phi_wall = prm.phi + b * eps_wall
    s_port = max(abs(eps_port), abs(ett_port), abs(eps_port - ett_port))
    return (phi_port, phi_wall), (s_port, abs(eps_wall))


def record_node_validity(rec, grid, prm, st) -> None:
    """Update the run record's extremes (min pore volume, max strain) with the node values."""
    (phi_port, phi_wall), (s_port, s_wall) = node_measures(grid, prm, st.P, st.p, st.u, st.eps)
    for phi_n, s_n, r in ((phi_port, s_port, grid.r0), (phi_wall, s_wall, grid.R)):
        if phi_n < rec.min_phi_eff:
            rec.min_phi_eff, rec.min_phi_eff_where = float(phi_n), (st.t, float(r))
        if s_n > rec.max_abs_strain:
            rec.max_abs_strain, rec.max_abs_strain_where = float(s_n), (st.t, float(r))


def record_node_validity_outputs(rec, grid, prm) -> None:
    """:func:`record_node_validity` over the recorded output states, after a run.

    The step loops (Python and compiled) check the cells at every step; the node values are
    taken at the output times (every ``output_interval``) by both, so the engines agree.
    """
    from types import SimpleNamespace

    for t, P, p, u in zip(rec.out_t, rec.out_P, rec.out_p, rec.out_u, strict=True):
        st = SimpleNamespace(t=t, P=P, p=p, u=u, eps=grid.volumetric_strain(u))
        record_node_validity(rec, grid, prm, st)
