"""The shipped example data is what examples/data/make_example_data.py makes (seeded)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

DATA = Path(__file__).resolve().parents[2] / "examples" / "data"


def test_the_script_remakes_the_shipped_files(tmp_path):
    subprocess.run([sys.executable, str(DATA / "make_example_data.py"), str(tmp_path)],
                   check=True, capture_output=True)
    made = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    shipped = sorted(p.relative_to(DATA) for p in DATA.rglob("*")
                     if p.is_file() and p.suffix in (".csv", ".png"))
    assert made == shipped
    for rel in made:
        if rel.suffix == ".csv":
            assert (tmp_path / rel).read_text() == (DATA / rel).read_text(), rel
        else:
            with Image.open(tmp_path / rel) as a, Image.open(DATA / rel) as b:
                assert np.array_equal(np.asarray(a), np.asarray(b)), rel


def test_the_example_data_is_small():
    size = sum(p.stat().st_size for p in DATA.rglob("*") if p.is_file())
    assert size < 700e3, f"examples/data holds {size / 1e3:.0f} kB"
