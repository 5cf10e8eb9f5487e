"""The finite-strain option's settings: one-line errors, --set and case files, run.nc fields."""

import pytest
import xarray as xr

from photoporo import Numerics
from photoporo.cli import main


@pytest.mark.parametrize(("changes", "fragment"), [
    ({"mechanics": "large"}, "mechanics = 'large' is not valid; choose one of linear, "
                             "finite-strain"),
    ({"mechanics": "finite-strain", "permeability": "cubic"}, "permeability = 'cubic' is not"),
    ({"permeability": "kozeny-carman"}, "needs mechanics = 'finite-strain'"),
    ({"mechanics": "finite-strain", "coupling": "sequential"},
     "coupling = 'sequential' is not available with mechanics = 'finite-strain'"),
    ({"mechanics": "finite-strain", "skeleton": "mooney"},
     "skeleton = 'mooney' is not valid; choose one of ehlers-eipper, neo-hookean"),
    ({"mechanics": "finite-strain", "grid_grading": 0.5},
     r"grid_grading = 0.5 is out of range; valid range is \[1, 1000\]"),
    ({"grid_grading": 5.0}, "grid_grading = 5.0 needs mechanics = 'finite-strain'"),
])
def test_bad_settings_are_one_line_value_errors(changes, fragment):
    with pytest.raises(ValueError, match=fragment) as exc:
        Numerics(**changes)
    assert "\n" not in str(exc.value)


def test_cli_set_runs_the_finite_strain_model(tmp_path):
    out = tmp_path / "fs"
    assert main(["simulate", "--cells", "20", "--t-end", "0.2", "--set", "output_interval=0.1",
                 "--set", "mechanics=finite-strain", "--set", "permeability=kozeny-carman",
                 "--out", str(out), "--quiet", "--no-figures"]) == 0
    with xr.open_dataset(out / "run.nc") as ds:
        for name, unit in (("r_current", "m"), ("J", "1"), ("n", "1"), ("k", "m2")):
            assert ds[name].attrs["units"] == unit
        assert ds.attrs["mechanics"] == "finite-strain"
        assert float(ds.J.min()) > 0.6
    import json
    s = json.loads((out / "summary.json").read_text())
    assert s["validity_warnings"] == []  # the linear model's small-strain range does not apply


def test_case_file_selects_the_option(tmp_path):
    cfg = tmp_path / "case.toml"
    cfg.write_text('[numerics]\ncells = 12\nt_end = 0.1\nmechanics = "finite-strain"\n')
    out = tmp_path / "o"
    assert main(["simulate", "--config", str(cfg), "--out", str(out), "--quiet",
                 "--no-figures"]) == 0
    with xr.open_dataset(out / "run.nc") as ds:
        assert "J" in ds


def test_bad_option_on_the_command_line_exits_2(tmp_path, capsys):
    assert main(["simulate", "--set", "mechanics=big", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "mechanics = 'big'" in err and "Traceback" not in err
