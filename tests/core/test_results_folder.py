"""photoporo.results_folder: manifest checks, the swap, recovery after kills, the lock."""

import json
import math
import os

import netCDF4
import pytest

from photoporo import Numerics, Parameters, read_run, simulate
from photoporo.results import write_run, write_summary
from photoporo.results_folder import (
    MANIFEST,
    read_manifest,
    recover,
    transaction,
    verify,
)


def _commit(folder, files):
    with transaction(folder) as txn:
        for name, text in files.items():
            (txn.stage / name).write_text(text)
        run_id = txn.run_id
    return run_id


def test_a_new_run_replaces_every_file_of_the_old_one(tmp_path):
    folder = tmp_path / "r"
    first = _commit(folder, {"run.nc": "1", "fig4_a.png": "old figure"})
    assert verify(folder) == first
    second = _commit(folder, {"run.nc": "2"})
    assert sorted(os.listdir(folder)) == [MANIFEST, "run.nc"]  # the old figure is gone
    assert verify(folder) == second != first
    assert sorted(os.listdir(tmp_path)) == ["r"]  # the lock file is removed at the end


def test_verify_names_the_file_that_does_not_belong(tmp_path):
    folder = tmp_path / "r"
    _commit(folder, {"run.nc": "1", "summary.json": "{}"})
    (folder / "summary.json").write_text('{"other": 1}')
    with pytest.raises(ValueError, match="summary.json differs from the file of run"):
        verify(folder)
    (folder / "summary.json").write_text("[]")  # same size as the original: the checksum
    with pytest.raises(ValueError, match="summary.json differs from the file of run"):
        verify(folder)
    (folder / "summary.json").unlink()
    with pytest.raises(ValueError, match="summary.json of run .* is missing"):
        verify(folder)
    with pytest.raises(ValueError, match="not listed"):
        verify(folder, ("notes.txt",))
    assert verify(tmp_path) is None  # no manifest: nothing to check


def test_an_error_inside_leaves_the_old_run(tmp_path):
    folder = tmp_path / "r"
    first = _commit(folder, {"run.nc": "1"})
    with pytest.raises(RuntimeError), transaction(folder) as txn:
        (txn.stage / "run.nc").write_text("half")
        raise RuntimeError
    assert verify(folder) == first and (folder / "run.nc").read_text() == "1"
    assert sorted(os.listdir(tmp_path)) == ["r"]  # the lock file is removed at the end


def test_recovery_finishes_a_swap_cut_between_its_two_renames(tmp_path):
    folder = tmp_path / "r"
    _commit(folder, {"run.nc": "old"})
    # stage a complete new run by hand, then do only the first rename of the swap
    new_id = _commit(tmp_path / "staged", {"run.nc": "new"})
    os.rename(tmp_path / "staged", tmp_path / f".r.new-{new_id}")
    os.rename(folder, tmp_path / f".r.old-{new_id}")
    (tmp_path / ".r.new-deadbeef").mkdir()  # an unfinished stage of a killed run
    (tmp_path / ".r.new-deadbeef" / "run.nc").write_text("partial")
    recover(folder)
    assert verify(folder) == new_id and (folder / "run.nc").read_text() == "new"
    assert sorted(p for p in os.listdir(tmp_path) if p.startswith(".r.")) == []  # no lock file left


def test_recovery_removes_leftovers_and_keeps_the_whole_old_run(tmp_path):
    folder = tmp_path / "r"
    first = _commit(folder, {"run.nc": "old"})
    (tmp_path / ".r.new-0123").mkdir()
    (tmp_path / ".r.old-4567").mkdir()
    (folder / ".run.nc.abcd.part").write_text("partial")
    recover(folder)
    assert verify(folder) == first
    assert not (tmp_path / ".r.new-0123").exists() and not (tmp_path / ".r.old-4567").exists()
    assert not (folder / ".run.nc.abcd.part").exists()


def test_a_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path):
    folder = tmp_path / "r"
    with transaction(folder) as txn:
        (txn.stage / "run.nc").write_text("1")
        with pytest.raises(ValueError, match="is in use by another photoporo run"), \
                transaction(folder):
            pass
    assert verify(folder)


def test_manifest_is_strict_json_with_sizes_and_checksums(tmp_path):
    folder = tmp_path / "r"
    _commit(folder, {"run.nc": "abc"})
    m = read_manifest(folder)
    assert m["files"]["run.nc"]["bytes"] == 3
    assert m["files"]["run.nc"]["sha256"] == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")  # sha256("abc")


