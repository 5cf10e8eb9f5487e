"""The parser, the error policy of ``main`` and the lazy imports of ``photoporo`` (issues 7, 9)."""

import subprocess
import sys

import pytest

from photoporo.cli import main, one_line

HEAVY = ("photoporo.experiment", "scipy.stats", "dask", "distributed", "trackpy", "skimage",
         "matplotlib")


def _modules_after(code: str) -> set[str]:
    """The heavy modules imported by running ``code`` in a fresh interpreter."""
    probe = (f"import sys\n{code}\n"
             f"print(' '.join(m for m in {HEAVY!r} if sys.modules.get(m) is not None))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          check=True)
    return set(proc.stdout.split())


def test_help_imports_nothing_heavy():
    """Building the parser (``photoporo --help``) imports no heavy package, not even pandas."""
    loaded = _modules_after("import photoporo.cli as c\nc.build_parser()\n"
                            "assert 'pandas' not in sys.modules and 'xarray' not in sys.modules")
    assert loaded == set()


def test_simulate_without_figures_imports_no_experiment_dask_or_matplotlib(tmp_path):
    """A ``photoporo simulate --no-figures`` process (sys.argv, as the console script runs)."""
    code = ("from photoporo.cli import main\n"
            f"sys.argv = ['photoporo', 'simulate', '--cells', '10', '--t-end', '0.05', "
            f"'--quiet', '--no-figures', '--out', {str(tmp_path / 'o')!r}]\n"
            "assert main() == 0")
    assert _modules_after(code) == set()
    assert (tmp_path / "o" / "run.nc").is_file()


def test_embedded_main_leaves_dask_importable(tmp_path):
    """main(argv) inside a program that may use dask later does not block it."""
    code = ("from photoporo.cli import main\n"
            "assert main(['params']) == 0\n"
            "import dask")
    _modules_after(code)


def test_help_speaks_to_users_and_python_m_works():
    proc = subprocess.run([sys.executable, "-m", "photoporo", "--help"], capture_output=True,
                          text=True, check=True)
    lines = proc.stdout.splitlines()
    description = lines[lines.index("") + 1]
    assert description.startswith("Photoporomechanics on the command line: simulate")
    assert "thin" not in proc.stdout.lower()
    for command in ("simulate", "params", "plot", "sweep", "phase-diagram", "analyze",
                    "calibrate", "compare"):
        assert command in proc.stdout


def test_phase_help_defaults_equal_the_library():
    """The literal defaults of cli/phase.py (kept literal so --help stays cheap)."""
    from photoporo import phase as pdg
    from photoporo.cli import phase
    from photoporo.parameters import Parameters

    assert phase.TYPICAL_INTERFACIAL_TENSION == pdg.TYPICAL_INTERFACIAL_TENSION
    assert phase.PARTICLE_DIAMETER == pdg.PARTICLE_DIAMETER
    assert phase.TABLE1_K == Parameters().K


def test_one_line_escapes_control_characters_and_strips_newlines():
    assert one_line("bad\n") == "bad"
    assert one_line("a\nb\x1b[31m") == "a\\nb\\x1b[31m"
    assert "\n" not in one_line("x\r\ny")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["analyze", "/nonexistent/frames", "--pixel-size-m", "1e-4", "--frame-rate-hz", "10",
          "--particle-diameter-m", "2e-3", "--out", "{tmp}"], "does not exist"),
        (["analyze", "{tmp}", "--pixel-size-m", "-1", "--frame-rate-hz", "10",
          "--particle-diameter-m", "2e-3", "--out", "{tmp}/o"], "--pixel-size-m = "),
        (["sweep", "--config", "/nonexistent/sweep.toml", "--out", "{tmp}"], "does not exist"),
        (["phase-diagram", "classify", "/nonexistent/experiments.csv", "--out", "{tmp}"],
         "does not exist"),
    ],
)
def test_every_subcommand_turns_bad_input_into_exit_2(argv, fragment, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err, err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_warnings_are_one_line_each_and_none_beside_an_error(capsys, monkeypatch, tmp_path):
    import warnings

    import photoporo.cli.simulate as sim

    def warn_then(args):
        warnings.warn("first\nsecond", UserWarning, stacklevel=1)
        warnings.warn("invalid value encountered in multiply", RuntimeWarning, stacklevel=1)
        if args.preset == "paper":
            return 0
        raise AssertionError

    monkeypatch.setattr(sim, "cmd_params", warn_then)
    assert main(["params"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "photoporo: warning: first\\nsecond"
    assert err[1].startswith("photoporo: warning: invalid value encountered in multiply "
                             "(RuntimeWarning at ")
    assert len(err) == 2

    def warn_then_fail(args):
        warnings.warn("noise", UserWarning, stacklevel=1)
        raise ValueError("bad thing = 3 is out of range")

    monkeypatch.setattr(sim, "cmd_simulate", warn_then_fail)
    assert main(["simulate", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == "photoporo: error: bad thing = 3 is out of range\n"
