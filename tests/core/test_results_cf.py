"""The run file: CF-1.10 global attributes, standard names, units of every parameter, the
validity warnings in the attributes, and lossless zlib compression."""

import json

import netCDF4
import numpy as np
import pytest
import xarray as xr

from photoporo import Numerics, Parameters, read_run, simulate, write_run
from photoporo.results import netcdf_encoding, udunits


@pytest.fixture(scope="module")
def run():
    return simulate(Parameters.paper(), Numerics(cells=20, t_end=0.5, output_interval=0.1))


def test_cf_global_attributes(run, tmp_path):
    write_run(run, tmp_path / "run.nc")
    with netCDF4.Dataset(tmp_path / "run.nc") as nc:
        assert nc.getncattr("Conventions") == "CF-1.10"
        assert "photoporo" in nc.getncattr("history") and "created" in nc.getncattr("history")
        assert nc.getncattr("source").startswith("photoporo ")
        assert "Meng, Li & Juanes" in nc.getncattr("references")
        for name in ("t", "r", "r_node", "t_series"):  # CF 2.5.1: coordinates have no fill
            assert "_FillValue" not in nc.variables[name].ncattrs(), name
        assert nc.variables["t"].getncattr("units") == "s"


def test_every_parameter_attribute_has_its_unit(run):
    units = json.loads(run.attrs["parameter_units"])
    expect = {"Q": "m3 s-1", "eta_o": "Pa s", "eta_w": "Pa s", "k0": "m2", "K": "Pa",
              "M": "Pa", "nu": "1", "r0": "m", "R": "m", "h": "m", "c_sys": "Pa-1",
              "V_sys": "m3", "phi": "1", "S_wc": "1"}
    for name, unit in expect.items():
        assert run.attrs[f"{name}_units"] == unit, name
        assert units[name] == unit, name
    for name in Parameters.__dataclass_fields__:
        assert f"{name}_units" in run.attrs and name in run.attrs
    assert json.loads(run.attrs["numerics_units"])["t_end"] == "s"
    assert udunits("m^3/s") == "m3 s-1" and udunits("1/Pa") == "Pa-1"


def test_validity_warnings_are_in_the_attributes(run, tmp_path):
    # the paper case leaves the small-strain range by t = 0.5 s (strain > 0.1)
    assert run.attrs["validity_warning_count"] >= 1
    assert "small-strain" in run.attrs["validity_warnings"]
    back = read_run(write_run(run, tmp_path / "run.nc"))
    assert back.attrs["validity_warnings"] == run.attrs["validity_warnings"]


def test_zlib_compression_is_lossless_and_smaller(tmp_path):
    """At 100 cells x 51 times the compressed file is smaller (tiny runs pay the per-variable
    HDF5 filter overhead of a few kB; the paper case goes from 2.05 to 1.55 MB)."""
    run = simulate(Parameters.paper(), Numerics(cells=100, t_end=0.5, output_interval=0.01))
    path = write_run(run, tmp_path / "run.nc")
    with netCDF4.Dataset(path) as nc:
        for name in run.data_vars:
            assert nc.variables[name].filters()["zlib"], name
    plain = tmp_path / "plain.nc"
    run.to_netcdf(plain, engine="netcdf4")
    assert path.stat().st_size < plain.stat().st_size
    back = read_run(path)
    for name in run.data_vars:
        np.testing.assert_array_equal(back[name].values, run[name].values)
    assert set(netcdf_encoding(run)) == set(run.data_vars) | set(run.coords)
    xr.testing.assert_identical(back.drop_attrs(), run.drop_attrs())


def test_no_validity_warnings_is_an_empty_attribute(tmp_path):
    """A stiff pack at a low rate stays in the small-strain range: "" and a count of 0."""
    ds = simulate(Parameters.paper(Q="5 mL/min", K="20 MPa", M="100 MPa"),
                  Numerics(cells=10, t_end=0.1))
    assert ds.attrs["validity_warnings"] == "" and ds.attrs["validity_warning_count"] == 0
    assert read_run(write_run(ds, tmp_path / "run.nc")).attrs["validity_warnings"] == ""
