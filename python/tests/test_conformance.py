"""The conformance suite (issue 36, item 13): the settings space a user can choose, walked on
measured reflectances and lights, every answer checked against an independent computation.

The grid is every combination of

- a response set: the built-in sets, and colour-science's four CIE observers given as data;
- a mode: reflectance under D65, A, FL11 or LED-B3, and emission;
- an input space: a target in the response space (for an observer, colour-science's XYZ of the
  surface), linear sRGB, encoded sRGB;
- a basis: the response curves, the least-slope smooth basis, Gaussians;
- a constraint chain: S ≥ 0, [0, 1], [0, 1] with a slope limit (none for lights);
- a solver: the paper's cycle, over-relaxed, Newton (bounds only); the fallback on or off.

What each case must keep, by colour-science (`colour.sd_to_XYZ`, its default ASTM E308) or by
numpy on the curves as data, never by Metamer's own arithmetic:

- **`converged` holds in the user's frame.** The colour of the answer, computed independently,
  is the colour asked for: an observer's XYZ by colour-science (to the 360 vs 380 nm range,
  2e-4 of a component), any other set by numpy's sum k·Σ S·I·c̄·Δλ (to rounding), an sRGB pixel
  through colour-science's sRGB matrix (and the stated XYZ scaling under another light).
- **Every other status is true too:** a run that says it did not converge did not (its residual
  is above the tolerance); an `infeasible` colour has a proven distance above it.
- **One colour, one status:** on a sample of the cases the command line gives the same statuses,
  spectra and steps.

CI runs a seeded sample of the grid (`METAMER_CONFORMANCE_SAMPLE`, default 48 cases); the whole
grid runs with ``METAMER_CONFORMANCE=all python -m pytest python/tests/test_conformance.py``.
"""

from __future__ import annotations

import itertools
import os
import random
import warnings

import numpy as np
import pytest

import metamer

colour = pytest.importorskip("colour")

OBSERVERS = {
    "cie1931-xyz": "CIE 1931 2 Degree Standard Observer",
    "cie1964-xyz": "CIE 1964 10 Degree Standard Observer",
    "cie2015-2-xyz": "CIE 2015 2 Degree Standard Observer",
    "cie2015-10-xyz": "CIE 2015 10 Degree Standard Observer",
}
RESPONSES = [
    "srgb", "cie1931-rgb", "lms", "sigma-sd-merrill", *OBSERVERS,
    *(f"data:{name}" for name in OBSERVERS),
]
MODES = ["reflectance:d65", "reflectance:a", "reflectance:f11", "reflectance:led-b3", "emission"]
LIGHTS = {"d65": "D65", "a": "A", "f11": "FL11", "led-b3": "LED-B3"}
INPUTS = ["target", "linear-srgb", "srgb"]
BASES = ["response", "least-slope:500", "gaussian:450/40,550/40,610/40"]
CHAINS = {"reflectance": [("nonneg",), ("box:0,1",), ("box:0,1", "slope:0.05")],
          "emission": [("nonneg",)]}
SOLVERS = [("cycle", True), ("cycle", False), ("cycle-sor", True), ("newton", True)]

SHAPE = colour.SpectralShape(380, 780, 5)
WAVELENGTHS = np.arange(380, 781, 5, dtype=float)
EPS = 1e-6


def grid():
    """Every valid case: (response, mode, input, basis, constraints, solver, fallback)."""
    cases = []
    for response, mode, space, basis, (solver, fallback) in itertools.product(
        RESPONSES, MODES, INPUTS, BASES, SOLVERS
    ):
        kind = "emission" if mode == "emission" else "reflectance"
        for chain in CHAINS[kind]:
            if solver == "newton" and any(c.startswith("slope") for c in chain):
                continue  # Newton takes bounds only, and says so (tested in test_errors)
            if space != "target" and response in ("lms", "sigma-sd-merrill", "cie1931-rgb"):
                # Pixels reach these by a fitted matrix: checked in the core's tests, not
                # against an sRGB computation here.
                continue
            cases.append((response, mode, space, basis, chain, solver, fallback))
    return cases


