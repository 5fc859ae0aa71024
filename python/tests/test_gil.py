"""The solve releases the GIL: another Python thread keeps running during a large batch."""

from __future__ import annotations

import threading
import time

import numpy as np

import metamer


def test_a_thread_keeps_running_during_a_large_batch():
    rgb = np.random.default_rng(3).uniform(0.02, 0.95, size=(300_000, 3))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    time.sleep(0.05)
    started = time.perf_counter()
    r = metamer.reconstruct(rgb)
    finished = time.perf_counter()
    stop.set()
    worker.join()
    assert r.values.shape == (300_000, 81)
    during = [t for t in ticks if started < t < finished]
    # A thread that sleeps 1 ms between ticks ticks hundreds of times a second; holding the GIL
    # through the solve would stop it for the whole call (seconds).
    assert finished - started > 0.05, "the batch must outlast several ticks to show anything"
    assert len(during) >= 10, (len(during), finished - started)
    assert max(np.diff([started, *during, finished])) < 0.5 * (finished - started)
