"""Spectral images as truth: cubes written by colour-science (EXR) and by numpy (ENVI) read back
exactly, and ``metamer.evaluate`` checked against independent computations: targets rendered by
colour-science, spectra recovered by ``metamer.reconstruct``, metrics and statistics by numpy."""

from __future__ import annotations

import json
import pathlib
import subprocess

import numpy as np
import pytest

import metamer

ROOT = pathlib.Path(__file__).resolve().parents[2]
CES = ROOT / "assets" / "cubes" / "ces99.hdr"


def ces_cube():
    return metamer.read_cube(CES)


def test_envi_written_by_numpy_in_every_layout_reads_back_exactly(tmp_path):
    cube = ces_cube()
    truth = cube.values[:7, :9]  # (H, W, L)
    h, w, n = truth.shape
    scale = 10000.0
    codes = np.round(truth * scale).astype(np.int16)
    order = {"bsq": (2, 0, 1), "bil": (0, 2, 1), "bip": (0, 1, 2)}
    for layout, axes in order.items():
        for dtype, code in ((">i2", 2), ("<u2", 12), (">f8", 5)):
            data = codes.transpose(axes).astype(dtype)
            name = f"c_{layout}_{code}"
            data.tofile(tmp_path / f"{name}.img")
            nm = ", ".join(f"{v / 1000:g}" for v in cube.wavelengths)  # micrometres
            (tmp_path / f"{name}.hdr").write_text(
                f"ENVI\nsamples = {w}\nlines = {h}\nbands = {n}\nheader offset = 0\n"
                f"data type = {code}\ninterleave = {layout}\n"
                f"byte order = {1 if dtype[0] == '>' else 0}\n"
                f"reflectance scale factor = {scale}\n"
                f"wavelength units = Micrometers\nwavelength = {{{nm}}}\n"
            )
            back = metamer.read_cube(tmp_path / f"{name}.hdr")
            assert back.kind == "reflectance"
            assert any("spectrum kind" in note for note in back.notes)
            np.testing.assert_allclose(back.wavelengths, cube.wavelengths, rtol=1e-12)
            expected = (codes.astype(np.float64) / scale).astype(np.float32)
            np.testing.assert_array_equal(back.values, expected, err_msg=f"{layout} {dtype}")


def test_exr_written_by_colour_science_reads_back_exactly(tmp_path):
    colour = pytest.importorskip("colour")
    pytest.importorskip("OpenImageIO")
    from colour.io import Specification_Fichet2021, write_spectral_image_Fichet2021

    cube = ces_cube()
    truth = cube.values[:12, :18]
    for prefix, emissive, kind in (("T", False, "reflectance"), ("S0", True, "emission")):
        path = tmp_path / f"{prefix}.exr"
        write_spectral_image_Fichet2021(
            {prefix: (cube.wavelengths, truth)},
            str(path),
            "float32",
            Specification_Fichet2021(is_emissive=emissive),
        )
        back = metamer.read_cube(path)
        assert back.kind == kind
        np.testing.assert_array_equal(back.wavelengths, cube.wavelengths)
        np.testing.assert_array_equal(back.values, truth)
    # colour-science reads the shipped EXR as metamer does.
    from colour.io import read_spectral_image_Fichet2021

    path = ROOT / "assets" / "cubes" / "ohta1997_colorchecker.exr"
    components = read_spectral_image_Fichet2021(str(path))
    wavelengths, values = components["T"]
    ours = metamer.read_cube(path)
    np.testing.assert_allclose(ours.wavelengths, wavelengths)
    np.testing.assert_array_equal(ours.values, values.astype(np.float32))
    # colour-science's own test images: the same bands and values as its reader gives, with the
    # polarised and bispectral extras left out (and said so).
    resources = pathlib.Path(colour.__file__).parent / "io" / "tests" / "resources"
    for name, prefix, kind, note in (
        ("Ohta1997.exr", "T", "reflectance", None),
        ("D65.exr", "S0", "emission", None),
        ("Polarised.exr", "S0", "emission", "polarised"),
        ("BiSpectral.exr", "T", "reflectance", "re-radiation"),
    ):
        ours = metamer.read_cube(resources / name)
        assert ours.kind == kind, name
        wavelengths, values = read_spectral_image_Fichet2021(str(resources / name))[prefix]
        np.testing.assert_allclose(ours.wavelengths, wavelengths, err_msg=name)
        np.testing.assert_array_equal(ours.values, values.astype(np.float32), err_msg=name)
        if note:
            assert any(note in n for n in ours.notes), (name, ours.notes)


def _nan_stats(a):
    v = np.asarray(a, dtype=np.float64).ravel()
    return dict(
        mean=np.nanmean(v),
        median=np.nanmedian(v),
        p95=np.nanpercentile(v, 95),
        max=np.nanmax(v),
        undefined=int(np.isnan(v).sum()),
    )


def test_the_statistics_are_numpy_s_on_the_per_pixel_maps():
    e = metamer.evaluate(ces_cube(), methods=["smits1999", "otsu2018"])
    assert list(e.methods) == ["paper", "smits1999", "otsu2018"]
    for m in e.methods.values():
        assert sum(m.statuses.values()) == 54 * 66
        for metric in metamer._evaluate.METRICS:
            assert m.maps[metric].shape == (54, 66)
            expected = _nan_stats(m.maps[metric])
            for k, v in expected.items():
                assert m.stats[metric][k] == pytest.approx(v, rel=1e-12, abs=1e-15), (
                    m.name,
                    metric,
                    k,
                )


