"""Side-by-side timing of the Python package against the command line (docs/PERFORMANCE-PYTHON.md).

1. `rotorsweep.sweep` of sweeps/bench_step_256.toml (256 cases, CPU path) against
   `rotorsweep sweep` of the same file, alternating, N rounds; the Python figure includes
   reading the results into a DataFrame (the CLI's does not read them back).
2. Reading a cases table of many rows with pandas: `pandas.read_parquet` of cases.parquet
   against `pandas.read_csv` of cases.csv (the files given, e.g. under /tmp/pq1e6/).

Usage: python scripts/python-bench.py BIN [--rounds N] [--threads T] [--table DIR]
"""

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import rotorsweep

ROOT = Path(__file__).resolve().parents[1]


def timed(f):
    t = time.perf_counter()
    r = f()
    return time.perf_counter() - t, r


def sweeps(bin_path, rounds, threads):
    sweep_file = ROOT / "sweeps" / "bench_step_256.toml"
    work = Path(tempfile.mkdtemp(prefix="rotorsweep-bench-"))
    cli_s, py_s = [], []
    try:
        for k in range(rounds):
            for side in ("cli", "py") if k % 2 == 0 else ("py", "cli"):
                out = work / f"{side}{k}"
                if side == "cli":
                    cmd = [str(bin_path), "sweep", str(sweep_file), "--backend", "cpu",
                           "--threads", str(threads), "--out", str(out), "--quiet"]
                    dt, _ = timed(lambda: subprocess.run(cmd, check=True))
                    cli_s.append(dt)
                else:
                    dt, df = timed(lambda: rotorsweep.sweep(sweep_file, backend="cpu",
                                                            out=out, threads=threads))
                    assert len(df) == 256
                    py_s.append(dt)
                print(f"round {k} {side}: {dt:.3f} s", flush=True)
        same = (work / "cli0" / "cases.csv").read_bytes() == (work / "py0" / "cases.csv").read_bytes()
        print(f"cases.csv identical: {same}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for name, v in (("command line", cli_s), ("rotorsweep.sweep", py_s)):
        v = sorted(v)
        print(f"{name}: min {v[0]:.3f} s, median {v[len(v) // 2]:.3f} s, all {[round(x, 3) for x in v]}")


def tables(folder, rounds):
    import pandas as pd
    import pyarrow.parquet  # noqa: F401 -- imported before the clock: the first read times no import

    csv, pq = Path(folder) / "cases.csv", Path(folder) / "cases.parquet"
    print(f"{csv}: {csv.stat().st_size / 1e6:.1f} MB; {pq}: {pq.stat().st_size / 1e6:.1f} MB")
    res = {"read_csv": [], "read_parquet": []}
    for k in range(rounds):
        for side in ("read_csv", "read_parquet") if k % 2 == 0 else ("read_parquet", "read_csv"):
            f = (lambda: pd.read_csv(csv)) if side == "read_csv" else (lambda: pd.read_parquet(pq))
            dt, df = timed(f)
            res[side].append(dt)
            print(f"round {k} {side}: {dt:.3f} s, {df.shape}", flush=True)
            del df
    a, b = min(res["read_csv"]), min(res["read_parquet"])
    print(f"pandas.read_csv min {a:.3f} s, pandas.read_parquet min {b:.3f} s: {a / b:.1f}x")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--table", help="a folder with cases.csv and cases.parquet")
    ap.add_argument("--skip-sweep", action="store_true")
    a = ap.parse_args()
    print(f"rotorsweep {rotorsweep.__version__}, {os.cpu_count()} CPUs")
    if not a.skip_sweep:
        sweeps(a.bin, a.rounds, a.threads)
    if a.table:
        tables(a.table, a.rounds)


if __name__ == "__main__":
    main()
