"""Reading frame sequences: folders, stacks, and every kind of bad input as one ValueError."""

import imageio.v3 as iio
import numpy as np
import pytest

from photoporo.experiment import FrameSequence, blue_channel, list_frames, read_frames
from photoporo.experiment.frames import select_channel, write_frames


def test_folder_in_natural_order(tmp_path, rng):
    frames = rng.integers(0, 255, (3, 8, 9, 3), dtype=np.uint8)
    for i, name in enumerate(["f2.png", "f10.png", "f1.png"]):
        iio.imwrite(tmp_path / name, frames[i])
    assert [p.name for p in list_frames(tmp_path)] == ["f1.png", "f2.png", "f10.png"]
    stack = read_frames(tmp_path)
    np.testing.assert_array_equal(stack[0], frames[2])
    np.testing.assert_array_equal(read_frames(tmp_path, channel="blue")[1], frames[0][..., 2])


def test_write_frames_round_trip_and_tiff_stack(tmp_path, rng):
    frames = rng.integers(0, 255, (2, 5, 6), dtype=np.uint8)
    write_frames(tmp_path / "a", frames, suffix=".tif")
    np.testing.assert_array_equal(read_frames(tmp_path / "a"), frames)
    iio.imwrite(tmp_path / "stack.tif", frames)
    seq = FrameSequence.open(tmp_path / "stack.tif")
    assert len(seq) == 2
    np.testing.assert_array_equal(seq[1], frames[1])


def test_channels():
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 30, 60, 90
    assert blue_channel(rgb)[0, 0] == 90.0
    assert select_channel(rgb, "gray")[0, 0] == 60.0
    assert select_channel(rgb[..., 0], "blue")[0, 0] == 30.0  # greyscale is its own channel
    with pytest.raises(ValueError, match="channel = 'pink'"):
        select_channel(rgb, "pink")


def test_missing_folder(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        FrameSequence.open(tmp_path / "nope")
    with pytest.raises(ValueError, match="is not an existing folder"):
        list_frames(tmp_path / "nope")


def test_empty_folder(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(ValueError, match="holds no image files"):
        FrameSequence.open(tmp_path)


def test_unreadable_frame(tmp_path):
    iio.imwrite(tmp_path / "a0.png", np.zeros((4, 4), np.uint8))
    (tmp_path / "a1.png").write_bytes(b"not a png")
    seq = FrameSequence.open(tmp_path)
    with pytest.raises(ValueError, match="a1.png' is unreadable"):
        seq.validate()


def test_mixed_sizes(tmp_path):
    iio.imwrite(tmp_path / "a0.png", np.zeros((4, 4), np.uint8))
    iio.imwrite(tmp_path / "a1.png", np.zeros((5, 4), np.uint8))
    with pytest.raises(ValueError, match="all frames must have the same size"):
        read_frames(tmp_path)