def test_per_pixel_errors_agree_with_an_independent_computation():
    """Targets rendered by colour-science (ASTM E308, what users call), spectra recovered by
    ``metamer.reconstruct`` from them, RMSE / MRAE / spectral angle / ΔE00 by numpy and
    colour-science: the same per-pixel errors as ``metamer.evaluate``'s maps."""
    colour = pytest.importorskip("colour")
    cube = ces_cube()
    # One pixel per sample: the top-left pixel of each patch.
    truth = cube.values[::6, ::6]  # (9, 11, 81)
    e = metamer.evaluate(truth, cube.wavelengths)
    shape = colour.SpectralShape(380, 780, 5)
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(shape)
    d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(shape)
    f11 = colour.SDS_ILLUMINANTS["FL11"].copy().align(shape)
    flat = truth.reshape(-1, 81).astype(np.float64)
    xyz = np.array(
        [
            colour.sd_to_XYZ(colour.SpectralDistribution(s, shape), cmfs, d65) / 100
            for s in flat
        ]
    )
    rgb = colour.XYZ_to_RGB(xyz, "sRGB", apply_cctf_encoding=False)
    r = metamer.reconstruct(
        rgb, rgb_space="linear-srgb", mode="reflectance:d65", constraints=("box:0,1",)
    )
    assert (r.status == "converged").all()
    rec = r.values
    rmse = np.sqrt(((rec - flat) ** 2).mean(axis=1))
    pos = flat > 0
    mrae = np.array([np.mean(np.abs(a[p] - b[p]) / b[p]) for a, b, p in zip(rec, flat, pos)])
    cos = (rec * flat).sum(1) / (np.linalg.norm(rec, axis=1) * np.linalg.norm(flat, axis=1))
    sam = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    maps = e.methods["paper"].maps
    # ASTM E308 and Metamer's plain 5 nm sums differ in the last decimals of XYZ, so the
    # recovered spectra differ a little (9e-6 in RMSE when this was written).
    np.testing.assert_allclose(maps["rmse"].ravel(), rmse, atol=1e-4)
    np.testing.assert_allclose(maps["mrae"].ravel(), mrae, rtol=1e-3, atol=1e-4)
    np.testing.assert_allclose(maps["sam_deg"].ravel(), sam, atol=1e-2)
    # ΔE00 under F11 between truth and the recovered spectra, by colour-science.
    white = colour.sd_to_XYZ(colour.SpectralDistribution(np.ones(81), shape), cmfs, f11) / 100

    def de(method):
        def lab(s):
            sd = colour.SpectralDistribution(s, shape)
            x = colour.sd_to_XYZ(sd, cmfs, f11, method=method) / 100
            return colour.XYZ_to_Lab(x, colour.XYZ_to_xy(white))

        return np.array([colour.delta_E(lab(a), lab(b), method="CIE 2000") for a, b in zip(rec, flat)])

    # The targets here and Metamer's differ in the fifth decimal (Metamer's D65 frame is
    # white-balanced to the sRGB white), and F11's narrow lines amplify the difference of the
    # box:0,1 spectra recovered from them: agreement within 1 % (0.9 % when this was written),
    # with colour-science's default weights (ASTM E308) as with its plain sums.
    got = maps["de2000_second_light"].ravel()
    for method in ("Integration", "ASTM E308"):
        np.testing.assert_allclose(got, de(method), rtol=1.5e-2, atol=1e-3, err_msg=method)
    # Under the first light the colours match: ΔE00 is rounding.
    assert np.nanmax(maps["de2000"]) < 1e-3


def test_evaluate_agrees_with_the_cli(tmp_path, cli_path):
    out = tmp_path / "out"
    subprocess.run(
        [str(cli_path), "evaluate", "--image", str(CES), "--method", "smits1999", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    table = json.loads((out / "evaluate.json").read_text())
    e = metamer.evaluate(CES, methods="smits1999")
    for row in table["methods"]:
        m = e.methods[row["name"]]
        assert m.statuses == row["statuses"]
        for metric in metamer._evaluate.METRICS:
            for k in ("mean", "median", "p95", "max"):
                assert m.stats[metric][k] == pytest.approx(row[metric][k], rel=1e-12), (
                    row["name"],
                    metric,
                    k,
                )


def test_bad_cubes_are_refused_with_the_reason(tmp_path):
    with pytest.raises(ValueError, match="31 bands and 3 wavelengths"):
        metamer.evaluate(np.zeros((2, 2, 31), np.float32), [400, 500, 600])
    with pytest.raises(ValueError, match="must increase"):
        metamer.evaluate(np.zeros((1, 1, 3), np.float32), [400, 390, 600])
    with pytest.raises(ValueError, match="shape \\(height, width, bands\\)"):
        metamer.evaluate(np.zeros((4, 31), np.float32), np.arange(400, 710, 10))
    with pytest.raises(TypeError, match="band wavelengths"):
        metamer.evaluate(np.zeros((1, 1, 3), np.float32))
    with pytest.raises(ValueError, match="emission spectra"):
        metamer.evaluate(
            np.ones((1, 1, 3), np.float32), [500, 550, 600], kind="emission", methods="smits1999"
        )
    with pytest.raises(ValueError, match="nosuch"):
        metamer.evaluate(ces_cube(), methods="nosuch")
    with pytest.raises(ValueError, match="not a spectral image"):
        metamer.read_cube(ROOT / "assets" / "photos" / "astronaut.png")
    # A NaN pixel is invalid and has no metrics; the others are scored.
    cube = np.full((1, 2, 31), 0.4, np.float32)
    cube[0, 1, 5] = np.nan
    e = metamer.evaluate(cube, np.arange(400, 710, 10), grid=(400, 700, 10))
    paper = e.methods["paper"]
    assert paper.statuses == {"converged": 1, "invalid": 1}
    assert np.isnan(paper.maps["rmse"][0, 1]) and paper.stats["rmse"]["undefined"] == 1
