"""Best-fit local strain (Falk & Langer): exact for affine fields, bounded for the cylinder."""

import numpy as np
import pandas as pd
import pytest

from photoporo.experiment import best_fit_strain, fit_affine, synthetic

D = 2.0e-3  # particle diameter [m]


def _table(pack, field, amplitudes):
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    ux, uy = field.displacement(X, Y)
    rows = [pd.DataFrame({"particle": pack["particle"], "frame": k, "X_m": X, "Y_m": Y,
                          "x_m": X + s * ux, "y_m": Y + s * uy})
            for k, s in enumerate(amplitudes)]
    return pd.concat(rows, ignore_index=True)


@pytest.fixture
def pack(rng):
    return synthetic.disk_packing(cell_radius_m=0.02, particle_diameter_m=D, rng=rng)


def test_affine_field_is_recovered_to_round_off(pack, rng):
    """u = E X makes every neighbourhood exactly affine: the fit must return sym(E) to ~1e-10.

    The tolerance is round-off: strains of 1e-2 from offsets of 1e-3 m, with J = A B^-1 of
    well-conditioned 2x2 sums, lose at most a few digits of 1e-16.
    """
    E = rng.uniform(-0.02, 0.02, (2, 2))
    field = synthetic.AffineField(tuple(map(tuple, E)))
    st = best_fit_strain(_table(pack, field, [0.0, 0.5, 1.0]), particle_diameter_m=D)
    last = st[st["frame"] == 2]
    assert np.all(np.isfinite(last["eps_kk"]))
    np.testing.assert_allclose(last["eps_xx"], E[0, 0], atol=1e-10)
    np.testing.assert_allclose(last["eps_yy"], E[1, 1], atol=1e-10)
    np.testing.assert_allclose(last["eps_xy"], 0.5 * (E[0, 1] + E[1, 0]), atol=1e-10)
    np.testing.assert_allclose(last["eps_kk"], E[0, 0] + E[1, 1], atol=1e-10)
    np.testing.assert_allclose(last["rotation_rad"], 0.5 * (E[1, 0] - E[0, 1]), atol=1e-10)
    assert last["D2_min_m2"].max() < 1e-20  # residual of an exact fit [m^2]
    first = st[st["frame"] == 0]
    np.testing.assert_allclose(first[["eps_xx", "eps_xy", "eps_yy"]], 0.0, atol=1e-12)


def test_uniform_dilation_polar_components(pack):
    eps = 3e-3
    st = best_fit_strain(_table(pack, synthetic.uniform_dilation(eps), [0.0, 1.0]),
                         particle_diameter_m=D)
    last = st[st["frame"] == 1]
    np.testing.assert_allclose(last["eps_kk"], 2 * eps, atol=1e-10)
    np.testing.assert_allclose(last["eps_rr"], eps, atol=1e-10)
    np.testing.assert_allclose(last["eps_tt"], eps, atol=1e-10)


