"""Fill-reducing orderings of the plane model's coupled factorisations: SuperLU's minimum
degree on A^T + A (the package's :func:`photoporo.plane.linear_solver.factorise`) against
METIS nested dissection (pymetis, which the project does not depend on: ``pip install
pymetis`` for the measurement; without it only the first).

The matrices are the first ones a step solves: the implicit coupling's Jacobian (P_inj, u, p,
S_w; no row exchanges) and the split's sub-problem 1 (P_inj, u, p; diag_pivot_thresh 0.1), of
the README case (:func:`plane_step_limits.case`) after three 1 ms steps from rest, or, with
``--state FILE``, from a pickled :class:`~photoporo.plane.stepper.PlaneState` of that case.
Prints, per matrix and ordering: the factorisation's CPU s (with the ND ordering's own time
given apart), the entries of L + U, a solve's CPU ms, and the relative residual.

Run:  PYTHONPATH=src python benchmarks/plane_orderings.py [--cells 64] [--cells-theta 128]
          [--state FILE.pkl]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the targets (bench_plane.py)

import argparse  # noqa: E402
import pickle  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from plane_step_limits import case  # noqa: E402
from scipy.sparse.linalg import splu  # noqa: E402

import photoporo.plane.linear_solver as ls  # noqa: E402
from photoporo.parameters import Numerics  # noqa: E402
from photoporo.plane.stepper import PlaneStepper  # noqa: E402


def captured_systems(cells: int, cells_theta: int, state: str | None) -> dict:
    """{coupling: (A, b, pivot threshold)}: the first system each coupling's step solves."""
    prm = case()
    out = {}
    orig = ls.ReusedLU.solve

    def grab(self, A, b, rtol=None):
        out.setdefault(key, (A.tocsc(), b.copy(), self.pivot_threshold))
        return orig(self, A, b, rtol)

    ls.ReusedLU.solve = grab
    try:
        for key in ("implicit", "sequential"):
            num = Numerics(cells=cells, cells_theta=cells_theta, geometry="plane", t_end=10.0,
                           output_interval=10.0, plane_coupling=key).resolved(prm)
            stp = PlaneStepper(prm, num)
            if state is not None:
                with open(state, "rb") as f:
                    st = pickle.load(f)  # noqa: S301 (the user's own file)
            else:
                st = stp.initial_state()
                for _ in range(3):
                    st = stp.step(st, 1e-3)
                out.pop(key, None)  # the system of the step below, not of these
            stp.step(st, 2e-3)
    finally:
        ls.ReusedLU.solve = orig
    return out


def measure(A, b, threshold: float, ordering: str) -> dict:
    t0 = time.process_time()
    t_order, perm = 0.0, None
    opts = {"SymmetricMode": True}
    if ordering == "nested dissection":
        import pymetis

        G = (abs(A) + abs(A).T).tocsr()
        G.setdiag(0)
        G.eliminate_zeros()
        t1 = time.process_time()
        perm, _ = pymetis.nested_dissection(pymetis.CSRAdjacency(G.indptr, G.indices))
        t_order = time.process_time() - t1
        perm = np.asarray(perm)
        lu = splu(A[perm][:, perm].tocsc(), permc_spec="NATURAL", diag_pivot_thresh=threshold,
                  options=opts)
    else:
        lu = ls.factorise(A, threshold)  # the package's own factorisation
    t_fact = time.process_time() - t0
    t0 = time.process_time()
    for _ in range(10):
        x = lu.solve(b if perm is None else b[perm])
    t_solve = (time.process_time() - t0) / 10
    if perm is not None:
        xx = np.empty_like(x)
        xx[perm] = x
        x = xx
    return {"factorise_s": round(t_fact, 3), "of_it_ordering_s": round(t_order, 3),
            "LU_entries": int(lu.L.nnz + lu.U.nnz), "solve_ms": round(1e3 * t_solve, 2),
            "residual": float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=64)
    ap.add_argument("--cells-theta", type=int, default=128)
    ap.add_argument("--state", default=None, help="a pickled PlaneState of the README case")
    args = ap.parse_args()
    try:
        import pymetis  # noqa: F401

        orderings = ("minimum degree", "nested dissection")
    except ImportError:
        orderings = ("minimum degree",)
    for coupling, (A, b, thr) in captured_systems(args.cells, args.cells_theta,
                                                  args.state).items():
        for ordering in orderings:
            row = {"matrix": coupling, "unknowns": A.shape[0], "ordering": ordering}
            row.update(measure(A, b, thr, ordering))
            print(row, flush=True)


if __name__ == "__main__":
    main()
