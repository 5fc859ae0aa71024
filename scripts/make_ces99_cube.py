"""Writes assets/cubes/ces99.hdr + ces99.raw: the 99 measured reflectances of CIE 224:2017
(assets/curves/cie2017_ces99.csv, 380-780 nm at 5 nm, values untouched) arranged as a spectral
image, in ENVI written by numpy alone.

Layout: 11 columns x 9 rows of patches, each PATCH x PATCH pixels; sample CESnn (nn = 1..99) is
the patch in column (nn - 1) % 11, row (nn - 1) // 11, read left to right, top to bottom. No
border: every pixel is one sample. Data: float32 little-endian, band-sequential (bsq).

    python3 scripts/make_ces99_cube.py          # from the repository root
"""

import csv
import pathlib

import numpy as np

PATCH = 6
COLUMNS, ROWS = 11, 9

root = pathlib.Path(__file__).resolve().parent.parent
with open(root / "assets/curves/cie2017_ces99.csv", newline="") as f:
    rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
header, body = rows[0], rows[1:]
names = [h for h in header[1:] if h]
nm = np.array([float(r[0]) for r in body])
values = np.array([[float(v) for v in r[1 : 1 + len(names)]] for r in body])  # (bands, 99)
assert values.shape == (nm.size, COLUMNS * ROWS), values.shape

cube = np.zeros((nm.size, ROWS * PATCH, COLUMNS * PATCH), dtype="<f4")  # (bands, lines, samples)
for i in range(COLUMNS * ROWS):
    r, c = divmod(i, COLUMNS)
    cube[:, r * PATCH : (r + 1) * PATCH, c * PATCH : (c + 1) * PATCH] = values[:, i, None, None]

out = root / "assets/cubes"
out.mkdir(exist_ok=True)
cube.tofile(out / "ces99.raw")
wavelengths = ", ".join(f"{v:g}" for v in nm)
(out / "ces99.hdr").write_text(
    "ENVI\n"
    "description = {CIE 224:2017 colour evaluation samples CES01-CES99, 11 x 9 patches of "
    f"{PATCH} x {PATCH} pixels, CESnn at column (nn-1) mod 11, row (nn-1) div 11; "
    "written by scripts/make_ces99_cube.py}\n"
    f"samples = {COLUMNS * PATCH}\n"
    f"lines = {ROWS * PATCH}\n"
    f"bands = {nm.size}\n"
    "header offset = 0\n"
    "file type = ENVI Standard\n"
    "data type = 4\n"
    "interleave = bsq\n"
    "byte order = 0\n"
    "wavelength units = Nanometers\n"
    f"wavelength = {{{wavelengths}}}\n"
    "spectrum kind = reflectance\n"
)
print(out / "ces99.hdr")
