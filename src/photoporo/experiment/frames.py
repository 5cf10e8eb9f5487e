"""Reading image sequences: a folder of TIFF/PNG/JPEG frames, a multi-page TIFF or a video.

Frames are returned as numpy arrays in their own intensity units (counts: 0-255 for 8-bit
images), shape (rows, cols) for greyscale or (rows, cols, channels) for colour. Every problem
with the input (missing folder, unreadable file, frames of different sizes, no frames) is a
:class:`ValueError` with a one-line message.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

IMAGE_SUFFIXES = (".tif", ".tiff", ".png", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".m4v", ".wmv")
CHANNELS = ("gray", "red", "green", "blue")


def _natural_key(path: Path) -> list:
    return [int(tok) if tok.isdigit() else tok.lower() for tok in re.split(r"(\d+)", path.name)]


def list_frames(folder: str | Path) -> list[Path]:
    """The image files of a folder, in natural order (frame2 before frame10).

    Raises:
        ValueError: if the folder does not exist or holds no image files.
    """
    folder = Path(folder)
    if not folder.is_dir():
        msg = f"frames = '{folder}' is not an existing folder; give a folder of TIFF/PNG frames."
        raise ValueError(msg)
    paths = sorted(
        (p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES),
        key=_natural_key,
    )
    if not paths:
        msg = (f"frames = '{folder}' holds no image files; valid suffixes are "
               f"{', '.join(IMAGE_SUFFIXES)}.")
        raise ValueError(msg)
    return paths


def _read_image(path: Path) -> np.ndarray:
    import imageio.v3 as iio

    try:
        img = np.asarray(iio.imread(path))
    except Exception as exc:  # any decoder failure is bad input
        msg = f"frame '{path}' is unreadable ({type(exc).__name__}); give a valid TIFF/PNG image."
        raise ValueError(msg) from None
    if img.ndim not in (2, 3) or img.size == 0:
        msg = (f"frame '{path}' has shape {img.shape}; a frame must be a 2-D greyscale or "
               "3-D colour image.")
        raise ValueError(msg)
    return img


class _Shape:
    """Stands in for an image in the shape check."""

    def __init__(self, shape: tuple[int, ...]):
        self.shape = shape


class FrameSequence(Sequence):
    """A lazily read sequence of equally sized frames.

    Build it with :meth:`open` from a folder, a list of files, a multi-page TIFF, a video, or
    an array of shape (n_frames, rows, cols[, channels]). Indexing returns one frame (numpy
    array, the file's own dtype); every frame is checked against the first one's shape.
    """

    def __init__(self, paths: Sequence[Path] | None = None, array: np.ndarray | None = None):
        self._paths = list(paths) if paths is not None else None
        self._array = array
        self._shape: tuple[int, ...] | None = None
        if array is not None:
            if array.ndim not in (3, 4) or array.shape[0] == 0:
                msg = (f"frames array has shape {array.shape}; valid is (n_frames, rows, cols) "
                       "or (n_frames, rows, cols, channels) with n_frames >= 1.")
                raise ValueError(msg)
            self._shape = tuple(array.shape[1:])

    @classmethod
    def open(cls, source: str | Path | Sequence[str | Path] | np.ndarray) -> FrameSequence:
        """Open ``source`` (folder, file list, multi-page TIFF, video or array)."""
        if isinstance(source, FrameSequence):
            return source
        if isinstance(source, np.ndarray):
            return cls(array=source)
        if isinstance(source, list | tuple):
            paths = [Path(p) for p in source]
            for p in paths:
                if not p.is_file():
                    msg = f"frame '{p}' does not exist; give existing image files."
                    raise ValueError(msg)
            if not paths:
                msg = "frames = [] is empty; give at least one frame."
                raise ValueError(msg)
            return cls(paths=paths)
        path = Path(source)
        if path.is_dir():
            return cls(paths=list_frames(path))
        if not path.exists():
            msg = (f"frames = '{path}' does not exist; give a folder of frames, a multi-page "
                   "TIFF or a video file.")
            raise ValueError(msg)
        return cls(array=_read_stack(path))

    def __len__(self) -> int:
        return len(self._paths) if self._paths is not None else int(self._array.shape[0])

    def _check(self, img: np.ndarray, where: str) -> np.ndarray:
        if self._shape is None:
            self._shape = tuple(img.shape)
        elif tuple(img.shape) != self._shape:
            msg = (f"frame '{where}' has shape {tuple(img.shape)} but the first frame has "
                   f"{self._shape}; all frames must have the same size.")
            raise ValueError(msg)
        return img

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if self._array is not None:
            return self._array[i]
        path = self._paths[i]
        return self._check(_read_image(path), str(path))

    def __iter__(self) -> Iterator[np.ndarray]:
        for i in range(len(self)):
            yield self[i]

    @property
    def names(self) -> list[str]:
        """File names of the frames (or 'frame<i>' for arrays and videos)."""
        if self._paths is not None:
            return [p.name for p in self._paths]
        return [f"frame{i}" for i in range(len(self))]

    def check(self) -> tuple[int, ...]:
        """Check every frame's header (readable, same shape) without decoding the pixels.

        Returns the frame shape. Raises :class:`ValueError` naming the first bad frame.
        """
        if self._paths is None:
            return tuple(self._shape)
        import imageio.v3 as iio

        for p in self._paths:
            try:
                shape = tuple(iio.improps(p).shape)
            except Exception as exc:
                msg = (f"frame '{p}' is unreadable ({type(exc).__name__}); give a valid "
                       "TIFF/PNG image.")
                raise ValueError(msg) from None
            self._check(_Shape(shape), str(p))
        return tuple(self._shape)

    def validate(self) -> tuple[int, ...]:
        """Read every frame once, checking readability and sizes; return the frame shape."""
        for _ in self:
            pass
        assert self._shape is not None
        return self._shape


def _read_stack(path: Path) -> np.ndarray:
    import imageio.v3 as iio

    suffix = path.suffix.lower()
    try:
        if suffix in (".tif", ".tiff"):
            arr = np.asarray(iio.imread(path))
            if arr.ndim == 2 or (arr.ndim == 3 and arr.shape[-1] in (3, 4)):
                arr = arr[None]
        elif suffix in VIDEO_SUFFIXES:
            arr = np.stack([np.asarray(f) for f in iio.imiter(path)])
        elif suffix in IMAGE_SUFFIXES:
            arr = _read_image(path)[None]
        else:
            msg = (f"frames = '{path}' has an unknown suffix; give a folder, a TIFF or a video "
                   f"({', '.join(VIDEO_SUFFIXES)}).")
            raise ValueError(msg)
    except ValueError:
        raise
    except Exception as exc:
        msg = (f"frames = '{path}' is unreadable ({type(exc).__name__}: {exc}); for videos "
               "install an imageio plugin (pip install imageio[pyav]).")
        raise ValueError(msg.replace("\n", " ")) from None
    if arr.ndim not in (3, 4) or arr.shape[0] == 0:
        msg = f"frames = '{path}' has shape {arr.shape}; it holds no readable frames."
        raise ValueError(msg)
    return arr


def read_frames(source, *, channel: str | None = None) -> np.ndarray:
    """Read all frames into one array (n_frames, rows, cols[, channels]).

    Args:
        source: a folder, a list of files, a multi-page TIFF, a video or an array.
        channel: if given, one of ``"gray"``, ``"red"``, ``"green"``, ``"blue"``; the frames are
            then reduced to that channel, float64 (n_frames, rows, cols).
    """
    seq = FrameSequence.open(source)
    if channel is None:
        return np.stack(list(seq))
    return np.stack([select_channel(f, channel) for f in seq])


def select_channel(frame: np.ndarray, channel: str = "gray") -> np.ndarray:
    """One channel of a frame as float64 in the frame's own units.

    ``"gray"`` is the mean of R, G and B (or the frame itself if greyscale); ``"red"``,
    ``"green"``, ``"blue"`` pick that channel of an RGB(A) frame. A greyscale frame is its own
    blue channel (a monochrome camera behind a blue filter).
    """
    if channel not in CHANNELS:
        msg = f"channel = {channel!r} is not valid; valid channels are {', '.join(CHANNELS)}."
        raise ValueError(msg)
    frame = np.asarray(frame)
    if frame.ndim == 2:
        return frame.astype(float)
    if frame.ndim != 3 or frame.shape[-1] < 3:
        msg = f"frame has shape {frame.shape}; valid are (rows, cols) or (rows, cols, 3|4)."
        raise ValueError(msg)
    if channel == "gray":  # (R + G + B) / 3 without a float copy of all three channels
        out = np.add(frame[..., 0], frame[..., 1], dtype=float)
        out += frame[..., 2]
        out /= 3.0
        return out
    return frame[..., CHANNELS.index(channel) - 1].astype(float)


def blue_channel(frame: np.ndarray) -> np.ndarray:
    """The blue channel of a darkfield frame as float64 [counts] (the paper's intensity I)."""
    return select_channel(frame, "blue")


def write_frames(folder: str | Path, frames, *, prefix: str = "frame", suffix: str = ".png"
                 ) -> list[Path]:
    """Write frames as numbered image files, each atomically (``prefix00000.png``, ...).

    Args:
        folder: output folder (created).
        frames: iterable of uint8/uint16 arrays.
        suffix: ``.png`` or ``.tif``.
    """
    import imageio.v3 as iio

    from ..io.files import atomic_path

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i, frame in enumerate(frames):
        path = folder / f"{prefix}{i:05d}{suffix}"
        with atomic_path(path) as tmp:
            iio.imwrite(tmp, np.asarray(frame), extension=suffix)
        out.append(path)
    return out
