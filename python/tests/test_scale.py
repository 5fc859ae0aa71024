"""At the scale of real work: repeated colours solved once, float32 spectra, only the columns
asked for, batches read a chunk at a time, the prepared setup reused, colour-science objects
built fast, and envelopes of a batch."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

import metamer

PHOTO = dict(rgb_space="srgb", mode="reflectance:d65", constraints="box:0,1")


def _image(seed=5, levels=6, shape=(40, 30, 3)):
    """An 8-bit image with many repeated colours (few levels per channel)."""
    codes = np.random.default_rng(seed).integers(0, levels, size=shape) * (255 // (levels - 1))
    return codes.astype(np.uint8)


def test_repeated_colours_are_solved_once_with_the_answer_each_has_alone():
    image = _image()
    r = metamer.reconstruct(image, **PHOTO)
    flat = image.reshape(-1, 3)
    distinct, first, back = np.unique(flat, axis=0, return_index=True, return_inverse=True)
    assert r.distinct == len(distinct) < flat.shape[0] / 2
    # Each distinct colour solved on its own gives exactly what every pixel of that colour got.
    alone = metamer.reconstruct(flat[first], **PHOTO)
    back = back.reshape(-1)
    for column in ("values", "target", "achieved", "residual", "relative_residual", "steps",
                   "distance_to_reachable", "nearest_reachable"):
        got = getattr(r, column).reshape((flat.shape[0],) + getattr(alone, column).shape[1:])
        np.testing.assert_array_equal(got, getattr(alone, column)[back], err_msg=column)
    assert np.array_equal(r.status.reshape(-1), alone.status[back])
    assert np.array_equal(r.spectrum_from.reshape(-1), alone.spectrum_from[back])
    # A batch without repeats is its own distinct set.
    assert metamer.reconstruct(flat[first], **PHOTO).distinct == len(first)


def test_rows_that_repeat_an_invalid_or_noted_row_share_its_error_and_notes():
    rows = np.array([[0.2, 0.3, 0.1], [np.nan, 0.1, 0.1], [0.2, 0.3, 0.1], [np.nan, 0.1, 0.1],
                     [5.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    r = metamer.reconstruct(rows, mode="reflectance:d65", constraints="box:0,1")
    assert r.distinct == 3
    assert r.status.tolist() == ["converged", "invalid", "converged", "invalid", "infeasible",
                                 "infeasible"]
    assert sorted(r.errors) == [1, 3]
    assert r.errors[1].startswith("row 1: ") and r.errors[3].startswith("row 3: ")
    assert r.errors[1][len("row 1: "):] == r.errors[3][len("row 3: "):]
    assert sorted(r.notes) == [4, 5] and r.notes[4] == r.notes[5]
    with pytest.raises(ValueError, match="^row 1: "):
        metamer.reconstruct(rows, invalid="raise")


def test_an_image_array_agrees_with_the_image_engine():
    image = _image(seed=9, levels=9)
    r = metamer.reconstruct(image, **PHOTO)
    s = metamer.slices(image, (450, 550, 650))
    at = [list(r.wavelengths).index(w) for w in (450, 550, 650)]
    planes = np.moveaxis(r.values[..., at], -1, 0)
    # (The engine keeps float32 slices.)
    np.testing.assert_allclose(planes, s.planes, rtol=0, atol=2e-6)
    assert s.colours == r.distinct


def test_float32_spectra_are_the_float64_ones_rounded():
    rgb = np.random.default_rng(2).uniform(0.02, 0.95, (300, 3))
    r64 = metamer.reconstruct(rgb)
    r32 = metamer.reconstruct(rgb, dtype=np.float32)
    assert r32.values.dtype == np.float32 and r64.values.dtype == np.float64
    assert np.array_equal(r32.values, r64.values.astype(np.float32))
    assert np.array_equal(r32.residual, r64.residual)
    with pytest.raises(ValueError, match="float64 .default. or float32"):
        metamer.reconstruct(rgb, dtype=np.int32)


def test_only_the_columns_asked_for_are_kept():
    rgb = np.random.default_rng(3).uniform(0.02, 0.95, (50, 3))
    full = metamer.reconstruct(rgb, mode="reflectance:d65", constraints="box:0,1")
    lean = metamer.reconstruct(rgb, mode="reflectance:d65", constraints="box:0,1",
                               keep=("values", "status"))
    assert np.array_equal(lean.values, full.values)
    assert np.array_equal(lean.status, full.status)
    for column in ("target", "achieved", "residual", "relative_residual", "steps", "elapsed_s",
                   "spectrum_from", "reachability_decided", "nearest_reachable",
                   "distance_to_reachable", "distance_lower_bound"):
        assert getattr(lean, column) is None, column
    some = metamer.reconstruct(rgb, keep=("reachability", "residual"))
    assert some.values is None and some.reachability_decided.shape == (50,)
    assert some.nearest_reachable.shape == (50, 3) and some.residual.shape == (50,)
    with pytest.raises(ValueError, match="keep the target and achieved|needs the target"):
        lean.de2000
    with pytest.raises(ValueError, match="the spectra were not kept"):
        some.to_msds()
    with pytest.raises(ValueError, match="unknown column 'value'.*values"):
        metamer.reconstruct(rgb, keep=("value",))
    # Status alone is a valid request, and the status is always there.
    assert metamer.reconstruct(rgb, keep=()).counts == {"converged": 50}


def test_a_batch_larger_than_memory_is_read_and_solved_a_chunk_at_a_time(tmp_path):
    rgb = np.random.default_rng(4).uniform(0.02, 0.95, (1000, 3))
    path = tmp_path / "colours.npy"
    np.save(path, rgb)
    whole = metamer.reconstruct(rgb, dtype=np.float32, keep=("values", "status"))
    out = np.lib.format.open_memmap(tmp_path / "spectra.npy", mode="w+", dtype=np.float32,
                                    shape=(1000, 81))
    seen = []
    for chunk in metamer.reconstruct_chunks(path, chunk_rows=300, dtype=np.float32,
                                            keep=("values", "status")):
        out[chunk.start:chunk.stop] = chunk.result.values
        seen.append((chunk.start, chunk.stop, chunk.result.status.shape))
    out.flush()
    assert seen == [(0, 300, (300,)), (300, 600, (300,)), (600, 900, (300,)),
                    (900, 1000, (100,))]
    assert np.array_equal(np.load(tmp_path / "spectra.npy"), whole.values)
    # An image as a memmap, a band of rows at a time, keeps its shape per chunk.
    image = np.lib.format.open_memmap(tmp_path / "image.npy", mode="w+", dtype=np.uint8,
                                      shape=(20, 10, 3))
    image[:] = _image(shape=(20, 10, 3))
    chunks = list(metamer.reconstruct_chunks(image, chunk_rows=8, **PHOTO))
    assert [c.result.values.shape for c in chunks] == [(8, 10, 81), (8, 10, 81), (4, 10, 81)]
    with pytest.raises(ValueError, match="reads a .npy file"):
        next(metamer.reconstruct_chunks(tmp_path / "colours.csv"))
    (tmp_path / "broken.npy").write_bytes(b"not numpy")
    with pytest.raises(ValueError, match="broken.npy: not a readable .npy file"):
        next(metamer.reconstruct_chunks(tmp_path / "broken.npy"))
    with pytest.raises(ValueError, match="chunk_rows must be at least 1"):
        next(metamer.reconstruct_chunks(rgb, chunk_rows=0))


def test_a_reused_setup_gives_the_fresh_answer_and_an_edited_curve_file_is_read_again(tmp_path):
    srgb = metamer.builtin("response", "srgb")
    path = tmp_path / "response.csv"

    def write(scale):
        rows = ["wavelength,r,g,b"] + [
            f"{w:g},{float(v[0] * scale)!r},{float(v[1] * scale)!r},{float(v[2] * scale)!r}"
            for w, v in zip(srgb.wavelengths, srgb.values)
        ]
        path.write_text("\n".join(rows) + "\n")

    write(1.0)
    a = metamer.reconstruct([0.2, 0.3, 0.1], response=str(path))
    again = metamer.reconstruct([0.2, 0.3, 0.1], response=str(path))
    assert np.array_equal(a.values, again.values)
    # The same file twice as bright: the spectrum for the same numbers halves. (The file's
    # modification time moves on, as an editor's save would move it.)
    write(2.0)
    stat = os.stat(path)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    b = metamer.reconstruct([0.2, 0.3, 0.1], response=str(path))
    np.testing.assert_allclose(b.values, a.values / 2, rtol=1e-6, atol=1e-12)
    # Curves given as data are part of the problem: different data, different answer.
    c = metamer.reconstruct([0.2, 0.3, 0.1], response=(srgb.wavelengths, srgb.values * 4))
    np.testing.assert_allclose(c.values, a.values / 4, rtol=1e-6, atol=1e-12)


def test_colour_science_objects_are_built_fast_and_equal_to_the_constructors():
    colour = pytest.importorskip("colour")
    rgb = np.random.default_rng(6).uniform(0.02, 0.95, (10_000, 3))
    r = metamer.reconstruct(rgb, mode="reflectance:d65", constraints="box:0,1")
    started = time.perf_counter()
    msds = r.to_msds()
    built = time.perf_counter() - started
    slow = colour.MultiSpectralDistributions(r.values[:40].T, r.wavelengths,
                                             name="metamer reconstruct",
                                             labels=[str(i) for i in range(40)])
    assert msds.values.shape == (81, 10_000)
    assert np.array_equal(msds.values, r.values.T)
    assert msds.labels == [str(i) for i in range(10_000)]
    assert msds.display_labels == msds.labels
    few = metamer.reconstruct(rgb[:40], mode="reflectance:d65", constraints="box:0,1").to_msds()
    assert few == slow
    np.testing.assert_array_equal(few[555.5], slow[555.5])
    np.testing.assert_array_equal(
        few.copy().align(colour.SpectralShape(400, 700, 10)).values,
        slow.copy().align(colour.SpectralShape(400, 700, 10)).values,
    )
    # Each column is its own copy: changing one changes neither the others nor the result.
    few.signals["3"].values = np.zeros(81)
    assert np.array_equal(few.signals["4"].values, r.values[4])
    assert not np.shares_memory(msds.signals["0"].values, r.values)
    assert np.array_equal(r.values[3], metamer.reconstruct(rgb[3], mode="reflectance:d65",
                                                           constraints="box:0,1").values)
    # Individually too, and with XYZ as colour-science computes it.
    sds = r.to_sds()[:40]
    assert [sd.name for sd in sds[:2]] == ["metamer 0: converged", "metamer 1: converged"]
    for i in (0, 17, 39):
        assert np.array_equal(sds[i].values, r.values[i])
        np.testing.assert_allclose(colour.sd_to_XYZ(sds[i]), colour.sd_to_XYZ(slow.signals[str(i)]))
    # (Not a timing test: only a bound far above the measured 0.08 s, to catch the constructor's
    # 3.4 s coming back.)
    assert built < 2.0, built


def test_method_results_convert_to_colour_science_objects_too():
    pytest.importorskip("colour")
    m = metamer.method("smits1999", np.random.default_rng(8).uniform(0.05, 0.9, (5, 3)))
    msds = m.to_msds()
    assert msds.name == "smits1999" and np.array_equal(msds.values, m.values.T)
    assert [sd.name for sd in m.to_sds()][:2] == ["smits1999 0", "smits1999 1"]


def test_envelopes_of_a_batch_are_those_of_each_colour():
    rgb = np.array([[0.5, 0.5, 0.5], [0.3, 0.2, 0.1], [0.05, 0.1, 0.3]])
    kw = dict(mode="reflectance:d65", constraints="box:0,1")
    batch = metamer.envelope(rgb, **kw)
    assert isinstance(batch, list) and len(batch) == 3
    for one, colour_ in zip(batch, rgb):
        alone = metamer.envelope(colour_, **kw)
        assert one.status == alone.status == "solved"
        np.testing.assert_array_equal(one.lower, alone.lower)
        np.testing.assert_array_equal(one.upper, alone.upper)
    assert len(metamer.envelope(rgb.reshape(3, 1, 3), **kw)) == 3
    with pytest.raises(ValueError, match="row 1: target channel 0 is NaN"):
        metamer.envelope([[0.2, 0.2, 0.2], [np.nan, 0.1, 0.1]], **kw)


def test_an_unaligned_array_is_read_as_well_as_an_aligned_one():
    # (What an array unpickled from another process, e.g. a Dask worker's block, can be.)
    rgb = np.random.default_rng(10).uniform(0.02, 0.95, (20, 3))
    buffer = np.zeros(rgb.nbytes + 1, dtype=np.uint8)
    unaligned = np.frombuffer(buffer.data, dtype=np.float64, count=rgb.size, offset=1).reshape(20, 3)
    np.copyto(np.ndarray((20, 3), dtype=np.float64, buffer=buffer.data, offset=1), rgb)
    assert not unaligned.flags.aligned and np.array_equal(unaligned, rgb)
    assert np.array_equal(metamer.reconstruct(unaligned).values, metamer.reconstruct(rgb).values)
    assert np.array_equal(metamer.method("smits1999", unaligned).values,
                          metamer.method("smits1999", rgb).values)


def test_a_relative_curve_file_is_the_one_in_the_current_folder(tmp_path, monkeypatch):
    # Two folders, each with a `curves.csv` of the same size and modification time but other
    # numbers (the second twice the first): after a change of folder, the other file is read.
    srgb = metamer.builtin("response", "srgb")
    for folder, scale in (("a", 1.0), ("b", 2.0)):
        (tmp_path / folder).mkdir()
        rows = ["wavelength,r,g,b"] + [
            f"{w:g}," + ",".join(f"{float(v) * scale:.12e}" for v in values)
            for w, values in zip(srgb.wavelengths, srgb.values)
        ]
        path = tmp_path / folder / "curves.csv"
        path.write_text("\n".join(rows) + "\n")
        os.utime(path, ns=(1_700_000_000 * 10**9, 1_700_000_000 * 10**9))
    assert (tmp_path / "a/curves.csv").stat().st_size == (tmp_path / "b/curves.csv").stat().st_size
    monkeypatch.chdir(tmp_path / "a")
    a = metamer.reconstruct([0.2, 0.3, 0.1], response="curves.csv")
    monkeypatch.chdir(tmp_path / "b")
    b = metamer.reconstruct([0.2, 0.3, 0.1], response="curves.csv")
    np.testing.assert_allclose(b.values, a.values / 2, rtol=1e-6, atol=1e-12)


def test_copied_colour_science_objects_own_their_settings():
    pytest.importorskip("colour")
    r = metamer.reconstruct(np.random.default_rng(13).uniform(0.05, 0.9, (3, 3)))
    sds = r.to_sds()
    sds[1].extrapolator_kwargs["method"] = "Linear"
    sds[1].interpolator_kwargs["x"] = 1
    for i in (0, 2):
        assert sds[i].extrapolator_kwargs.get("method") != "Linear"
        assert "x" not in sds[i].interpolator_kwargs
    msds = r.to_msds()
    signals = list(msds.signals.values())
    signals[2].extrapolator_kwargs["method"] = "Linear"
    assert signals[1].extrapolator_kwargs.get("method") != "Linear"


def test_chunks_of_a_one_dimensional_npy_are_refused(tmp_path):
    np.save(tmp_path / "one.npy", np.array([0.2, 0.3, 0.1]))
    with pytest.raises(ValueError, match=r"a batch of colours, shape \(rows, \.\.\., N\)"):
        next(metamer.reconstruct_chunks(tmp_path / "one.npy"))


def test_big_endian_codes_are_the_same_codes():
    codes = np.array([[[65535, 32768, 1000]]], dtype=np.uint16)
    native = metamer.reconstruct(codes, rgb_space="srgb", mode="reflectance:d65",
                                 constraints="box:0,1")
    swapped = metamer.reconstruct(codes.astype(">u2"), rgb_space="srgb", mode="reflectance:d65",
                                  constraints="box:0,1")
    assert np.array_equal(native.values, swapped.values)
    assert np.array_equal(metamer.slices(codes.astype(">u2")).planes, metamer.slices(codes).planes)
