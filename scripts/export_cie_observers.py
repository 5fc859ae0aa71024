#!/usr/bin/env python3
"""Export the CIE 1964 10°, CIE 2015 2° and CIE 2015 10° standard observers for Metamer's
built-in data (`metamer curves` lists them as cie1964-xyz, cie2015-2-xyz, cie2015-10-xyz).

Usage: export_cie_observers.py [OUT_DIR]        (default: assets/curves next to this script)

Writes `cie1964_xyz_10deg.csv`, `cie2015_xyz_2deg.csv` and `cie2015_xyz_10deg.csv` in the format
of `cie1931_xyz_2deg.csv`: a header `wavelength_nm,x_bar,y_bar,z_bar`, then one row per
wavelength from 380 to 780 nm in 5 nm steps (81 rows). The numbers are the rows at those
wavelengths of `colour.MSDS_CMFS[...]` (colour-science 0.4.7, which records them from the CIE /
CVRL 1 nm tables), printed with Python's shortest round-tripping `repr`; nothing is interpolated,
rounded or retyped. The CIE 2015 observers begin at 390 nm: their 380 and 385 nm rows are written
as 0 (as `stockman_sharpe_2deg_lms.csv` does), which is also what colour's ASTM E308 practice sees
there (it trims to the observer's own range).
"""

import os
import sys
import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour

OBSERVERS = [
    ("CIE 1964 10 Degree Standard Observer", "cie1964_xyz_10deg.csv"),
    ("CIE 2015 2 Degree Standard Observer", "cie2015_xyz_2deg.csv"),
    ("CIE 2015 10 Degree Standard Observer", "cie2015_xyz_10deg.csv"),
]


def number(v: float) -> str:
    text = repr(float(v))
    return text[:-2] if text.endswith(".0") else text


def main() -> None:
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "assets", "curves"
    )
    for key, file in OBSERVERS:
        cmfs = colour.MSDS_CMFS[key]
        rows = dict(zip(cmfs.wavelengths.tolist(), cmfs.values.tolist()))
        with open(os.path.join(out, file), "w") as f:
            f.write("wavelength_nm,x_bar,y_bar,z_bar\n")
            for nm in range(380, 781, 5):
                values = rows.get(float(nm), [0.0, 0.0, 0.0])
                f.write(",".join([str(nm)] + [number(v) for v in values]) + "\n")
        print(f"{file}: {key}, {cmfs.shape}", file=sys.stderr)


if __name__ == "__main__":
    main()
