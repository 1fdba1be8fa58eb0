"""The GIL is released while the libraries compute, and a map checks for Ctrl-C between chunks.

Both tests count instead of timing: the interpreter's switch interval is set far beyond the
test's length, so a thread waiting for the GIL gets it only where the holder gives it up (a
blocking call, or the native code releasing it), never because time passed. They call the
native function itself: the Python half's conversions around it (NumPy) may release the GIL
too, which would let the tests pass for a native map that held it.
"""

import _thread
import contextlib
import signal
import sys
import threading
import time

import numpy as np
import pytest

from compactor import _compactor


@contextlib.contextmanager
def gil_switches_only_when_released():
    previous = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        yield
    finally:
        sys.setswitchinterval(previous)


def test_other_python_threads_run_during_a_map():
    stop = threading.Event()
    ticks = [0]

    def tick():
        while not stop.is_set():
            ticks[0] += 1
            if ticks[0] % 100 == 0:
                # Gives the GIL back, so the map's thread can take it again when it returns.
                time.sleep(1e-4)

    with gil_switches_only_when_released():
        ticker = threading.Thread(target=tick)
        ticker.start()
        try:
            before = ticks[0]
            m = _compactor.classify_map(
                "frame3", [("m_a_kg", [0.0, 1000.0]), ("freq_hz", np.linspace(30.0, 40.0, 32))],
                threads=1)
            after = ticks[0]
        finally:
            stop.set()
            ticker.join()
    assert len(m["columns"]["cell"]) == 64
    # Had the map held the GIL from call to return, the ticker could not have run in between.
    assert after > before, (before, after)


def test_ctrl_c_stops_a_map_at_the_check_after_a_chunk():
    # A map of 3 chunks (256 cells each, crates/compactor-py/src/map.rs) of fast cells (frame 3,
    # 30 to 40 Hz, period 1). A Ctrl-C is pending throughout; the handler lets the check after
    # the first chunk pass and raises at the second, as Python's own handler raises at the first.
    # A map that checked only at its end would call the handler once and return normally.
    checks = [0]

    def handler(signum, frame):
        checks[0] += 1
        if checks[0] == 2:
            raise KeyboardInterrupt

    stop = threading.Event()
    go = threading.Event()

    def press_ctrl_c():
        # Runs once the map's thread gives up the GIL: inside the map, not before it.
        go.wait()
        while not stop.is_set():
            _thread.interrupt_main()
            time.sleep(1e-3)

    previous = signal.signal(signal.SIGINT, handler)
    try:
        with gil_switches_only_when_released():
            presser = threading.Thread(target=press_ctrl_c)
            presser.start()
            try:
                go.set()
                with pytest.raises(KeyboardInterrupt):
                    _compactor.classify_map(
                        "frame3",
                        [("m_a_kg", np.linspace(0.0, 2000.0, 24)),
                         ("freq_hz", np.linspace(30.0, 40.0, 32))],
                        threads=1)
            finally:
                stop.set()
                presser.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert checks[0] == 2, checks
