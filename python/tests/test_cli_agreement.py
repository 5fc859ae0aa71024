"""The package gives the same spectra as the command line for the same settings: both call the
core's `reconstruct`, so everything must agree to 1e-12 (in practice bit for bit)."""

from __future__ import annotations

import numpy as np
import pytest

import metamer

# Settings as (Python keywords, the same as CLI flags).
CASES = [
    ({}, []),
    (
        {"mode": "reflectance:d65", "constraints": ("box:0,1",)},
        ["--mode", "reflectance:d65", "--constraint", "box:0,1"],
    ),
    ({"solver": "newton"}, ["--solver", "newton"]),
    ({"solver": "cycle-sor", "rel_eps": 1e-9}, ["--solver", "cycle-sor", "--rel-eps", "1e-9"]),
    (
        {"basis": "least-slope:40", "constraints": ("box:0,1",), "mode": "reflectance:d65"},
        ["--basis", "least-slope:40", "--constraint", "box:0,1", "--mode", "reflectance:d65"],
    ),
    (
        {"response": "lms", "constraints": ("nonneg", "smooth:10"), "max_steps": 3000},
        ["--response", "lms", "--constraint", "nonneg", "--constraint", "smooth:10",
         "--max-steps", "3000"],
    ),
    (
        {"rgb_space": "srgb", "mode": "reflectance:f11", "constraints": "box:0,1"},
        ["--rgb-space", "srgb", "--mode", "reflectance:f11", "--constraint", "box:0,1"],
    ),
    ({"wavelengths": (400, 700, 10)}, ["--grid", "400,700,10"]),
]

# Colours for every case: ordinary ones, black, a saturated one and one outside the sRGB cube
# (unreachable under a [0, 1] box: the infeasible path must agree too).
COLOURS = np.array(
    [[0.2, 0.4, 0.1], [0.0, 0.0, 0.0], [0.9, 0.05, 0.02], [0.5, 0.5, 0.5], [0.31, 0.2, 0.77]]
)


def _csv(tmp_path, rows):
    path = tmp_path / "colours.csv"
    path.write_text("\n".join(",".join(repr(float(v)) for v in row) for row in rows) + "\n")
    return path


