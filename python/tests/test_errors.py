"""Bad input is a Python exception with the core's one-line message, never a crash."""

from __future__ import annotations

import numpy as np
import pytest

import metamer


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"response": "nope"}, "unknown response curve set `nope`; valid: srgb"),
        ({"basis": "nope"}, "unknown basis `nope`"),
        ({"constraints": ("box:1,0",)}, "box"),
        ({"mode": "sideways"}, "unknown mode `sideways`"),
        ({"rel_eps": 0.0}, "rel-eps"),
        ({"rel_eps": -1e-6}, "rel-eps"),
        ({"rel_eps": None, "eps": float("nan")}, "eps"),
        ({"rel_eps": None}, "needs an absolute or a relative bound"),
        ({"max_steps": 0}, "max_steps must be at least 1"),
        ({"max_steps": -1}, "max_steps must be at least 1"),
        ({"solver": "magic"}, "unknown solver `magic`"),
        ({"solver": "newton", "constraints": ("smooth:10",)}, "solver `newton` handles"),
        ({"order": "random"}, "unknown channel order"),
        ({"rgb_space": "xyz"}, "unknown rgb space `xyz`"),
        ({"wavelengths": (380, 780, 7)}, "not a whole number"),
        ({"wavelengths": [400.0, 410.0, 430.0]}, "uniformly spaced"),
        ({"basis": "gaussian:500/30,500/30,500/30"}, "collinear"),
    ],
)
def test_bad_settings_raise_value_error(keywords, message):
    with pytest.raises(ValueError, match=message):
        metamer.reconstruct([0.2, 0.3, 0.1], **keywords)


def test_wrong_channel_count_is_refused_whole():
    with pytest.raises(ValueError, match="rgb has 4 values per colour; expected 3"):
        metamer.reconstruct(np.zeros((5, 4)))
    with pytest.raises(ValueError, match="expected 3 .an sRGB pixel"):
        metamer.reconstruct(np.zeros((2, 4)), rgb_space="srgb", response="lms")
    # A four-channel set takes four values per target.
    srgb = metamer.builtin("response", "srgb")
    bump = np.exp(-(((srgb.wavelengths - 600.0) / 10.0) ** 2))
    four = (srgb.wavelengths, np.column_stack([srgb.values, bump]))
    assert metamer.reconstruct(np.full((1, 4), 0.1), response=four).values.shape == (1, 81)
    with pytest.raises(ValueError, match="rgb has 3 values per colour; expected 4"):
        metamer.reconstruct(np.ones((2, 3)), response=four)


def test_encoded_srgb_outside_zero_to_one_is_refused_per_row():
    r = metamer.reconstruct([[0.5, 0.5, 0.5], [128, 64, 0]], rgb_space="srgb")
    assert r.status.tolist() == ["converged", "invalid"]
    assert "divide 8-bit values by 255" in r.errors[1]


def test_bad_curve_arrays_are_refused_with_what_is_wrong():
    w = np.arange(380.0, 781.0, 5.0)
    good = np.ones((w.size, 3))
    with pytest.raises(ValueError, match="increase strictly"):
        metamer.reconstruct([0.1, 0.1, 0.1], response=(w[::-1], good))
    bad = good.copy()
    bad[4, 1] = np.nan
    with pytest.raises(ValueError, match="curve 1 .* is NaN at 400 nm"):
        metamer.reconstruct([0.1, 0.1, 0.1], response=(w, bad))
    with pytest.raises(ValueError, match="one row per wavelength"):
        metamer.reconstruct([0.1, 0.1, 0.1], response=(w, good.T))
    with pytest.raises(TypeError, match="expected a name"):
        metamer.reconstruct([0.1, 0.1, 0.1], response=42)
    for mode in ("emission", "reflectance:d65"):
        with pytest.raises(ValueError, match="illuminant= goes with mode='reflectance'"):
            metamer.reconstruct([0.1, 0.1, 0.1], mode=mode, illuminant=(w, np.ones(w.size)))
        with pytest.raises(ValueError, match="illuminant= goes with mode='reflectance'"):
            metamer.reconstruct([0.1, 0.1, 0.1], mode=mode, illuminant="a")
    # A basis of the wrong channel count.
    with pytest.raises(ValueError, match="basis"):
        metamer.reconstruct([0.1, 0.1, 0.1], basis=(w, np.ones((w.size, 2))))


def test_missing_files_and_scalars_raise():
    with pytest.raises(ValueError, match="no-such.csv"):
        metamer.reconstruct([0.1, 0.1, 0.1], response="no-such.csv")
    with pytest.raises(ValueError, match="scalar"):
        metamer.reconstruct(0.5)
    with pytest.raises(ValueError, match="invalid="):
        metamer.reconstruct([0.1, 0.1, 0.1], invalid="ignore")


def test_methods_and_envelopes_raise_on_bad_input():
    with pytest.raises(ValueError, match="unknown method `nope`"):
        metamer.method("nope", [0.2, 0.2, 0.2])
    with pytest.raises(ValueError, match="row 1: target channel 1 is NaN"):
        metamer.method("smits1999", [[0.2, 0.2, 0.2], [0.1, np.nan, 0.1]])
    with pytest.raises(ValueError, match="row 1: target channel 1 is NaN"):
        metamer.envelope([[0.2, 0.2, 0.2], [0.1, np.nan, 0.1]])
    with pytest.raises(ValueError, match="target channel 0 is NaN"):
        metamer.envelope([np.nan, 0.1, 0.1])
    with pytest.raises(ValueError, match="unknown curve kind"):
        metamer.builtin("basis", "x")
    with pytest.raises(ValueError, match="unknown illuminant"):
        metamer.mismatch(np.ones((1, 81)), [("srgb", "reflectance:nope")])
