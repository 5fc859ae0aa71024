#!/usr/bin/env python3
"""Export the CIE fluorescent illuminants FL2, FL7 and FL11 and the CIE LED illuminants LED-B3
(phosphor-converted white LED) and LED-RGB1 (a mix of red, green and blue LEDs) for metamer's
built-in data.

Usage: export_cie_illuminants.py [OUT_DIR]        (default: assets/curves next to this script)

Writes `cie_fl2.csv`, `cie_fl7.csv`, `cie_fl11.csv`, `cie_led_b3.csv` and `cie_led_rgb1.csv` in the format of `cie_a.csv`: a header
`wavelength_nm,relative_power`, then one row per wavelength from 380 to 780 nm in 5 nm steps
(81 rows), newline-terminated. The numbers are those of `colour.SDS_ILLUMINANTS['FL2']` etc.
(colour-science 0.4.7, which records them from CIE 15; the LED illuminants from CIE 15:2018), printed with Python's shortest
round-tripping `repr` of the float, a trailing `.0` dropped (so 100.0 is written `100`, as in
`cie_a.csv`); nothing is rounded or retyped.

The grid. In colour 0.4.7 the FL and LED illuminants are tabulated natively at 380–780 nm, 5 nm, which
is exactly the target grid; their values are then written untouched. Should a version of colour
hold them on another grid, the script falls back to colour's own
`SpectralDistribution.align(SpectralShape(380, 780, 5))`: colour's default interpolation for
that data (`SpectralDistribution.interpolate`) inside the native range, its default
extrapolation (ends held constant) outside, and trimming to 380–780. It says on stderr which
of the two it did for each file.
"""

import os
import sys
import warnings

import numpy as np

with warnings.catch_warnings():
    # colour warns about optional packages (SciPy, Matplotlib) it does not need here.
    warnings.simplefilter("ignore")
    import colour

ILLUMINANTS = [
    ("FL2", "cie_fl2.csv"),
    ("FL7", "cie_fl7.csv"),
    ("FL11", "cie_fl11.csv"),
    ("LED-B3", "cie_led_b3.csv"),
    ("LED-RGB1", "cie_led_rgb1.csv"),
]
SHAPE = colour.SpectralShape(380, 780, 5)
HEADER = "wavelength_nm,relative_power"


def number(v):
    """Python's shortest round-tripping repr of the float, with a trailing `.0` dropped."""
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def on_grid(name):
    """The illuminant on 380–780 nm at 5 nm, and a word saying how it got there."""
    sd = colour.SDS_ILLUMINANTS[name].copy()
    native = sd.shape
    if native == SHAPE:
        return sd, "native 380-780 nm at 5 nm, written untouched"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sd.align(SHAPE)
    return sd, f"native {native}, aligned to 380-780 nm at 5 nm by colour"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "assets", "curves")
    if colour.__version__ != "0.4.7":
        print(f"note: colour-science {colour.__version__}, the data was recorded with 0.4.7",
              file=sys.stderr)
    for name, file in ILLUMINANTS:
        sd, how = on_grid(name)
        wavelengths, values = sd.wavelengths, sd.values
        expected = np.arange(380, 781, 5)
        if not np.array_equal(wavelengths, expected) or not np.all(np.isfinite(values)):
            sys.exit(f"{name}: not 81 finite samples on 380-780 nm at 5 nm after alignment")
        rows = [HEADER] + [f"{number(w)},{number(v)}" for w, v in zip(wavelengths, values)]
        path = os.path.join(out_dir, file)
        with open(path, "w", newline="\n") as f:
            f.write("\n".join(rows) + "\n")
        print(f"{path}: {name}, {how}", file=sys.stderr)


if __name__ == "__main__":
    main()
