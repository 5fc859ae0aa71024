"""Shapes, dtypes and per-row statuses: results keep the leading shape of the colours."""

from __future__ import annotations

import numpy as np
import pytest

import metamer


def test_leading_shapes_are_kept_and_dtypes_are_numpy_s(seeded_rgb):
    image = seeded_rgb[:24].reshape(4, 6, 3)
    r = metamer.reconstruct(image)
    assert r.shape == (4, 6)
    assert r.values.shape == (4, 6, 81) and r.values.dtype == np.float64
    assert r.achieved.shape == r.target.shape == (4, 6, 3)
    for name in ("residual", "relative_residual", "de2000", "elapsed_s"):
        assert getattr(r, name).shape == (4, 6) and getattr(r, name).dtype == np.float64
    assert r.steps.shape == (4, 6) and r.steps.dtype == np.int64
    assert r.status.shape == (4, 6) and r.status.dtype.kind == "U"
    assert r.wavelengths.shape == (81,)
    np.testing.assert_array_equal(r.wavelengths, np.arange(380.0, 781.0, 5.0))
    # Row order is kept: the flat result equals the reshaped one.
    flat = metamer.reconstruct(seeded_rgb[:24])
    np.testing.assert_array_equal(flat.values.reshape(4, 6, 81), r.values)


def test_one_colour_gives_scalars_and_one_spectrum():
    r = metamer.reconstruct([0.2, 0.4, 0.1])
    assert r.shape == () and r.values.shape == (81,) and r.achieved.shape == (3,)
    assert str(r.status) == "converged" and bool(r.converged)
    assert r.residual <= 1e-6 * np.linalg.norm([0.2, 0.4, 0.1])


def test_integer_and_float32_input_is_read_as_float64():
    a = metamer.reconstruct(np.array([[1, 0, 0], [0, 2, 1]], dtype=np.int32))
    b = metamer.reconstruct(np.array([[1.0, 0, 0], [0, 2, 1]], dtype=np.float32))
    c = metamer.reconstruct([[1.0, 0.0, 0.0], [0.0, 2.0, 1.0]])
    np.testing.assert_array_equal(a.values, c.values)
    np.testing.assert_array_equal(b.values, c.values)
    assert a.target.dtype == np.float64


def test_an_empty_batch_is_an_empty_result():
    r = metamer.reconstruct(np.zeros((0, 3)))
    assert r.values.shape == (0, 81) and r.status.shape == (0,)


def test_the_achieved_colour_is_the_returned_spectrum_s_and_converged_holds(seeded_rgb):
    r = metamer.reconstruct(seeded_rgb, mode="reflectance:d65", constraints="box:0,1")
    srgb = metamer.builtin("response", "srgb")
    d65 = metamer.builtin("illuminant", "d65")
    # Recompute the colour of each spectrum independently: Σ ρ·I·c̄·Δλ / Σ I·ȳ·Δλ on the grid.
    w = r.wavelengths
    curves = np.stack([np.interp(w, srgb.wavelengths, srgb.values[:, c]) for c in range(3)])
    power = np.interp(w, d65.wavelengths, d65.values[:, 0])
    assert np.all(r.values >= 0) and np.all(r.values <= 1)
    assert np.all(r.converged)
    # The white balance of the discrete frame rescales each channel so ρ ≡ 1 gives the white
    # exactly: the recomputed colours agree up to that per-channel factor, the same for all rows.
    raw = r.values @ (curves * power).T
    ratio = r.achieved / raw
    np.testing.assert_allclose(ratio, np.broadcast_to(ratio[0], ratio.shape), rtol=1e-9)
    relative = np.linalg.norm(r.target - r.achieved, axis=-1) / np.linalg.norm(r.target, axis=-1)
    assert np.all(relative <= 1e-6)


def test_a_nan_row_gets_its_own_status_and_the_batch_survives():
    rgb = np.array([[0.2, 0.4, 0.1], [np.nan, 0.1, 0.1], [0.3, 0.3, np.inf]])
    r = metamer.reconstruct(rgb)
    assert r.status.tolist() == ["converged", "invalid", "invalid"]
    assert np.isnan(r.values[1]).all() and np.isnan(r.residual[1]) and r.steps[1] == 0
    assert r.errors[1].startswith("row 1: target channel 0 is NaN")
    assert r.errors[2].startswith("row 2: target channel 2 is inf")
    assert set(r.errors) == {1, 2}
    np.testing.assert_array_equal(r.values[0], metamer.reconstruct(rgb[0]).values)
    with pytest.raises(ValueError, match="row 1: target channel 0 is NaN"):
        metamer.reconstruct(rgb, invalid="raise")


