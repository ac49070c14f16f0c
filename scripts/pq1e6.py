#!/usr/bin/env python3
"""A large results folder for the Parquet timings (docs/PERFORMANCE-PARQUET.md): the rows of a
finished run's cases.csv repeated with new case ids up to N rows, with that run's sweep.toml,
state.json (n_cases and end_case set to N) and summary.json, so `rotorsweep export DIR --to
parquet` accepts it. Usage: scripts/pq1e6.py SOURCE_DIR OUT_DIR [N=1000000]. The rows are not
a sweep's (the checksums file is left out): a timing input only."""
import json, os, shutil, sys

src, out = sys.argv[1], sys.argv[2]
n = int(sys.argv[3]) if len(sys.argv) > 3 else 1_000_000
os.makedirs(out, exist_ok=False)
lines = open(os.path.join(src, "cases.csv")).read().splitlines()
header, rows = lines[0], [l.split(",", 1)[1] for l in lines[1:]]
with open(os.path.join(out, "cases.csv"), "w") as f:
    f.write(header + "\n")
    for i in range(n):
        f.write(f"{i},{rows[i % len(rows)]}\n")
for name in ["sweep.toml", "summary.json"]:
    shutil.copy(os.path.join(src, name), os.path.join(out, name))
st = json.load(open(os.path.join(src, "state.json")))
st["n_cases"], st["end_case"] = n, n
json.dump(st, open(os.path.join(out, "state.json"), "w"), indent=2)
