"""Every netCDF file the package writes passes the IOOS compliance checker's CF-1.10 checks.

The default suite checks the linear run.nc; the finite-strain run.nc, a sweep's case Dataset
and the checker's own sensitivity (it reports the NaN _FillValue of issue 20) run with
``-m slow`` (about 4 s a file).

The checker (``compliance-checker``, in the dev extra) ships the CF standard-name table
(``compliance_checker/data/cf-standard-name-table.xml``), so the check runs offline. The files:
``run.nc`` of the linear model and of the finite-strain option (``write_run``), and a sweep's
kept case Dataset (``cases/<id>.nc``, :func:`photoporo.files.write_netcdf_atomic`). Any
*error* (high priority) or *warning* (medium priority) fails the test, except the dimension
order warning of section 2.4: CF *recommends* T, Z, Y, X, and our radial dimension r is
"unknown" to it, so every (t, r) variable gets the warning although (t, r) is that order.
"""

from __future__ import annotations

import pytest

cc_suite = pytest.importorskip("compliance_checker.suite")

from photoporo import Numerics, Parameters, simulate, write_run  # noqa: E402

#: messages accepted, with the reason (see the module docstring)
ACCEPTED = ("spatio-temporal dimensions are not in the recommended order",)


@pytest.fixture(scope="module")
def suite():
    s = cc_suite.CheckSuite()
    s.load_all_available_checkers()
    return s


def _failed(result) -> bool:
    v = result.value  # a bool, or (points scored, points possible)
    return v[0] < v[1] if isinstance(v, tuple) else not v


def _problems(suite, path) -> list[str]:
    """The messages of the failed CF-1.10 checks of high or medium priority (weight >= 2)."""
    results = suite.run_all(suite.load_dataset(str(path)), ["cf:1.10"], skip_checks=[])
    out = []
    for groups, errors in results.values():
        assert not errors, errors
        out.extend(f"{r.name}: {m}" for r in groups if r.weight >= 2 and _failed(r)
                   for m in r.msgs)
    return [m for m in out if not any(a in m for a in ACCEPTED)]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    lin = simulate(Parameters.paper(), Numerics(cells=10, t_end=0.1, output_interval=0.05))
    from photoporo.files import write_netcdf_atomic

    def finite_strain():
        fs = simulate(Parameters.paper(), Numerics(cells=10, t_end=0.1, output_interval=0.05,
                                                   mechanics="finite-strain",
                                                   permeability="kozeny-carman"))
        return write_run(fs, d / "fs.nc")

    return {"run.nc (linear)": lambda: write_run(lin, d / "lin.nc"),
            "run.nc (finite strain)": finite_strain,
            "a sweep's case Dataset": lambda: write_netcdf_atomic(lin, d / "case.nc")}


@pytest.mark.parametrize("which", [
    "run.nc (linear)",  # the default suite checks this one (the checker takes ~4 s a file)
    pytest.param("run.nc (finite strain)", marks=pytest.mark.slow),
    pytest.param("a sweep's case Dataset", marks=pytest.mark.slow)])
def test_cf_checker_finds_no_error_or_warning(suite, files, which):
    assert _problems(suite, files[which]()) == []


@pytest.mark.slow
def test_the_checker_sees_a_fill_value_on_a_coordinate(suite, files, tmp_path):
    """The check itself: the issue-20 defect (a NaN _FillValue on t) is reported."""
    import xarray as xr

    with xr.open_dataset(files["run.nc (linear)"]()) as ds:
        ds.load().to_netcdf(tmp_path / "bad.nc")  # xarray's default: NaN fill on coordinates
    assert any("_FillValue" in m for m in _problems(suite, tmp_path / "bad.nc"))
