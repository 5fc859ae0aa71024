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


def _ctrl_c_lands_between_rows(call, rgb, part: int) -> None:
    """Ctrl-C 0.2 s into ``call(rgb)`` raises KeyboardInterrupt well before the whole batch
    (about len(rgb) / part times ``call(rgb[:part])``) could have ended."""
    import os
    import signal

    started = time.perf_counter()
    call(rgb[:part])
    share = time.perf_counter() - started
    whole = len(rgb) / part
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    try:
        call(rgb)
    except KeyboardInterrupt:
        pass
    else:
        raise AssertionError("the batch ran to its end through Ctrl-C")
    cancelled = time.perf_counter() - started
    timer.join()
    # The cancel lands between rows, well before half of the batch (the output's allocation
    # comes first, whatever happens).
    assert cancelled < 0.2 + 0.5 * whole * share, (cancelled, share)


def test_ctrl_c_stops_a_large_batch(ctrl_c):
    rgb = np.random.default_rng(4).uniform(0.02, 0.95, size=(1_000_000, 3))
    _ctrl_c_lands_between_rows(metamer.reconstruct, rgb, 50_000)


def test_ctrl_c_stops_a_large_method_batch(ctrl_c):
    rgb = np.random.default_rng(5).uniform(0.05, 0.9, size=(400_000, 3))
    _ctrl_c_lands_between_rows(lambda x: metamer.method("jakob2019", x), rgb, 20_000)
