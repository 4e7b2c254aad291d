"""The peak-memory machinery of ``python -m benchmarks`` (benchmarks/_harness.py): an allocation
of known size must read at least that size, in this process and in a fresh one, and the table
must show it. No timings are asserted (speed targets live in benchmarks/)."""

import io
import math

import numpy as np
import pytest

from benchmarks import _harness as H

if H.reset_peak_memory() != H.reset_peak_memory():   # NaN: no writable /proc/self/clear_refs
    pytest.skip("peak memory needs Linux's /proc/self/clear_refs", allow_module_level=True)

MB = 1024 * 1024


def _touch(n_mb):
    a = np.ones(n_mb * MB // 8)    # np.ones writes every page: resident, not just reserved
    return float(a[::4096].sum())


def test_peak_memory_of_a_known_allocation():
    peak = H.peak_memory_mb(lambda: _touch(160))
    assert 155 <= peak < 320
    assert H.peak_memory_mb(lambda: 1 + 1) < 20


def test_first_timed_call_counts_the_call_but_not_its_setup():
    big = lambda: np.ones(160 * MB // 8)   # noqa: E731
    t, peak = H.time_and_peak(lambda a: float(a[0]), repeat=3, setup=big)
    assert t >= 0 and peak < 60     # the setup's 160 MB are resident before the reset
    t, peak = H.time_and_peak(lambda: _touch(120), repeat=3)
    assert peak >= 115


def probe_touch(n_mb):
    """A _memprobe probe: returns the call to measure."""
    return lambda: _touch(n_mb)


def test_group_rows_carry_memory_and_the_table_shows_it():
    g = H.Group("known allocation")
    g.add("meshkit", lambda: _touch(100), repeat=2)
    g.add("fresh", lambda: _touch(1), repeat=2, memory=(__name__, "probe_touch", (80,)))
    mk, fresh = g.rows
    assert mk.memory_kind == "in-process" and mk.memory_mb >= 95
    assert fresh.memory_kind == "fresh" and fresh.memory_mb >= 75
    out = io.StringIO()
    H.print_groups([g], out=out)
    text = out.getvalue()
    assert "VmHWM" in text and "fresh process" in text
    rows = {x.split()[2]: x.split()[3:] for x in text.splitlines()
            if x.startswith("known allocation")}
    assert float(rows["meshkit"][1]) >= 95 and rows["meshkit"][2:] == []   # no "f": in-process
    assert float(rows["fresh"][1]) >= 75 and rows["fresh"][2] == "f"
