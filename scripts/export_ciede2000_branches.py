"""Writes tests/data/ciede2000_branches.csv: CIEDE2000 by colour-science 0.4.7 on pairs chosen to
take every branch of the formula (Sharma, Wu & Dalal 2005): hue differences beyond ±180° both
ways, hue means whose sum is below and above 360°, differences of exactly 180°, one or both
colours achromatic, hues of exactly 0° and 180°, and large differences.

    python3 scripts/export_ciede2000_branches.py > tests/data/ciede2000_branches.csv
"""

import math

import numpy as np
import colour

def lab(l, c, h):
    return (l, c * math.cos(math.radians(h)), c * math.sin(math.radians(h)))

pairs = []
# Hue pairs (degrees) on both sides of each branch of Δh' and of the hue mean.
for h1, h2 in [
    (350, 10), (10, 350), (340, 30), (30, 340),    # |Δh| > 180, sum < 360 / sum > 360
    (100, 290), (290, 100), (200, 350), (350, 200),  # |Δh| > 180 and < 180 with sums > 360
    (20, 250), (250, 20), (60, 270), (270, 60),      # |Δh| > 180, sum < 360
    (10, 190), (190, 10), (90, 270), (0, 180),       # |Δh| = 180 exactly
    (0, 90), (180, 270), (45, 135), (300, 320),      # ordinary
]:
    for (l1, c1, l2, c2) in [(50, 30, 55, 40), (70, 5, 68, 60)]:
        pairs.append((lab(l1, c1, h1), lab(l2, c2, h2)))
# Hues of exactly 0 and 180 degrees (b = 0), and the b = 0, a' = 0 convention.
pairs += [
    ((50, 20, 0), (50, -20, 0)), ((50, 20, 0), (60, 20, 1e-9)), ((40, -30, 0), (42, -30, -5)),
    ((50, 0, 0), (55, 20, -10)), ((55, 20, -10), (50, 0, 0)), ((50, 0, 0), (70, 0, 0)),
    ((0, 0, 0), (100, 0, 0)), ((50, 0, 0), (50, 0, 25)), ((30, 0, -40), (30, 0, 40)),
]
# Hue differences of exactly ±180° between colours of different chroma (on the a* and b* axes,
# where the hue is exact), so that the sign of ΔH' reaches the rotation term.
pairs += [
    ((50, 0, -40), (50, 0, 60)), ((50, 0, 60), (50, 0, -40)),
    ((50, 30, 0), (50, -50, 0)), ((50, -50, 0), (50, 30, 0)),
]
# Large and tiny differences.
pairs += [((5, 80, -90), (95, -70, 60)), ((50, 2.5, 0), (50, 0, -2.5)), ((50, 1e-6, 1e-6), (50, -1e-6, -1e-6))]

print("L1,a1,b1,L2,a2,b2,delta_e_2000")
for p, q in pairs:
    d = float(colour.difference.delta_E_CIE2000(np.array(p, float), np.array(q, float)))
    print(",".join(repr(float(v)) for v in (*p, *q, d)))
