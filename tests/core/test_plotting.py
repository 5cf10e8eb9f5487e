"""Model-run figures: backend neutrality, interior y-limits with the wall marked, formats."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from PIL import Image

from photoporo.figures import check_format, save_figure
from photoporo.plotting import figure_pressure_saturation, figure_profiles, write_run_figures


def _run_like(n: int = 60) -> xr.Dataset:
    """A hand-made Dataset shaped like a run: eps_kk within +-0.1 inside, -0.78 at the wall."""
    R, r0 = 0.053, 0.004
    r_node = np.linspace(r0, R, n + 1)
    r = 0.5 * (r_node[1:] + r_node[:-1])
    t = np.array([0.2, 1.2, 2.2, 3.2, 4.2, 6.0])
    x = (r - r0) / (R - r0)
    eps = np.tile(0.1 - 0.2 * x, (t.size, 1))
    eps[:, -1] = -0.78
    p = np.outer(1 + t, 3e5 * (1 - x))
    S = np.clip(np.outer(t / 6, 1 - x), 0, 1)
    ts = np.linspace(0, 6, 50)
    return xr.Dataset(
        {"eps_kk": (("t", "r"), eps), "p": (("t", "r"), p), "S_w": (("t", "r"), S),
         "u_r": (("t", "r_node"), np.outer(t, 1e-3 * (1 - r_node / R))),
         "delta_sigma_eff": (("t", "r"), 1e5 * eps),
         "P_inj_series": (("t_series",), 3e5 * ts / 6)},
        coords={"t": t, "r": r, "r_node": r_node, "t_series": ts},
        attrs={"R": R, "breakthrough_time_s": 2.1, "Q": 100e-6 / 60, "eta_o": 291.3,
               "K": 2e5, "q_tilde": 9.78},
    )


def test_import_does_not_choose_a_backend():
    """A notebook's backend survives ``import photoporo.plotting`` (no matplotlib.use)."""
    code = ("import matplotlib; matplotlib.use('svg'); import photoporo.plotting, sys; "
            "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend(); "
            "assert 'matplotlib.pyplot' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_profile_limits_come_from_the_interior_and_the_wall_is_marked():
    ds = _run_like()
    fig = figure_profiles(ds, "eps_kk")
    lo, hi = fig.axes[0].get_ylim()
    assert -0.2 < lo < -0.1 and 0.1 < hi < 0.2  # the interior's +-0.1 (10 % padding)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert len(texts) == len(fig.axes) and all("-0.78" in t for t in texts)
    assert "Q = 100 mL/min" in fig._suptitle.get_text()


def test_profile_figure_redrawn_in_place_matches_a_new_one():
    ds = _run_like()
    fresh = figure_profiles(ds, "delta_sigma_eff", scale=1e-3)
    reused = figure_profiles(ds, "delta_sigma_eff", scale=1e-3,
                             fig=figure_profiles(ds, "u_r", interior_limits=False))
    assert fresh.axes[0].get_ylim() == pytest.approx(reused.axes[0].get_ylim())
    assert [len(ax.lines) for ax in fresh.axes] == [len(ax.lines) for ax in reused.axes]


def test_fig4_has_a_time_colour_bar_and_a_case_label():
    fig = figure_pressure_saturation(_run_like())
    assert len(fig.axes) == 4  # three panels and the colour bar
    assert fig.axes[3].get_ylabel().startswith("t [s]")
    assert "291.3" in fig._suptitle.get_text()
    colours = {tuple(np.round(line.get_color(), 3)) for line in fig.axes[1].lines}
    assert len(colours) == len(fig.axes[1].lines)  # one colour per profile time


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("pdf", b"%PDF"),
                                        ("svg", b"<?xml")])
def test_write_run_figures_in_each_format(tmp_path, fmt, magic):
    paths = write_run_figures(_run_like(), tmp_path, fmt=fmt)
    assert [p.suffix for p in paths] == [f".{fmt}"] * 4
    for p in paths:
        assert p.read_bytes()[:5].startswith(magic)
    if fmt == "png":
        with Image.open(paths[0]) as im:
            assert im.info["dpi"][0] == pytest.approx(300, abs=0.5)
            assert im.size == (3600, 1170)  # 12 x 3.9 inches at 300 dpi


def test_save_figure_replaces_the_suffix_and_rejects_unknown_formats(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure()
    fig.add_subplot().plot([0, 1])
    assert save_figure(fig, tmp_path / "a.png", fmt="svg") == tmp_path / "a.svg"
    assert (tmp_path / "a.svg").is_file() and not (tmp_path / "a.png").exists()
    with pytest.raises(ValueError, match="figure format = 'jpeg'.*png, pdf, svg"):
        check_format("jpeg")


def test_fig4_profile_times_show_the_evolution_and_are_the_marked_times():
    """Six of the eight profiles before breakthrough (2.1 s), two after; panel (a) marks
    exactly those times; p(r) is drawn to the wall value p(R) = 0, inside the axes."""
    from photoporo.plotting import profile_times

    t = np.round(np.arange(0.05, 6.0001, 0.05), 10)
    ds = _run_like()
    ds = ds.interp(t=t, kwargs={"fill_value": "extrapolate"})
    times = profile_times(ds)
    assert len(times) == 8 and sum(tt <= 2.1 + 1e-9 for tt in times) == 6
    np.testing.assert_allclose(times[:6], np.linspace(0, 2.1, 7)[1:], atol=0.025)
    fig = figure_pressure_saturation(ds)
    marked = fig.axes[0].collections[0].get_offsets()[:, 0]
    np.testing.assert_allclose(marked, times)
    ax = fig.axes[1]
    assert ax.get_ylim()[0] <= 0.0
    assert all(line.get_ydata()[-1] == 0.0 and line.get_xdata()[-1] == 1.0 for line in ax.lines)


def test_sign_rule_flips_where_the_magnitudes_cross():
    """sigma'_r = -1 + r, sigma'_t = 0.5 (|s_t| = |s_r| at r = 0.5 and r = 1.5): the flips are
    found there (linear data: interpolation exact), and Fig. 8b marks them and draws
    sigma'_t - sigma'_r beside delta sigma'."""
    from photoporo.plotting import sign_rule_flips

    r = np.linspace(0.01, 2.01, 41)  # no node on a crossing or on the kink of |s_r| at 1
    flips = sign_rule_flips(r, -1.0 + r, np.full_like(r, 0.5))
    np.testing.assert_allclose(flips, [0.5, 1.5], atol=1e-12)
    d = np.array([1.0, 0.0, -1.0, -1.0, 0.0, 0.0, 2.0])  # zeros on nodes: one flip each
    assert sign_rule_flips(np.arange(7.0), np.full(7, 5.0), 5.0 + d) == [1.0, 4.0]
    ds = _run_like()
    x = ds.r.values / ds.attrs["R"]
    s_r = np.tile(-2e4 * (1 - x), (ds.sizes["t"], 1))
    s_t = np.full_like(s_r, 1e4)
    ds["sigma_rr_eff"] = (("t", "r"), s_r)
    ds["sigma_tt_eff"] = (("t", "r"), s_t)
    fig = figure_profiles(ds, "delta_sigma_eff", scale=1e-3, sign_rule=True)
    vlines = [ln for ln in fig.axes[0].lines if ln.get_linestyle() == ":"]
    assert len(vlines) == 1 and vlines[0].get_xdata()[0] == pytest.approx(0.5, abs=1e-9)
    assert any("flips the sign" in t.get_text() for t in fig.texts)
