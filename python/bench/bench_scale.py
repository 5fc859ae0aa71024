"""Python at the scale of real work: whole images, a million colours, one colour in a loop,
colour-science objects, Ctrl-C, and Dask with one and two workers.

    python python/bench/bench_scale.py --image ASTRONAUT.png      # after `pip install ./python`

``ASTRONAUT.png`` is scikit-image's ``skimage/data/astronaut.png`` (``pip download --no-deps
scikit-image`` and unzip the wheel); it is read with Pillow. Without ``--image`` the image
sections are skipped. Each section prints one line; the million-colour runs are each made in a
fresh interpreter, whose peak resident memory (``ru_maxrss``) is the figure. Times are wall
clock, the median of the repeats; this machine's cores are shared and noisy, so compare ratios
measured in one sitting. Sections the installed package does not offer (an older version) say
``n/a``.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
import warnings

import numpy as np

import metamer

PHOTO = dict(mode="reflectance:d65", constraints="box:0,1")


def median_time(f, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        f()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def image_sections(path: str) -> None:
    from PIL import Image  # noqa: PLC0415

    pixels = np.asarray(Image.open(path).convert("RGB"))
    floats = pixels / 255.0
    t = median_time(lambda: metamer.reconstruct(floats, rgb_space="srgb", **PHOTO), 3)
    r = metamer.reconstruct(floats, rgb_space="srgb", **PHOTO)
    s_time = median_time(lambda: metamer.slices(floats, (450, 550, 650)), 3)
    s = metamer.slices(floats, (450, 550, 650))
    at = [list(r.wavelengths).index(w) for w in (450, 550, 650)]
    diff = float(np.nanmax(np.abs(np.moveaxis(r.values[..., at], -1, 0) - s.planes)))
    distinct = getattr(r, "distinct", "n/a")
    print(f"astronaut {pixels.shape}: reconstruct {t:.2f} s ({distinct} distinct colours solved; "
          f"slices {s_time:.2f} s, {s.colours} colours); max |reconstruct − slices| {diff:.1e}")


def million(dtype: str, keep: str) -> None:
    """One run in this interpreter (called through a fresh one by `million_sections`)."""
    import resource  # noqa: PLC0415

    rgb = np.random.default_rng(0).uniform(0.02, 0.95, (1_000_000, 3))
    kwargs = {}
    if dtype == "float32":
        kwargs["dtype"] = np.float32
    if keep:
        kwargs["keep"] = tuple(keep.split(","))
    started = time.perf_counter()
    try:
        r = metamer.reconstruct(rgb, **kwargs)
    except TypeError:
        print(json.dumps({"n/a": True}))
        return
    seconds = time.perf_counter() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"s": seconds, "peak_mb": peak, "values_mb": r.values.nbytes / 1e6}))


def million_sections() -> None:
    for dtype, keep in (("float64", ""), ("float32", "values,status")):
        out = subprocess.run([sys.executable, __file__, "--million", dtype, "--keep", keep],
                             capture_output=True, text=True, check=True).stdout
        got = json.loads(out.strip().splitlines()[-1])
        what = f"1 000 000 colours, {dtype}" + (f", keep=({keep})" if keep else ", every column")
        if "n/a" in got:
            print(f"{what}: n/a")
        else:
            print(f"{what}: {got['s']:.2f} s, peak {got['peak_mb']:.0f} MB "
                  f"(spectra {got['values_mb']:.0f} MB)")


def small_calls() -> None:
    rgb = np.array([0.2, 0.4, 0.1])
    for _ in range(200):
        metamer.reconstruct(rgb)
    one = median_time(lambda: metamer.reconstruct(rgb), 3000)
    box = median_time(lambda: metamer.reconstruct(rgb, **PHOTO), 3000)
    batch = np.random.default_rng(1).uniform(0.05, 0.9, (24, 3))
    many = median_time(lambda: metamer.reconstruct(batch), 1000)
    print(f"one colour end to end: {one * 1e6:.0f} µs (emission, S ≥ 0), {box * 1e6:.0f} µs "
          f"(reflectance, box); 24 colours {many * 1e6:.0f} µs")


def colour_objects() -> None:
    try:
        import colour  # noqa: F401, PLC0415
    except ImportError:
        print("to_msds / to_sds: n/a (no colour-science)")
        return
    r = metamer.reconstruct(np.random.default_rng(2).uniform(0.02, 0.95, (10_000, 3)), **PHOTO)
    msds = median_time(r.to_msds, 3)
    sds = median_time(r.to_sds, 3)
    print(f"10 000 colours: to_msds() {msds:.3f} s, to_sds() {sds:.3f} s")


def ctrl_c() -> None:
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rgb = np.random.default_rng(4).uniform(0.02, 0.95, (3_000_000, 3))
    latencies = []
    for at in (0.05, 0.3, 1.0, 2.0):
        sent = {}

        def fire():
            sent["t"] = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)

        timer = threading.Timer(at, fire)
        timer.start()
        try:
            metamer.reconstruct(rgb)
            latencies.append(f"at {at} s: finished first")
        except KeyboardInterrupt:
            latencies.append(f"at {at} s: {time.perf_counter() - sent['t']:.3f} s")
        timer.join()
    print("Ctrl-C during 3 000 000 colours, KeyboardInterrupt after: " + "; ".join(latencies))


def dask_sections() -> None:
    """400 000 colours over a local cluster, each worker's solver pool held to its thread count
    (RAYON_NUM_THREADS; by default a worker's calls use every core of its machine, which is what
    one worker per machine wants), so that the cluster's own parallelism shows: one worker of one
    thread, two workers of one thread, one worker of two threads (the GIL is released, so a
    worker's threads solve side by side)."""
    try:
        import dask.array as da  # noqa: PLC0415
        import distributed  # noqa: PLC0415

        import metamer.dask  # noqa: PLC0415
    except ImportError:
        print("Dask: n/a")
        return
    rgb = np.random.default_rng(5).uniform(0.02, 0.95, (400_000, 3))
    kwargs = dict(keep=("status", "residual"), **PHOTO)
    memory = median_time(lambda: metamer.reconstruct(rgb, **kwargs), 3)
    line = [f"in memory (every core) {memory:.2f} s"]
    for workers, threads in ((1, 1), (2, 1), (1, 2)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=threads,
                                          processes=True, dashboard_address=None,
                                          env={"RAYON_NUM_THREADS": str(threads)}) as cluster:
                with distributed.Client(cluster) as client:
                    # (The array is sent to the workers once, before the timing.)
                    x = client.persist(da.from_array(rgb, chunks=(25_000, 3)))

                    def run():
                        r = metamer.dask.reconstruct(x, **kwargs)
                        return client.compute([r["status"], r["residual"]], sync=True)

                    run()
                    line.append(f"{workers} worker × {threads} thread {median_time(run, 3):.2f} s")
    print("Dask, 400 000 reflectances in 16 blocks: " + ", ".join(line))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--image", help="scikit-image's astronaut.png")
    parser.add_argument("--million", help=argparse.SUPPRESS)
    parser.add_argument("--keep", default="", help=argparse.SUPPRESS)
    parser.add_argument("--only", help="one section: image, million, small, colour, ctrl-c, dask")
    args = parser.parse_args()
    if args.million:
        million(args.million, args.keep)
        return
    print(f"metamer {metamer.__version__}, numpy {np.__version__}, {os.cpu_count()} cores")
    sections = {
        "image": (lambda: image_sections(args.image)) if args.image else None,
        "million": million_sections,
        "small": small_calls,
        "colour": colour_objects,
        "ctrl-c": ctrl_c,
        "dask": dask_sections,
    }
    for name, run in sections.items():
        if run is not None and (args.only is None or args.only == name):
            run()


if __name__ == "__main__":
    main()
