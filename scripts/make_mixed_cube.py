"""Writes a W x H x 31 spectral cube (ENVI, float32, BSQ, 400-700 nm every 10 nm) of mixtures of
the CIE 224:2017 samples (assets/curves/cie2017_ces99.csv), every pixel a different spectrum: the
input of the time and memory figures of docs/spectral-images.md. Not shipped; numpy only.

Pixel (x, y) is (1 - a) * CES[i] + a * CES[j] with i = (x // 32 + 16 * (y // 32)) mod 99,
j = (i + 37) mod 99 and a = (x mod 32 + y mod 32) / 62.

    python3 scripts/make_mixed_cube.py /tmp/mixed512.hdr 512 512
"""

import csv
import pathlib
import sys

import numpy as np

out, width, height = pathlib.Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
root = pathlib.Path(__file__).resolve().parent.parent
with open(root / "assets/curves/cie2017_ces99.csv", newline="") as f:
    rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
nm = np.array([float(r[0]) for r in rows[1:]])
ces = np.array([[float(v) for v in r[1:100]] for r in rows[1:]]).T  # (99, 81)
keep = (nm >= 400) & (nm <= 700) & (nm % 10 == 0)
nm, ces = nm[keep], ces[:, keep]  # 31 bands

y, x = np.mgrid[0:height, 0:width]
i = (x // 32 + 16 * (y // 32)) % 99
j = (i + 37) % 99
a = ((x % 32 + y % 32) / 62.0)[..., None]
cube = ((1 - a) * ces[i] + a * ces[j]).astype("<f4")  # (H, W, 31)
cube.transpose(2, 0, 1).tofile(out.with_suffix(".raw"))
out.write_text(
    "ENVI\ndescription = {mixtures of CIE 224:2017 samples, scripts/make_mixed_cube.py}\n"
    f"samples = {width}\nlines = {height}\nbands = {nm.size}\nheader offset = 0\n"
    "data type = 4\ninterleave = bsq\nbyte order = 0\nwavelength units = Nanometers\n"
    "wavelength = {" + ", ".join(f"{v:g}" for v in nm) + "}\nspectrum kind = reflectance\n"
)
print(out)