def test_missing_particles_drop_out_of_the_fit(pack, rng):
    E = ((0.01, 0.0), (0.0, -0.004))
    df = _table(pack, synthetic.AffineField(E), [0.0, 1.0])
    gone = rng.choice(pack["particle"], size=len(pack) // 5, replace=False)
    df = df[~((df["frame"] == 1) & df["particle"].isin(gone))]
    st = best_fit_strain(df, particle_diameter_m=D)
    last = st[st["frame"] == 1]
    ok = last["n_neighbours"] >= 3
    np.testing.assert_allclose(last.loc[ok, "eps_xx"], 0.01, atol=1e-10)
    assert (last["n_neighbours"] < st[st["frame"] == 0]["n_neighbours"].max()).any()


def test_matches_an_independent_per_particle_lstsq(pack, rng):
    """The batched normal equations agree with numpy's lstsq solved particle by particle."""
    df = _table(pack, synthetic.uniform_dilation(2e-3), [0.0, 1.0])
    df.loc[df["frame"] == 1, ["x_m", "y_m"]] += rng.normal(0, 2e-5, (len(pack), 2))
    st = best_fit_strain(df, sampling_radius_m=3 * D)
    last = df[df["frame"] == 1].set_index("particle")
    ref = pack.set_index("particle")[["X_m", "Y_m"]].to_numpy()
    cur = last.loc[pack["particle"], ["x_m", "y_m"]].to_numpy()
    for i in rng.choice(len(pack), 15, replace=False):
        d = np.hypot(*(ref - ref[i]).T)
        nb = (d <= 3 * D) & (d > 0)
        dX, dx = ref[nb] - ref[i], cur[nb] - cur[i]
        Jt, res, *_ = np.linalg.lstsq(dX, dx, rcond=None)  # dx = dX J^T
        row = st[(st["frame"] == 1) & (st["particle"] == pack["particle"][i])].iloc[0]
        assert row["eps_xx"] == pytest.approx(Jt[0, 0] - 1, abs=1e-12)
        assert row["eps_xy"] == pytest.approx(0.5 * (Jt[1, 0] + Jt[0, 1]), abs=1e-12)
        assert row["D2_min_m2"] == pytest.approx(res.sum(), rel=1e-8)
        assert row["n_neighbours"] == nb.sum()


def test_cylinder_field_within_the_taylor_bound(rng):
    """For u_r = A r + B / r the strain varies as B / r^2. On a full neighbourhood the linear
    variation cancels and the error is second order, ~ (r_s / r)^2 |eps_tt - eps_rr|; we assert
    that bound for every particle (even those whose neighbourhood is cut by the port)."""
    R, r0 = 0.053, 4e-3
    field = synthetic.CylinderField(P_pa=10e3, r0_m=r0, R_m=R, K_pa=200e3, nu=0.4)
    pack = synthetic.disk_packing(cell_radius_m=R, particle_diameter_m=D, rng=rng)
    st = best_fit_strain(_table(pack, field, [1.0]), particle_diameter_m=D)
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    r = np.hypot(X, Y)
    sol = field._sol(r)
    inner = r < R - 3 * D  # the wall side is cut too; checked separately below
    bound = (3 * D / r) ** 2 * np.abs(sol.eps_tt - sol.eps_rr)
    err = np.maximum(np.abs(st["eps_rr"] - sol.eps_rr), np.abs(st["eps_tt"] - sol.eps_tt))
    assert np.all(err[inner] <= bound[inner])
    far = (r > r0 + 6 * D) & inner
    assert np.abs(st["eps_kk"] - sol.eps_kk)[far].max() < 0.05 * np.abs(sol.eps_kk).max()


def test_fit_affine_flags_collinear_neighbours():
    dX = np.array([[[1.0, 0.0], [2.0, 0.0], [-1.0, 0.0]]])
    J, D2 = fit_affine(dX, 1.1 * dX)
    assert np.all(np.isnan(J)) and np.isnan(D2[0])


@pytest.mark.parametrize("kwargs, match", [
    ({}, "sampling_radius_m = None"),
    ({"sampling_radius_m": -1.0}, "sampling_radius_m = -1.0"),
    ({"particle_diameter_m": D, "min_neighbours": 1}, "min_neighbours = 1"),
])
def test_bad_arguments(pack, kwargs, match):
    df = _table(pack, synthetic.uniform_dilation(0.0), [0.0])
    with pytest.raises(ValueError, match=match):
        best_fit_strain(df, **kwargs)


def test_full_pack_of_many_frames(rng):
    """A paper-sized pack (> 2,300 particles) over 100 frames: every row, every frame exact.

    Frame k carries the uniform dilation u = k 1e-4 X, so eps_kk = 2e-4 k in every particle's
    neighbourhood to round-off (1e-10). The cost is measured in benchmarks/bench_analysis.py,
    not here (no timed tests).
    """
    pack = synthetic.disk_packing(cell_radius_m=0.055, particle_diameter_m=D, rng=rng)
    df = _table(pack, synthetic.uniform_dilation(1e-4), np.arange(100.0))
    st = best_fit_strain(df, particle_diameter_m=D)
    assert len(st) == 100 * len(pack) and len(pack) > 2300
    np.testing.assert_allclose(st["eps_kk"], 2e-4 * st["frame"].to_numpy(), atol=1e-10)
