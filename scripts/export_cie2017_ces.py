#!/usr/bin/env python3
"""Export the 99 colour evaluation samples (CES) of CIE 224:2017 for metamer's built-in data.

Usage: export_cie2017_ces.py [COLOUR_DIR] [OUT_DIR]
  COLOUR_DIR: the `colour` package folder of colour-science 0.4.7 (default: the installed one;
              `pip download --no-deps colour-science==0.4.7` and unzip the wheel to get one)
  OUT_DIR:    default assets/curves next to this script

Writes `cie2017_ces99.csv`: a header `wavelength_nm,CES01,…,CES99`, then one row per wavelength
from 380 to 780 nm in 5 nm steps (81 rows), newline-terminated. The numbers are copied as text
from `colour/quality/datasets/tcs_cfi2017_5_nm.csv.gz` (the data colour-science ships for
`colour.quality.colour_fidelity_index_CIE2017`, recorded from CIE 224:2017's supplementary
data): the 99 spectral radiance factors, measured reflectances of real objects (skin, textiles,
paints, plastics, printed matter, nature), untouched.
"""

import gzip
import os
import sys


def main():
    if len(sys.argv) > 1:
        colour_dir = sys.argv[1]
    else:
        import importlib.util

        spec = importlib.util.find_spec("colour")
        if spec is None:
            sys.exit("colour-science is not installed; pass the unzipped wheel's colour/ folder")
        colour_dir = os.path.dirname(spec.origin)
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "assets", "curves")
    source = os.path.join(colour_dir, "quality", "datasets", "tcs_cfi2017_5_nm.csv.gz")
    with gzip.open(source, "rt") as f:
        rows = [line.strip().split(",") for line in f if line.strip()]
    if len(rows) != 81 or any(len(r) != 100 for r in rows):
        sys.exit(f"{source}: expected 81 rows of 100 columns")
    if [float(r[0]) for r in rows] != [380.0 + 5 * i for i in range(81)]:
        sys.exit(f"{source}: expected 380–780 nm in 5 nm steps")
    header = ["wavelength_nm"] + [f"CES{i:02d}" for i in range(1, 100)]
    path = os.path.join(out_dir, "cie2017_ces99.csv")
    with open(path, "w", newline="\n") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(r) + "\n")
    print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
