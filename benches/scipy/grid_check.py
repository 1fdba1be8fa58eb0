#!/usr/bin/env python3
"""Is the two-cell SciPy cost representative of the map?  Times reference.py for N periods on every
other frequency of the 104-cell grid (52 cells, once each) and prints the unweighted mean ms/period and
the mean weighted by our map's periods_run.   usage: grid_check.py MAP.CSV [N=150]"""
import csv, os, sys, time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference import Model
rows = {(float(x['freq_hz']), float(x['m_a_kg'])): x for x in csv.DictReader(open(sys.argv[1]))}
N = int(sys.argv[2]) if len(sys.argv) > 2 else 150
u = n = s = p = 0.0
for ma in [0, 500, 1000, 2000]:
    for f in range(20, 71, 4):
        t0 = time.perf_counter(); Model(f, ma).run(N); ms = 1e3 * (time.perf_counter() - t0) / N
        pr = int(rows[(f, ma)]['periods_run'])
        u += ms; n += 1; s += ms * pr; p += pr
        print(f, ma, rows[(f, ma)]['mode'], f"{ms:.2f} ms/p", pr, flush=True)
print(f"cells {n:.0f}: unweighted {u / n:.3f} ms/period, weighted by periods_run {s / p:.3f} ms/period")
