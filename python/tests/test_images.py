"""Whole images: slices through the core's image engine agree with solving each pixel, files and
arrays alike, and Ctrl-C cancels a long one."""

from __future__ import annotations

import os
import pathlib
import signal
import threading
import time

import numpy as np
import pytest

import metamer

PHOTO = pathlib.Path(__file__).resolve().parents[2] / "assets" / "photos" / "astronaut.png"


def _srgb_decode(v):
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def test_slices_of_pixels_are_each_pixel_s_spectrum_at_the_wavelength():
    codes = np.random.default_rng(5).integers(0, 256, size=(4, 5, 3), dtype=np.uint8)
    s = metamer.slices(codes, (450.0, 552.5))
    assert s.planes.shape == (2, 4, 5) and s.planes.dtype == np.float32
    assert s.counts["converged"] == 20 and sum(
        v for k, v in s.counts.items() if k not in ("exact_fallback", "nearest_reachable")
    ) == 20
    linear = _srgb_decode(codes.astype(np.float64) / 255).astype(np.float32).astype(np.float64)
    r = metamer.reconstruct(
        linear, rgb_space="linear-srgb", mode="reflectance:d65", constraints="box:0,1"
    )
    at_450 = r.values[..., list(r.wavelengths).index(450.0)]
    i = list(r.wavelengths).index(550.0)
    at_552 = 0.5 * (r.values[..., i] + r.values[..., i + 1])
    np.testing.assert_allclose(s.planes[0], at_450, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(s.planes[1], at_552, rtol=1e-4, atol=1e-6)
    # The same pixels as encoded floats, and as 16-bit codes, are the same image.
    floats = metamer.slices(codes / 255.0, (450.0, 552.5))
    np.testing.assert_allclose(floats.planes, s.planes, rtol=1e-5, atol=1e-6)
    words = metamer.slices(codes.astype(np.uint16) * 257, (450.0, 552.5))
    np.testing.assert_allclose(words.planes, s.planes, rtol=1e-4, atol=1e-5)


def test_a_photo_file_is_sliced_at_a_stride():
    s = metamer.slices(str(PHOTO), (450, 550, 650), stride=8)
    assert s.planes.shape == (3, 64, 64) and s.stride == 8
    assert 0 < s.colours <= 64 * 64
    assert s.counts["converged"] == 64 * 64, s.counts
    assert 0 < s.white <= s.peak <= 1.0 + 1e-9
    assert s.settings["mode"] == "reflectance:d65"


def test_bad_images_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="expected shape"):
        metamer.slices(np.zeros((4, 4, 4), dtype=np.uint8))
    with pytest.raises(ValueError, match="encoded sRGB is 0–1"):
        metamer.slices(np.full((2, 2, 3), 3.0))
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"\x89PNG\r\n\x1a\n not a png")
    with pytest.raises(ValueError, match="broken.png"):
        metamer.slices(broken)
    for stride in (0, -1):
        with pytest.raises(ValueError, match="stride must be at least 1"):
            metamer.slices(np.zeros((2, 2, 3)), stride=stride)
    with pytest.raises(ValueError, match="300 nm is outside the grid 380–780 nm"):
        metamer.slices(np.zeros((2, 2, 3)), (300, 550))


def test_a_nan_pixel_is_no_colour_whatever_the_float_encoding():
    pixels = np.full((2, 2, 3), 0.5)
    pixels[0, 1] = np.nan
    for rgb_space in ("srgb", "linear-srgb"):
        s = metamer.slices(pixels, (550,), rgb_space=rgb_space)
        assert s.counts["invalid"] == 1 and s.counts["converged"] == 3, (rgb_space, s.counts)
        assert np.isnan(s.planes[0, 0, 1]) and np.isfinite(s.planes[0, 1, 1])


def test_the_grid_keyword_sets_the_solve_s_grid_not_the_slices():
    codes = np.full((1, 2, 3), 200, dtype=np.uint8)
    coarse = metamer.slices(codes, (450, 650), grid=(400, 700, 10))
    assert coarse.planes.shape == (2, 1, 2) and coarse.wavelengths == (450.0, 650.0)
    assert coarse.settings["grid"] != metamer.slices(codes, (450, 650)).settings["grid"]
    with pytest.raises(ValueError, match="finite wavelengths"):
        metamer.slices(np.zeros((2, 2, 3)), (float("nan"),))


def test_ctrl_c_cancels_a_long_image(ctrl_c):
    codes = np.random.default_rng(9).integers(0, 256, size=(1500, 1500, 3), dtype=np.uint8)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        metamer.slices(codes, (450, 550, 650))
    cancelled = time.perf_counter() - started
    timer.join()
    # The whole image takes seconds (2.25 M pixels, two million distinct colours: twenty times
    # its first 75 rows); the cancel lands within a chunk of the engine's work.
    started = time.perf_counter()
    metamer.slices(codes[:75], (450, 550, 650))
    twentieth = time.perf_counter() - started
    assert cancelled < 0.3 + max(1.0, 2 * twentieth), (cancelled, twentieth)