def test_no_nan_in_netcdf_attributes_nor_summary_json(tmp_path):
    ds = simulate(Parameters.paper(), Numerics(cells=10, t_end=0.1))
    assert math.isnan(ds.attrs["breakthrough_time_s"])  # no breakthrough in 0.1 s
    path = write_run(ds, tmp_path / "run.nc")
    with netCDF4.Dataset(path) as nc:
        for name in nc.ncattrs():
            value = nc.getncattr(name)
            if isinstance(value, float):
                assert math.isfinite(value), name
        assert json.loads(nc.getncattr("non_finite_attributes")) == {
            "breakthrough_time_s": "NaN"}
    assert math.isnan(read_run(path).attrs["breakthrough_time_s"])
    text = write_summary(ds, tmp_path / "summary.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    s = json.loads(text)
    assert s["breakthrough_time_s"] is None
    assert s["null_means"] == {"breakthrough_time_s": "no water reached R before t_end"}


def test_a_symlinked_folder_is_replaced_where_it_points(tmp_path):
    real = tmp_path / "real"
    _commit(real, {"run.nc": "1"})
    (tmp_path / "link").symlink_to(real)
    second = _commit(tmp_path / "link", {"run.nc": "2"})
    assert (tmp_path / "link").is_symlink() and verify(tmp_path / "link") == second
    assert not [p for p in os.listdir(tmp_path) if ".old-" in p or ".new-" in p]


def test_recovery_does_not_finish_a_swap_with_an_incomplete_stage(tmp_path):
    """A hand-made incomplete ``.new-<id>`` (its manifest names a file that is not there)
    beside the ``.old-<id>`` of a whole run: recover must not swap it in. The reference is
    the bytes the old run was written with, not anything recover computes."""
    folder = tmp_path / "r"
    old_id = _commit(folder, {"run.nc": "old run", "summary.json": "{}"})
    new_id = _commit(tmp_path / "staged", {"run.nc": "new run", "summary.json": "{}"})
    (tmp_path / "staged" / "summary.json").unlink()  # the stage lost a file it lists
    os.rename(tmp_path / "staged", tmp_path / f".r.new-{new_id}")
    os.rename(folder, tmp_path / f".r.old-{new_id}")
    recover(folder)
    assert (folder / "run.nc").read_text() == "old run"  # the whole old run is back
    assert verify(folder) == old_id
    assert sorted(os.listdir(tmp_path)) == ["r"]


def test_recovery_refuses_a_stage_without_a_manifest(tmp_path):
    folder = tmp_path / "r"
    old_id = _commit(folder, {"run.nc": "old run"})
    stage = tmp_path / ".r.new-0123456789abcdef0123456789abcdef"
    stage.mkdir()
    (stage / "run.nc").write_text("half a run")
    os.rename(folder, tmp_path / ".r.old-0123456789abcdef0123456789abcdef")
    recover(folder)
    assert (folder / "run.nc").read_text() == "old run" and verify(folder) == old_id


def test_a_reader_removes_the_stage_of_a_killed_run(tmp_path):
    """``read_run`` (what ``plot`` and ``compare`` call) cleans a killed writer's stage."""
    from photoporo.results_folder import prepare_to_read

    folder = tmp_path / "r"
    _commit(folder, {"run.nc": "1"})
    killed = tmp_path / ".r.new-ffffffffffffffffffffffffffffffff"
    killed.mkdir()
    (killed / "run.nc").write_text("partial")
    (folder / ".run.nc.1234.part").write_text("partial")
    prepare_to_read(folder)
    assert sorted(os.listdir(tmp_path)) == ["r"]
    assert sorted(os.listdir(folder)) == [MANIFEST, "run.nc"]


def test_a_legal_long_folder_name_gets_staging_names_under_255_bytes(tmp_path):
    name = "a" * 250  # legal on ext4 / APFS / NTFS; ".NAME.new-<32 hex>" would be 289 bytes
    folder = tmp_path / name
    seen = []
    with transaction(folder) as txn:
        (txn.stage / "run.nc").write_text("1")
        seen = [p.name for p in tmp_path.iterdir()]
    assert all(len(n.encode()) <= 255 for n in seen) and len(seen) >= 2  # stage and lock
    assert (folder / "run.nc").read_text() == "1"
    assert sorted(os.listdir(tmp_path)) == [name]


def test_the_lock_file_is_removed_after_a_failed_run_and_the_lock_still_excludes(tmp_path):
    folder = tmp_path / "r"
    with pytest.raises(ZeroDivisionError), transaction(folder):
        1 / 0  # noqa: B018
    assert sorted(os.listdir(tmp_path)) == []
    with transaction(folder), pytest.raises(ValueError, match="in use"):  # noqa: SIM117
        with transaction(folder):
            pass
    assert sorted(os.listdir(tmp_path)) == ["r"]
