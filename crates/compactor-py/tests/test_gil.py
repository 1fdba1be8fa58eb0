"""The GIL is released while the libraries compute: a Python thread keeps running meanwhile."""

import _thread
import signal
import threading
import time

import numpy as np
import pytest

import compactor


def test_other_python_threads_run_during_a_map():
    done = threading.Event()
    result = {}

    def work():
        t = time.perf_counter()
        result["map"] = compactor.classify_map(
            "frame3", {"m_a_kg": [0.0, 1000.0], "freq_hz": np.linspace(30.0, 40.0, 32)},
            threads=1)
        result["seconds"] = time.perf_counter() - t
        done.set()

    worker = threading.Thread(target=work)
    ticks, last, longest = 0, time.perf_counter(), 0.0
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
        ticks += 1
    worker.join()
    assert len(result["map"].columns["cell"]) == 64
    # With the GIL held for the whole map this thread would stop for all of it; released, it
    # waits at most a few of the interpreter's switch intervals (5 ms) at a time.
    assert result["seconds"] > 0.05, result
    assert longest < 0.5 * result["seconds"], (longest, result["seconds"])
    assert ticks > 1000


def test_ctrl_c_stops_a_map_before_its_end():
    # Cells of one kind (frame 3, 30 to 40 Hz: period 1, fast): time 32 of them on one thread.
    freqs = np.linspace(30.0, 40.0, 32)
    t = time.perf_counter()
    compactor.classify_map("frame3", {"freq_hz": freqs}, threads=1)
    per_cell = (time.perf_counter() - t) / 32
    # A map of 32 x 256 = 8192 such cells, interrupted (as by Ctrl-C) 50 ms after it starts:
    # it stops at the end of its first 256-cell chunk, not after all 8192 (which would take
    # 8192 * per_cell; the bound leaves room for the machine's load to change meanwhile).
    fired = []

    def ctrl_c():
        fired.append(time.perf_counter())
        _thread.interrupt_main()

    # Python turns SIGINT into KeyboardInterrupt only when its parent did not ignore SIGINT (a
    # job started in the background of a shell without job control, as CI may be, has it
    # ignored): the test installs Python's handler itself.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(0.05, ctrl_c)
        t = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            compactor.classify_map("frame3", {"m_a_kg": np.linspace(0.0, 2000.0, 256),
                                              "freq_hz": freqs}, threads=1)
        elapsed = time.perf_counter() - t
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert fired and fired[0] - t < elapsed, (fired, t, elapsed)
    assert elapsed < 0.5 * 8192 * per_cell, (elapsed, per_cell)
