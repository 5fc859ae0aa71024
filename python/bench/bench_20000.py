"""From Python: 20 000 colours through the paper's cycle, by Metamer and by numpy, side by side,
and colour-science's recovery methods on the same colours.

    python python/bench/bench_20000.py            # after `pip install ./python`

What is timed (wall clock, the median of the repeats; this machine's cores are shared and noisy,
so compare the ratios, not the absolute figures):

* ``metamer.reconstruct`` — the paper's cycle (Base = the linear-sRGB response curves, S ≥ 0,
  relative ε 1e-6, emission), all colours, every core;
* the same method as a numpy loop: per colour, per step k = (t_c − C_c(S)) / ∫Base_c·c_c,
  S ← max(S + k·Base_c, 0), the residual checked after each sweep — what one writes in a notebook;
* the same method vectorised over colours in numpy: every unconverged colour steps in lockstep;
* ``colour.recovery`` (``colour.XYZ_to_sd``) on the same colours as reflectances under D65:
  a different problem (reflectance, not light), timed on a subset and quoted per colour.

The numpy loops use the curves Metamer loads (``metamer.builtin``), on its grid and with its
integration rule Σ S·c·Δλ, so their spectra are Metamer's to rounding; the script checks that.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
import warnings

import numpy as np

import metamer

GRID = np.arange(380.0, 781.0, 5.0)
STEP_NM = 5.0


def curves():
    srgb = metamer.builtin("response", "srgb")
    return np.stack([np.interp(GRID, srgb.wavelengths, srgb.values[:, c]) for c in range(3)])


def numpy_cycle_one(t, a, rel_eps=1e-6, max_steps=100_000):
    """The paper's cycle for one colour, with numpy vectors: S ≥ 0, Base = the response."""
    s = np.zeros(a.shape[1])
    diag = (a * a).sum(axis=1) * STEP_NM
    threshold = rel_eps * np.linalg.norm(t)
    for step in range(max_steps):
        c = step % 3
        k = (t[c] - (s * a[c]).sum() * STEP_NM) / diag[c]
        s = np.maximum(s + k * a[c], 0.0)
        if c == 2 and np.linalg.norm(t - a @ s * STEP_NM) <= threshold:
            break
    return s


def numpy_cycle_all(targets, a, rel_eps=1e-6, max_sweeps=33_334):
    """The same cycle for every colour at once: unconverged colours step in lockstep."""
    n = len(targets)
    s = np.zeros((n, a.shape[1]))
    diag = (a * a).sum(axis=1) * STEP_NM
    threshold = rel_eps * np.linalg.norm(targets, axis=1)
    active = np.arange(n)
    for _ in range(max_sweeps):
        if active.size == 0:
            break
        sa, ta = s[active], targets[active]
        for c in range(3):
            k = (ta[:, c] - sa @ a[c] * STEP_NM) / diag[c]
            sa = np.maximum(sa + k[:, None] * a[c], 0.0)
        s[active] = sa
        done = np.linalg.norm(ta - sa @ a.T * STEP_NM, axis=1) <= threshold[active]
        active = active[~done]
    return s


def timed(function, repeats):
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--colours", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--subset", type=int, default=200, help="colours for colour.recovery")
    args = parser.parse_args()

    rgb = np.random.default_rng(20_000).uniform(0.02, 0.95, size=(args.colours, 3))
    a = curves()
    print(f"# {args.colours} seeded colours, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, numpy {np.__version__}, metamer {metamer.__version__}")

    t_metamer, r = timed(lambda: metamer.reconstruct(rgb), args.repeats)
    assert np.all(r.converged), "every colour converges under S ≥ 0 in emission"
    t_loop, s_loop = timed(lambda: np.array([numpy_cycle_one(t, a) for t in r.target]), 1)
    t_vector, s_vector = timed(lambda: numpy_cycle_all(r.target, a), max(1, args.repeats // 2))
    for name, s in (("numpy loop", s_loop), ("numpy vectorised", s_vector)):
        gap = np.abs(s - r.values).max() / np.abs(r.values).max()
        print(f"# {name}: largest difference from Metamer's spectra {gap:.1e} of the peak")

    t_box, box = timed(
        lambda: metamer.reconstruct(rgb, mode="reflectance:d65", constraints="box:0,1"),
        args.repeats,
    )
    rows = [
        ("metamer.reconstruct, paper's cycle, S ≥ 0 (all cores)", t_metamer, args.colours),
        ("numpy loop of the same method (per colour)", t_loop, args.colours),
        ("numpy, the same method vectorised over colours", t_vector, args.colours),
        ("metamer.reconstruct, reflectance under D65, [0, 1]", t_box, args.colours),
    ]
    try:
        import colour
    except ImportError:
        colour = None
        print("# colour-science not installed: its rows are left out")
    if colour is not None:
        xyz = colour.RGB_to_XYZ(rgb[: args.subset], colour.RGB_COLOURSPACES["sRGB"],
                                apply_cctf_decoding=False)
        for method, subset in (("Mallett 2019", args.subset), ("Smits 1999", args.subset),
                               ("Otsu 2018", args.subset), ("Jakob 2019", max(1, args.subset // 10)),
                               ("Meng 2015", max(1, args.subset // 20))):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                kwargs = {"colourspace": colour.RGB_COLOURSPACES["sRGB"]} if method in (
                    "Mallett 2019", "Smits 1999") else {}
                try:
                    seconds, _ = timed(
                        lambda: [colour.XYZ_to_sd(x, method=method, **kwargs)
                                 for x in xyz[:subset]], 1
                    )
                except ImportError as e:  # Jakob 2019 and Meng 2015 need scipy
                    print(f"# colour.XYZ_to_sd({method!r}) left out: {e}")
                    continue
            rows.append((f"colour.XYZ_to_sd, {method} ({subset} colours, scaled)",
                         seconds * args.colours / subset, subset))

    print()
    print(f"| what ({args.colours} colours) | seconds | µs per colour | × Metamer |")
    print("|---|---:|---:|---:|")
    for name, seconds, _ in rows:
        print(f"| {name} | {seconds:.3g} | {seconds / args.colours * 1e6:.3g} | "
              f"{seconds / t_metamer:.3g} |")
    print()
    print(f"metamer / numpy loop: 1/{t_loop / t_metamer:.0f}; "
          f"metamer / vectorised numpy: 1/{t_vector / t_metamer:.0f}")


if __name__ == "__main__":
    main()