@pytest.mark.parametrize("keywords, flags", CASES)
def test_same_spectra_status_and_steps_as_the_cli(cli, tmp_path, keywords, flags):
    records = cli("reconstruct", "--rgb-file", str(_csv(tmp_path, COLOURS)), *flags)
    r = metamer.reconstruct(COLOURS, **keywords)
    assert len(records) == len(COLOURS)
    for i, record in enumerate(records):
        np.testing.assert_allclose(r.values[i], record["values"], rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(r.achieved[i], record["achieved"], rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(r.target[i], record["target"], rtol=1e-12, atol=1e-300)
        assert r.status[i] == record["status"]
        assert r.spectrum_from[i] == record["spectrum_from"]
        assert r.steps[i] == record["steps"]
        np.testing.assert_allclose(r.residual[i], record["residual"], rtol=1e-12, atol=1e-300)
        np.testing.assert_array_equal(r.wavelengths, record["wavelengths_nm"])
        np.testing.assert_allclose(r.de2000[i], record["de2000"], rtol=1e-12, atol=1e-300)
        assert bool(r.reachability_decided[i]) == (record["distance_to_reachable"] is not None)
        if record["distance_to_reachable"] is not None:
            for name in ("nearest_reachable", "distance_to_reachable", "distance_lower_bound"):
                np.testing.assert_allclose(
                    getattr(r, name)[i], record[name], rtol=1e-12, atol=1e-300
                )
    # The settings are recorded as the CLI records them.
    cli_settings = dict(records[0]["settings"])
    assert r.settings.pop("curves_given_as_data") == []
    assert r.settings == cli_settings


def test_an_unreachable_colour_reads_infeasible_with_its_distance_as_in_the_cli(cli, tmp_path):
    flags = ["--mode", "reflectance:d65", "--constraint", "box:0,1"]
    colours = np.array([[1.6, 0.1, 0.1], [0.2, 0.2, 0.2]])
    records = cli("reconstruct", "--rgb-file", str(_csv(tmp_path, colours)), *flags)
    r = metamer.reconstruct(colours, mode="reflectance:d65", constraints="box:0,1")
    assert r.status.tolist() == [rec["status"] for rec in records] == ["infeasible", "converged"]
    assert r.reachability_decided.tolist() == [True, False]
    assert r.distance_lower_bound[0] > 1e-6 * np.linalg.norm(colours[0])
    np.testing.assert_allclose(r.distance_to_reachable[0], records[0]["distance_to_reachable"],
                               rtol=1e-12)
    np.testing.assert_allclose(r.nearest_reachable[0], records[0]["nearest_reachable"], rtol=1e-12)
    assert np.isnan(r.nearest_reachable[1]).all() and records[1]["distance_to_reachable"] is None


def test_curves_given_as_data_solve_as_the_same_curves_by_name(cli, tmp_path):
    """The response as arrays, and as the CSV file the CLI reads, give the same spectra."""
    lms = metamer.builtin("response", "lms")
    path = tmp_path / "lms.csv"
    header = "wavelength_nm," + ",".join(lms.labels)
    rows = [",".join(repr(float(v)) for v in [w, *vals]) for w, vals in zip(lms.wavelengths, lms.values)]
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    colours = COLOURS[[0, 3]]
    records = cli("reconstruct", "--rgb-file", str(_csv(tmp_path, colours)), "--response", str(path))
    as_data = metamer.reconstruct(colours, response=lms)
    as_pair = metamer.reconstruct(colours, response=(lms.wavelengths, lms.values))
    for i, record in enumerate(records):
        np.testing.assert_allclose(as_data.values[i], record["values"], rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(as_pair.values[i], record["values"], rtol=1e-12, atol=1e-300)
    assert as_data.settings["response"] == lms.name
    assert as_data.settings["curves_given_as_data"] == ["response"]


@pytest.mark.parametrize("name", ["paper", "smits1999", "burns2020-llss", "mallett2019"])
def test_reference_methods_agree_with_the_cli(cli, tmp_path, name):
    colours = COLOURS[[0, 2, 3]]
    records = cli("reconstruct", "--method", name, "--rgb-file", str(_csv(tmp_path, colours)))
    r = metamer.method(name, colours)
    for i, record in enumerate(records):
        np.testing.assert_allclose(r.values[i], record["values"], rtol=1e-12, atol=1e-300)
        assert bool(r.converged[i]) == record["converged"]
        assert int(r.iterations[i]) == record["iterations"]
    assert r.method == records[0]["method"]


def test_the_envelope_agrees_with_the_cli(cli):
    flags = ["--mode", "reflectance:d65", "--constraint", "box:0,1"]
    (record,) = cli("envelope", "--rgb", "0.4,0.3,0.2", *flags)
    e = metamer.envelope([0.4, 0.3, 0.2], mode="reflectance:d65", constraints="box:0,1")
    assert e.status == record["status"]
    np.testing.assert_allclose(e.lower, record["lower"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(e.upper, record["upper"], rtol=1e-12, atol=1e-15)
    assert e.samples_at_constraint_limits == record["samples_at_constraint_limits"]
    # The spectra at the bounds are metamers of the colour, each attaining its bound.
    assert e.lowest.shape == e.highest.shape == (81, 81)
    i = 40
    for spectra, bounds in ((e.lowest, e.lower), (e.highest, e.upper)):
        np.testing.assert_allclose(spectra[i, i], bounds[i], atol=1e-7)
        assert spectra.min() >= -1e-9 and spectra.max() <= 1 + 1e-9
    colours = metamer.mismatch(e.highest[[10, 40, 70]], [("srgb", "reflectance:d65")])[0]
    target = metamer.mismatch(
        metamer.reconstruct([0.4, 0.3, 0.2], mode="reflectance:d65", constraints="box:0,1").values,
        [("srgb", "reflectance:d65")],
    )[0]
    np.testing.assert_allclose(colours.xyz, np.broadcast_to(target.xyz, (3, 3)), atol=1e-6)
    (infeasible,) = cli("envelope", "--rgb", "1.5,0.1,0.1", *flags)
    e = metamer.envelope([1.5, 0.1, 0.1], mode="reflectance:d65", constraints="box:0,1")
    assert e.status == infeasible["status"] == "infeasible"
    assert e.lower is None and e.upper is None and e.lowest is None
    assert e.reason == infeasible["reason"]