def test_statuses_are_the_solver_s_own(seeded_rgb):
    # Outside the [0, 1] box's reach: infeasible, with the nearest reachable spectrum.
    r = metamer.reconstruct([1.6, 0.1, 0.1], mode="reflectance:d65", constraints="box:0,1")
    assert str(r.status) == "infeasible" and str(r.spectrum_from) == "nearest_reachable"
    # The step cap, honestly reported, without the fallback.
    capped = metamer.reconstruct([0.9, 0.05, 0.02], max_steps=3, fallback=False)
    assert str(capped.status) != "converged" and capped.steps == 3


def test_curve_sets_from_colour_science_objects_are_accepted():
    colour = pytest.importorskip("colour")
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    d65 = colour.SDS_ILLUMINANTS["D65"]
    r = metamer.reconstruct(
        [0.2, 0.3, 0.25], response=cmfs, illuminant=d65, mode="reflectance", constraints="box:0,1"
    )
    assert str(r.status) == "converged"
    assert r.settings["response"] == cmfs.name
    assert r.settings["mode"] == f"reflectance:{d65.name}"
    assert r.settings["curves_given_as_data"] == ["response", "illuminant"]
    # An illuminant by name under mode="reflectance" is the built-in one.
    by_name = metamer.reconstruct([0.2, 0.3, 0.25], illuminant="a", mode="reflectance")
    same = metamer.reconstruct([0.2, 0.3, 0.25], mode="reflectance:a")
    np.testing.assert_array_equal(by_name.values, same.values)


def test_results_convert_to_colour_science_objects(seeded_rgb):
    colour = pytest.importorskip("colour")
    r = metamer.reconstruct(seeded_rgb[:5])
    sds = r.to_sds()
    assert len(sds) == 5 and isinstance(sds[0], colour.SpectralDistribution)
    np.testing.assert_array_equal(sds[3].values, r.values[3])
    np.testing.assert_array_equal(sds[3].wavelengths, r.wavelengths)
    msds = r.to_msds()
    assert msds.values.shape == (81, 5)
    np.testing.assert_array_equal(msds.values[:, 2], r.values[2])
    cc = metamer.builtin("reflectances", "colorchecker").to_msds()
    assert cc.values.shape[1] == 24


def test_the_catalogue_lists_what_the_keywords_accept():
    names = metamer.catalogue()
    assert {"srgb", "lms", "cie1931-xyz"} <= set(names["responses"])
    assert {"cycle", "cycle-sor", "newton"} == set(names["solvers"])
    assert "smits1999" in names["methods"] and "d65" in names["illuminants"]
    for kind, rows in names.items():
        assert rows and all(isinstance(h, str) and h for h in rows.values()), kind


def test_mismatch_parts_metamers_under_another_light():
    # Two different reflectances with the same colour under D65: the plain cycle's and the
    # smooth preset's spectrum.
    target = [0.35, 0.25, 0.15]
    a = metamer.reconstruct(target, mode="reflectance:d65", constraints="box:0,1")
    b = metamer.reconstruct(
        target, mode="reflectance:d65", constraints="box:0,1", basis="least-slope:40"
    )
    assert not np.allclose(a.values, b.values, atol=1e-3)
    rows = metamer.mismatch(
        np.stack([a.values, b.values]), [("srgb", "reflectance:d65"), ("srgb", "reflectance:a")]
    )
    same, other = rows
    assert same.delta_e[0] == 0 and same.delta_e[1] < 1e-3
    assert other.delta_e[1] > 0.1
    assert same.xyz.shape == (2, 3) and same.srgb8.dtype == np.uint8 and other.clipped.dtype == bool


def test_a_row_the_solver_refuses_is_that_row_s_status_not_the_batch_s():
    # 1e308 linear sRGB maps past f64's range; a subnormal target is solved scaled.
    rgb = np.array([[1e308, 1e308, 1e308], [0.2, 0.3, 0.1], [1e-320, 0.0, 0.0]])
    r = metamer.reconstruct(rgb, rgb_space="linear-srgb")
    assert r.status[0] == "invalid" and "too large" in r.errors[0]
    assert r.status[1] == "converged"
    assert r.status[2] != "invalid" and np.isfinite(r.values[2]).all()
    with pytest.raises(ValueError, match="row 0: this pixel maps"):
        metamer.reconstruct(rgb, rgb_space="linear-srgb", invalid="raise")


def test_a_short_call_is_not_held_up_by_the_cancel_poll():
    import time

    metamer.reconstruct([0.2, 0.4, 0.1])
    times = []
    for _ in range(20):
        started = time.perf_counter()
        metamer.reconstruct([0.2, 0.4, 0.1])
        times.append(time.perf_counter() - started)
    # One colour is a fraction of a millisecond of work; the Ctrl-C poll interval is 50 ms.
    assert sorted(times)[10] < 0.02, sorted(times)


def test_colour_science_is_not_a_dependency_of_the_import():
    import subprocess
    import sys

    code = "import sys, metamer; metamer.reconstruct([0.2, 0.4, 0.1]); print('colour' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
