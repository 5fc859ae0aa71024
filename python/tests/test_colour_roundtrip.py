"""Round trip through colour-science: ColorChecker XYZ computed by colour → Metamer's spectra
(with colour's own CMFs and D65 given as data) → colour.sd_to_XYZ → the same colour."""

from __future__ import annotations

import numpy as np
import pytest

import metamer

colour = pytest.importorskip("colour")


def test_colorchecker_round_trip_to_delta_e_below_1e_4():
    shape = colour.SpectralShape(380, 780, 5)
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(shape)
    d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(shape)
    checker = colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"]
    # colour's plain integration (k·Σ S·x̄·I·Δλ, Y of the perfect reflector 100), the rule
    # Metamer integrates with; its default ASTM E308 tables are another rule.
    xyz = np.array(
        [
            colour.sd_to_XYZ(sd.copy().align(shape), cmfs, d65, method="Integration")
            for sd in checker.values()
        ]
    )
    r = metamer.reconstruct(
        xyz / 100,
        response=cmfs,
        illuminant=d65,
        mode="reflectance",
        constraints="box:0,1",
        rel_eps=1e-10,
        rgb_space="target",
    )
    assert np.all(r.converged), r.status
    back = np.array(
        [colour.sd_to_XYZ(sd, cmfs, d65, method="Integration") for sd in r.to_sds()]
    )
    white = colour.sd_to_XYZ(colour.sd_ones(shape), cmfs, d65, method="Integration")
    lab = lambda x: colour.XYZ_to_Lab(x / 100, colour.XYZ_to_xy(white / 100))  # noqa: E731
    delta_e = colour.delta_E(lab(xyz), lab(back), method="CIE 2000")
    assert delta_e.max() < 1e-4, delta_e.max()
    assert np.all((r.values >= 0) & (r.values <= 1))
