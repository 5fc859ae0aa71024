"""What a colour-science user tries first: its objects and spellings accepted, integer pixels
read as codes, the 0–100 scale recognised, and errors that name Python's keywords."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import metamer

RGB = np.array([0.3, 0.2, 0.1])


def test_a_spectral_shape_is_a_range_and_a_list_of_three_is_told_apart():
    colour = pytest.importorskip("colour")
    by_shape = metamer.reconstruct(RGB, wavelengths=colour.SpectralShape(400, 700, 10))
    by_tuple = metamer.reconstruct(RGB, wavelengths=(400, 700, 10))
    assert np.array_equal(by_shape.wavelengths, np.arange(400, 701, 10))
    assert np.array_equal(by_shape.values, by_tuple.values)
    with pytest.raises(ValueError, match=r"a list or array is the samples themselves.*tuple "
                                         r"\(start, end, step\) or colour.SpectralShape"):
        metamer.reconstruct(RGB, wavelengths=[400, 700, 10])
    # Three uniformly spaced samples are a grid of three samples.
    assert metamer.reconstruct(RGB, wavelengths=[500, 550, 600]).values.shape == (3,)


@pytest.mark.parametrize(
    "given, metamers",
    [
        (dict(illuminant="D65", mode="reflectance"), dict(mode="reflectance:d65")),
        (dict(mode="Reflectance:D65"), dict(mode="reflectance:d65")),
        (dict(mode="reflectance:FL11"), dict(mode="reflectance:f11")),
        (dict(solver="Newton"), dict(solver="newton")),
        (dict(order="Largest-Residual"), dict(order="largest-residual")),
        (dict(response="CIE 1931 2 Degree Standard Observer"), dict(response="cie1931-xyz")),
        (dict(response="CIE 1964 10 Degree Standard Observer"), dict(response="cie1964-xyz")),
        (dict(response="sRGB"), dict(response="srgb")),
        (dict(constraints="Box:0,1", mode="reflectance:d65"),
         dict(constraints="box:0,1", mode="reflectance:d65")),
    ],
)
def test_colour_science_spellings_name_the_same_problem(given, metamers):
    a = metamer.reconstruct(RGB, **given)
    b = metamer.reconstruct(RGB, **metamers)
    assert np.array_equal(a.values, b.values)
    assert a.settings == b.settings


def test_reference_methods_and_builtins_by_colour_science_names():
    rgb = np.array([[0.4, 0.3, 0.2], [0.1, 0.5, 0.2]])
    for spelled, name in (("Jakob 2019", "jakob2019"), ("Smits 1999", "smits1999"),
                          ("Mallett 2019", "mallett2019"), ("Otsu 2018", "otsu2018")):
        assert np.array_equal(metamer.method(spelled, rgb).values, metamer.method(name, rgb).values)
    assert np.array_equal(metamer.builtin("illuminant", "D65").values,
                          metamer.builtin("illuminant", "d65").values)
    rows = metamer.mismatch(np.ones((1, 81)), [("sRGB", "reflectance:FL11")])
    assert rows[0].mode == "reflectance:f11"


def test_plain_reflectance_names_its_light():
    r = metamer.reconstruct(RGB, mode="reflectance", constraints="box:0,1")
    assert r.settings["mode"] == "reflectance:d65"
    assert np.array_equal(r.values, metamer.reconstruct(RGB, mode="reflectance:d65",
                                                        constraints="box:0,1").values)


def test_xyz_on_the_0_to_100_scale_is_recognised():
    colour = pytest.importorskip("colour")
    patches = metamer.builtin("reflectances", "colorchecker")
    sds = [colour.SpectralDistribution(patches.values[:, i], patches.wavelengths)
           for i in range(patches.values.shape[1])]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        xyz100 = np.array([colour.sd_to_XYZ(sd) for sd in sds])
    kw = dict(response="cie1931-xyz", mode="reflectance:d65", constraints="box:0,1")
    with pytest.warns(UserWarning, match="look like the 0–100 scale"):
        r = metamer.reconstruct(xyz100, **kw)
    assert set(r.status) == {"infeasible"}
    assert any("divide them by 100" in n for n in r.setup_notes)
    # On the 0–1 scale the same colours are reached, and nothing is said about the scale.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fine = metamer.reconstruct(xyz100 / 100, **kw)
    assert set(fine.status) == {"converged"}
    assert not any("0–100" in n for n in fine.setup_notes)
    # A batch of out-of-gamut colours on the right scale is not taken for the wrong one.
    assert not any("0–100" in n for n in metamer.reconstruct(
        [[1.6, 1.0, 0.2], [0.2, 1.7, 0.1]], **kw).setup_notes)


def test_integer_pixels_are_srgb_codes_everywhere():
    pixels = np.array([[[255, 128, 0], [10, 20, 30]]], dtype=np.uint8)
    by_codes = metamer.reconstruct(pixels, rgb_space="srgb", mode="reflectance:d65",
                                   constraints="box:0,1")
    by_floats = metamer.reconstruct(pixels / 255.0, rgb_space="srgb", mode="reflectance:d65",
                                    constraints="box:0,1")
    assert by_codes.status.tolist() == [["converged", "converged"]]
    assert np.array_equal(by_codes.values, by_floats.values)
    words = (pixels.astype(np.uint16) * 257)
    assert np.array_equal(metamer.reconstruct(words, rgb_space="srgb").values,
                          metamer.reconstruct(pixels, rgb_space="srgb").values)
    assert np.array_equal(metamer.method("smits1999", pixels, rgb_space="srgb").values,
                          metamer.method("smits1999", pixels / 255.0, rgb_space="srgb").values)
    with pytest.raises(ValueError, match="uint8 array holds sRGB codes.*rgb_space='srgb'"):
        metamer.reconstruct(pixels)
    with pytest.raises(ValueError, match="not rgb_space='linear-srgb'"):
        metamer.reconstruct(pixels, rgb_space="linear-srgb")


def test_messages_name_python_keywords_not_command_line_flags():
    with pytest.raises(ValueError) as e:
        metamer.reconstruct([1.5, 0.2, 0.2], rgb_space="srgb", invalid="raise")
    assert "rgb_space='linear-srgb'" in str(e.value) and "--" not in str(e.value)
    r = metamer.reconstruct([1.5, 0.2, 0.2], rgb_space="srgb")
    assert "--" not in r.errors[0] and "rgb_space=" in r.errors[0]
    # A diverging cycle's note names the keyword that cures it.
    diverged = metamer.reconstruct([0.3, 0.6, 0.1], basis="glassner", constraints="none",
                                   max_steps=2000)
    assert diverged.status == "diverged"
    assert any("dual_basis=True" in n for n in diverged.notes[0]), diverged.notes


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(constraints=None), TypeError, r"constraints=None: give a constraint"),
        (dict(constraints=[1]), TypeError, r"each is a string"),
        (dict(max_steps=2.5), ValueError, r"max_steps must be a whole number, got 2.5"),
        (dict(max_steps="10"), TypeError, r"max_steps must be a whole number"),
        (dict(max_steps=0), ValueError, r"max_steps must be at least 1"),
        (dict(rel_eps="1e-6"), TypeError, r"rel_eps must be a number or None"),
        (dict(solver=None), TypeError, r"solver must be a string"),
        (dict(mode=None), TypeError, r"mode must be a string"),
    ],
)
def test_wrong_kinds_of_argument_are_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        metamer.reconstruct(RGB, **kwargs)


def test_complex_and_non_numeric_colours_are_refused():
    with pytest.raises(ValueError, match="complex values"):
        metamer.reconstruct(np.array([0.3 + 1j, 0.2, 0.1]))
    with pytest.raises(ValueError, match="complex values"):
        metamer.slices(np.zeros((2, 2, 3), dtype=complex))
    with pytest.raises(ValueError, match="expected numbers"):
        metamer.reconstruct(np.array(["a", "b", "c"]))
    assert metamer.reconstruct(np.array([1, 0, 0], dtype=np.int64)).status == "converged"
