#!/usr/bin/env python3
"""Writes tests/data/observer_frames.csv: the CIE XYZ (Y of the perfect reflector 1) that
colour-science 0.4.7's `sd_to_XYZ` — its default method, ASTM E308 — gives the 24 reflectances of
Metamer's built-in ColorChecker (`assets/curves/colorchecker_babelcolor_avg.csv`) and the perfect
reflector, for each CIE observer (Metamer's built-in cie1931-xyz, cie1964-xyz, cie2015-2-xyz,
cie2015-10-xyz, i.e. colour's `MSDS_CMFS`) under each of D65, A, FL11 and LED-B3 (colour's
`SDS_ILLUMINANTS`, the data of Metamer's built-ins). The core test `observer_frames` checks
Metamer's reflectance frame against it.

    python3 scripts/export_observer_frames.py > tests/data/observer_frames.csv
"""

import csv
import os
import sys
import warnings

import numpy as np

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour

OBSERVERS = [
    ("cie1931-xyz", "CIE 1931 2 Degree Standard Observer"),
    ("cie1964-xyz", "CIE 1964 10 Degree Standard Observer"),
    ("cie2015-2-xyz", "CIE 2015 2 Degree Standard Observer"),
    ("cie2015-10-xyz", "CIE 2015 10 Degree Standard Observer"),
]
ILLUMINANTS = [("d65", "D65"), ("a", "A"), ("f11", "FL11"), ("led-b3", "LED-B3")]

here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "..", "assets", "curves", "colorchecker_babelcolor_avg.csv")) as f:
    rows = list(csv.reader(f))
names = rows[0][1:]
data = np.array([[float(v) for v in row] for row in rows[1:]])
shape = colour.SpectralShape(data[0, 0], data[-1, 0], data[1, 0] - data[0, 0])
patches = [(n, data[:, 1 + i]) for i, n in enumerate(names)]
patches.append(("perfect reflector", np.ones(len(data))))

out = csv.writer(sys.stdout, lineterminator="\n")
out.writerow(["observer", "illuminant", "patch", "X", "Y", "Z"])
for observer, key in OBSERVERS:
    cmfs = colour.MSDS_CMFS[key]
    for illuminant, ill_key in ILLUMINANTS:
        light = colour.SDS_ILLUMINANTS[ill_key]
        for name, values in patches:
            sd = colour.SpectralDistribution(values, shape.wavelengths, name=name)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                xyz = colour.sd_to_XYZ(sd, cmfs, light) / 100
            out.writerow([observer, illuminant, name] + [repr(float(v)) for v in xyz])
