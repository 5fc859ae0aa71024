"""Every CIE observer in colour-science's own frame (issue 36, item 1).

Targets are colour-science's XYZ of ColorChecker N Ohta under each observer and light, by its
default `sd_to_XYZ` (ASTM E308) divided by 100; Metamer reconstructs reflectances with colour's
CMFs and illuminant passed as data, and colour-science computes the XYZ of the answer again. The
difference is judged by ΔE00 in colour-science's frame (CIELAB against that observer's white under
that light). With the 1931 ȳ as every observer's scale (Metamer before), the 10° and 2015
observers came back 5–11 % dark, ΔE00 1.0–2.6, every one reading `converged`.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import metamer

colour = pytest.importorskip("colour")

OBSERVERS = [
    "CIE 1931 2 Degree Standard Observer",
    "CIE 1964 10 Degree Standard Observer",
    "CIE 2015 2 Degree Standard Observer",
    "CIE 2015 10 Degree Standard Observer",
]
LIGHTS = ["D65", "A", "FL11", "LED-B3"]


def xyz(sd, cmfs, light):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # colour's notes on aligning shapes
        return colour.sd_to_XYZ(sd, cmfs, light) / 100


def delta_e(a, b, white):
    xy = colour.XYZ_to_xy(white)
    return colour.delta_E(colour.XYZ_to_Lab(a, xy), colour.XYZ_to_Lab(b, xy), method="CIE 2000")


@pytest.mark.parametrize("light_name", LIGHTS)
@pytest.mark.parametrize("observer", OBSERVERS)
def test_ohta_round_trip_in_colour_science_s_frame(observer, light_name):
    cmfs = colour.MSDS_CMFS[observer]
    light = colour.SDS_ILLUMINANTS[light_name]
    checker = list(colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"].values())
    targets = np.array([xyz(sd, cmfs, light) for sd in checker])
    r = metamer.reconstruct(
        targets, response=cmfs, illuminant=light, mode="reflectance", constraints=("box:0,1",)
    )
    assert r.settings["luminance"] == "channel:y_bar"
    assert list(map(str, r.status)) == ["converged"] * 24
    back = np.array([xyz(sd, cmfs, light) for sd in r.to_sds()])
    white = xyz(colour.sd_ones(colour.SpectralShape(360, 830, 1)), cmfs, light)
    de = delta_e(targets, back, white)
    # ASTM E308 integrates from 360 nm, the grid from 380 (the one difference of frames left):
    # measured ≤ 6e-4 over these 16 pairs and D50.
    assert de.max() < 2e-3, (observer, light_name, de.max())
    assert np.all(r.relative_residual <= 1e-6)


@pytest.mark.parametrize("observer", OBSERVERS)
def test_a_perfect_white_comes_back_white_y_1(observer):
    cmfs = colour.MSDS_CMFS[observer]
    light = colour.SDS_ILLUMINANTS["D65"]
    # colour's default white (ASTM E308), to the tolerance of the 360–380 nm range: Y = 1
    # (it came back at Y = 0.909 under the 10° observer with the 1931 scale).
    white = xyz(colour.sd_ones(colour.SpectralShape(380, 780, 5)), cmfs, light)
    r = metamer.reconstruct(
        white, response=cmfs, illuminant=light, mode="reflectance", constraints=("box:0,1",),
        rel_eps=1e-3,
    )
    assert str(r.status) == "converged"
    back = xyz(r.to_sds()[0], cmfs, light)
    assert abs(back[1] - 1) < 1e-3, back
    # The same white integrated on the grid itself (colour's plain integration over 380–780 nm)
    # is the perfect reflector's colour exactly, and the box leaves one spectrum: ρ ≡ 1.
    # (The 2015 observers begin at 390 nm; Metamer reads them as 0 below, colour's align would
    # hold their first value.)
    shape = colour.SpectralShape(max(380, cmfs.shape.start), 780, 5)
    grid_cmfs, grid_light = cmfs.copy().align(shape), light.copy().align(shape)
    exact = colour.sd_to_XYZ(
        colour.sd_ones(shape), grid_cmfs, grid_light, method="Integration"
    ) / 100
    r = metamer.reconstruct(
        exact, response=cmfs, illuminant=light, mode="reflectance", constraints=("box:0,1",)
    )
    assert str(r.status) == "converged"
    # White is a vertex of the metamer set under the box: ρ ≡ 1 wherever the observer sees the
    # light (samples weighing under 1e-3 of the peak, e.g. 775–780 nm, are free within ε).
    weight = (grid_cmfs.values * grid_light.values[:, None]).sum(axis=1)
    grid_nm = grid_cmfs.wavelengths
    seen = np.isin(r.wavelengths, grid_nm[weight >= 1e-3 * weight.max()])
    assert r.values[seen].min() > 1 - 1e-3, r.values[seen].min()


def test_on_colour_science_s_range_the_frames_are_one():
    """On 360–780 nm at 5 nm, with colour's own curves, the frames are the same integral: the
    round trip is exact to the tolerance asked for."""
    cmfs = colour.MSDS_CMFS["CIE 1964 10 Degree Standard Observer"]
    light = colour.SDS_ILLUMINANTS["A"]
    checker = list(colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"].values())
    targets = np.array([xyz(sd, cmfs, light) for sd in checker])
    r = metamer.reconstruct(
        targets,
        response=cmfs,
        illuminant=light,
        mode="reflectance",
        constraints=("box:0,1",),
        wavelengths=(360, 780, 5),
        rel_eps=1e-9,
    )
    assert np.all(r.converged)
    back = np.array([xyz(sd, cmfs, light) for sd in r.to_sds()])
    assert np.abs(back - targets).max() < 1e-8


def test_a_camera_keeps_the_1931_scale_or_takes_a_channel():
    r = metamer.reconstruct([0.3, 0.3, 0.3], response="sigma-sd-merrill", mode="reflectance:d65")
    assert r.settings["luminance"] == "cie1931"
    g = metamer.reconstruct(
        [0.3, 0.3, 0.3], response="sigma-sd-merrill", mode="reflectance:d65",
        luminance="channel:green",
    )
    assert g.settings["luminance"] == "channel:green"
    with pytest.raises(ValueError, match="red, green, blue"):
        metamer.reconstruct([0.3] * 3, response="sigma-sd-merrill", luminance="channel:y")
