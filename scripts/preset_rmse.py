#!/usr/bin/env python3
"""The plausible preset (least-slope:500, box:0,1) from XYZ and from linear sRGB of the same
surfaces: spectral RMSE, statuses, fallbacks and spectra mostly at the bounds, per set (Ohta via
colour-science, the built-in ColorChecker and CIE 224:2017 samples).

    python3 scripts/preset_rmse.py
"""
import warnings, numpy as np, metamer
warnings.simplefilter("ignore")
import colour
shape = colour.SpectralShape(380, 780, 5)
cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
d65 = colour.SDS_ILLUMINANTS["D65"]
sets = {"Ohta": [sd.copy().align(shape) for sd in colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"].values()]}
for name, b in [("ColorChecker (BabelColor)", "colorchecker"), ("CIE 224 CES", "cie2017-ces")]:
    cs = metamer.builtin("reflectances", b)
    sets[name] = [colour.SpectralDistribution(cs.values[:, i], cs.wavelengths) for i in range(cs.values.shape[1])]
kw = dict(mode="reflectance:d65", basis="least-slope:500", constraints="box:0,1")
for name, sds in sets.items():
    truth = np.array([sd.copy().align(shape).values for sd in sds])
    xyz = np.array([colour.sd_to_XYZ(sd, cmfs, d65) / 100 for sd in sds])
    rgb = colour.XYZ_to_RGB(xyz, "sRGB", apply_cctf_encoding=False)
    for label, r in [("linear sRGB", metamer.reconstruct(rgb, rgb_space="linear-srgb", **kw)),
                     ("XYZ", metamer.reconstruct(xyz, response="cie1931-xyz", **kw))]:
        v = r.values
        rmse = np.sqrt(((v - truth) ** 2).mean())
        fb = int(np.isin(r.spectrum_from.astype(str), ["least_change", "exact_fallback"]).sum())
        combs = int((((v <= 1e-9) | (v >= 1 - 1e-9)).sum(axis=1) * 2 > v.shape[1]).sum())
        conv = int((r.status.astype(str) == "converged").sum())
        print(f"{name} ({len(sds)}) from {label}: RMSE {rmse:.4f}, {conv} converged, {fb} by fallback, {combs} mostly 0s and 1s")