def sample():
    cases = grid()
    if os.environ.get("METAMER_CONFORMANCE") == "all":
        return cases
    n = int(os.environ.get("METAMER_CONFORMANCE_SAMPLE", "48"))
    return random.Random(36).sample(cases, min(n, len(cases)))


def _quiet(f, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*args, **kwargs)


def cmfs_of(response):
    name = response.removeprefix("data:")
    return _quiet(colour.MSDS_CMFS.__getitem__, OBSERVERS[name]) if name in OBSERVERS else None


def surfaces(kind):
    """Measured reflectances (ColorChecker N Ohta) or lights (CIE illuminants, scaled to a
    luminance of 0.05–0.5 in emission): the colours' sources, as colour-science SDs."""
    if kind == "reflectance":
        return [sd.copy().align(SHAPE) for sd in colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"].values()]
    lights = []
    for name in ("D65", "A", "FL2", "FL11", "LED-B3", "LED-RGB1", "HP1"):
        sd = _quiet(lambda n: colour.SDS_ILLUMINANTS[n].copy().align(SHAPE), name)
        y = (sd.values * colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(SHAPE).values[:, 1]).sum() * 5
        lights.append(sd * (0.2 / y))
    return lights


def light_of(mode):
    return None if mode == "emission" else _quiet(colour.SDS_ILLUMINANTS.__getitem__, LIGHTS[mode.split(":")[1]])


def grid_curves(response):
    """The response set on the grid, as data: colour-science's for an observer, Metamer's
    shipped table (its data, not its arithmetic) for the others."""
    cmfs = cmfs_of(response)
    if cmfs is not None:
        aligned = cmfs.copy()
        values = np.array([aligned[w] if aligned.shape.start <= w <= aligned.shape.end else [0, 0, 0]
                           for w in WAVELENGTHS])
        return values
    curves = metamer.builtin("response", response)
    return np.array([np.interp(WAVELENGTHS, curves.wavelengths, curves.values[:, c], left=0, right=0)
                     for c in range(curves.values.shape[1])]).T


def frame_colour(response, mode, spectra):
    """The colour of `spectra` (n, L) in the user's frame, computed independently:
    colour-science's XYZ for an observer, k·Σ S·I·c̄·Δλ by numpy for any other set (k = 1 in
    emission, 1/Σ I·ȳ₁₉₃₁·Δλ in reflectance: the CIE 1931 ȳ is the rule for sets that are not
    observers). In emission every set is the plain sum on the grid's samples (k = 1)."""
    cmfs, light = cmfs_of(response), light_of(mode)
    c = grid_curves(response)
    if light is None:
        # Emission: ∫ S·c̄ dλ, k = 1 (CIE XYZ unnormalised), on the grid's samples.
        return spectra @ c * 5
    if cmfs is not None:
        return np.array([
            _quiet(colour.sd_to_XYZ, colour.SpectralDistribution(s, WAVELENGTHS), cmfs, light) / 100
            for s in spectra
        ])
    i = _quiet(lambda: light.copy().align(SHAPE).values)
    xyz = grid_curves("cie1931-xyz")
    k = 1 / ((i * xyz[:, 1]).sum() * 5)
    lit = c * i[:, None] * k
    gain = np.ones(c.shape[1])
    if mode == "reflectance:d65":
        # The stated white balance of a set that is not an observer under the built-in D65
        # (src/core/spectra/space.rs): ρ ≡ 1 is the sRGB standard's white seen through the set's
        # own least-squares XYZ matrix M: its colour a + M·(W_sRGB − W_grid), a its plain sum.
        a = lit.sum(axis=0) * 5
        w_grid = (xyz * i[:, None] * k).sum(axis=0) * 5
        w_srgb = colour.xy_to_XYZ(np.array([0.3127, 0.3290]))
        m = np.linalg.lstsq(xyz, c, rcond=None)[0].T  # c ≈ M·x̄ȳz̄, sample by sample
        gain = (a + m @ (w_srgb - w_grid)) / a
    return spectra @ lit * 5 * gain


def srgb_of_xyz(xyz, mode):
    """Linear sRGB of XYZ by colour-science's sRGB matrix; under a light other than D65 the
    XYZ is first adapted back to D65 by the stated rule (XYZ scaling by the whites)."""
    if mode not in ("emission", "reflectance:d65"):
        cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
        w = _quiet(colour.sd_to_XYZ, colour.sd_ones(SHAPE), cmfs, light_of(mode)) / 100
        d65 = colour.xy_to_XYZ(colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"])
        xyz = xyz * (d65 / w)
    return colour.XYZ_to_RGB(xyz, "sRGB", apply_cctf_encoding=False)


def inputs_of(response, mode, space, spectra):
    """What the user types: the surfaces' colours in the response space (target), or their
    linear or encoded sRGB pixels (through the 1931 observer)."""
    if space == "target":
        return frame_colour(response, mode, spectra)
    xyz = frame_colour("cie1931-xyz", mode, spectra)
    rgb = np.clip(srgb_of_xyz(xyz, mode), 0, None)
    return rgb if space == "linear-srgb" else colour.cctf_encoding(np.clip(rgb, 0, 1), "sRGB")


def keywords(response, mode, space, basis, chain, solver, fallback):
    kw = dict(basis=basis, constraints=chain, solver=solver, fallback=fallback,
              rgb_space=space, max_steps=30_000)
    if response.startswith("data:"):
        kw["response"] = cmfs_of(response)
    else:
        kw["response"] = response
    if mode == "emission":
        kw["mode"] = "emission"
    elif response.startswith("data:"):
        kw["mode"] = "reflectance"
        kw["illuminant"] = light_of(mode)
    else:
        kw["mode"] = mode
    return kw


def check(case):
    """Solves `case` on its surfaces and checks every answer (module doc); returns the result
    and the colours asked."""
    response, mode, space, basis, chain, solver, fallback = case
    kind = "emission" if mode == "emission" else "reflectance"
    spectra = np.array([sd.values for sd in surfaces(kind)])
    asked = inputs_of(response, mode, space, spectra)
    if space == "srgb":
        asked = np.clip(asked, 0, 1)
    kw = keywords(*case)
    r = metamer.reconstruct(asked, **kw)
    what = f"{case}"
    status = r.status.astype(str)
    got = frame_colour(response, mode, r.values)
    observer = cmfs_of(response) is not None
    for i, s in enumerate(status):
        t = r.target[i]
        norm = np.linalg.norm(t)
        if s == "converged":
            if space == "target":
                # The frame: colour-science's XYZ (observers; 2e-4 of a component for the
                # 360–380 nm range) or the independent sum (others; rounding).
                err = np.linalg.norm(got[i] - asked[i])
                tol = EPS * norm + (3e-4 * max(1.0, norm) if observer else 1e-9 * norm)
                assert err <= tol, f"{what} colour {i}: {got[i]} for {asked[i]} ({err:.2e} > {tol:.2e})"
            elif response in ("srgb", "cie1931-xyz", "data:cie1931-xyz"):
                # A pixel: the answer's sRGB in colour-science's frame is the pixel.
                lin = asked[i] if space == "linear-srgb" else colour.cctf_decoding(asked[i], "sRGB")
                back = srgb_of_xyz(frame_colour("cie1931-xyz", mode, r.values[i : i + 1])[0], mode)
                err = np.linalg.norm(back - lin)
                assert err <= 1e-6 * np.linalg.norm(lin) + 5e-4 * max(1.0, np.linalg.norm(lin)), (
                    f"{what} pixel {i}: sRGB {back} for {lin}"
                )
            assert r.relative_residual[i] <= EPS * (1 + 1e-9) or r.residual[i] <= EPS * (1 + 1e-9)
        else:
            # Not converged is true: the residual is above the tolerance.
            assert r.residual[i] > EPS * norm * (1 - 1e-12), f"{what} colour {i}: {s} at {r.residual[i]}"
            if s == "infeasible":
                assert r.distance_lower_bound[i] > EPS * norm * (1 - 1e-12), f"{what} colour {i}"
        if kind == "reflectance" and any(c.startswith("box") for c in chain):
            assert np.all((r.values[i] >= -1e-12) & (r.values[i] <= 1 + 1e-12)), f"{what} colour {i}"
    return r, asked


def cli_flags(case):
    """The CLI's flags for `case`, or None where the CLI cannot name it (curves given as data)
    or the colours are pixels (compared elsewhere, in test_cli_agreement)."""
    response, mode, space, basis, chain, solver, fallback = case
    if response.startswith("data:") or space != "target":
        return None
    flags = ["--response", response, "--basis", basis, "--mode", mode, "--solver", solver,
             "--max-steps", "30000", "--rgb-space", space]
    for c in chain:
        flags += ["--constraint", c]
    return flags if fallback else [*flags, "--no-fallback"]


@pytest.mark.parametrize("case", sample(), ids=lambda c: "|".join(map(str, c)))
def test_every_answer_holds_in_the_user_s_frame(case, cli, tmp_path):
    r, asked = check(case)
    flags = cli_flags(case)
    if flags is None:
        return
    # One colour, one status: the command line agrees on the same colours.
    path = tmp_path / "colours.csv"
    path.write_text("\n".join(",".join(repr(float(v)) for v in row) for row in asked) + "\n")
    records = cli("reconstruct", "--rgb-file", str(path), *flags)
    assert [rec["status"] for rec in records] == list(r.status.astype(str))
    assert [rec["spectrum_from"] for rec in records] == list(r.spectrum_from.astype(str))
    for i, rec in enumerate(records):
        np.testing.assert_allclose(r.values[i], rec["values"], rtol=1e-12, atol=1e-300)


def test_the_grid_is_the_settings_space():
    cases = grid()
    # 12 response sets × 5 modes × inputs × 3 bases × chains × 4 solver settings, less Newton
    # with a slope limit and pixels into fitted sets.
    assert len(cases) > 1500, len(cases)
    assert {c[0] for c in cases} == set(RESPONSES)
    assert {c[5] for c in cases} == {"cycle", "cycle-sor", "newton"}


def test_the_preset_is_as_good_from_xyz_as_from_linear_srgb():
    """One linear map apart, the two inputs give spectra as good (Ohta, colour-science's CMFs
    and D65 as data), and no fallback writes a vertex of the metamer set."""
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    d65 = colour.SDS_ILLUMINANTS["D65"]
    checker = surfaces("reflectance")
    truth = np.array([sd.values for sd in checker])
    xyz = np.array([_quiet(colour.sd_to_XYZ, sd, cmfs, d65) / 100 for sd in checker])
    rgb = colour.XYZ_to_RGB(xyz, "sRGB", apply_cctf_encoding=False)
    preset = dict(basis="least-slope:500", constraints="box:0,1")
    from_rgb = metamer.reconstruct(rgb, rgb_space="linear-srgb", mode="reflectance:d65", **preset)
    from_xyz = metamer.reconstruct(xyz, response=cmfs, illuminant=d65, mode="reflectance", **preset)
    rmse = {k: np.sqrt(((r.values - truth) ** 2).mean()) for k, r in
            (("rgb", from_rgb), ("xyz", from_xyz))}
    assert rmse["xyz"] <= 1.05 * rmse["rgb"], rmse
    for r in (from_rgb, from_xyz):
        assert np.all(r.converged)
        at_bounds = ((r.values <= 1e-9) | (r.values >= 1 - 1e-9)).sum(axis=1)
        assert np.all(at_bounds * 2 <= r.values.shape[1]), at_bounds
