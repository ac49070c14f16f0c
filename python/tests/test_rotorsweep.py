"""The Python package against the command-line binary of the same checkout.

Builds nothing: the binary is ``target/release/rotorsweep`` (or ``$ROTORSWEEP_BIN``) and the
package is the installed wheel (scripts/python-test.sh builds both). Every comparison is cell
by cell and exact: the engine writes floats in their shortest round-trip form, so a value read
from ``cases.csv`` must equal the DataFrame's float bit for bit (NaN where undefined).
"""

import csv
import math
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rotorsweep

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("ROTORSWEEP_BIN", ROOT / "target" / "release" / "rotorsweep"))
SMOKE = ROOT / "sweeps" / "smoke.toml"



def cli(*args, check=True):
    """Runs the command-line binary; returns the completed process."""
    assert BIN.exists(), f"{BIN}: build it first (cargo build --release)"
    p = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def read_csv_text(path):
    """cases.csv as its header and rows of text cells (no pandas: the text itself)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def expected(text):
    """What a cases.csv cell means: a float ("NaN" and "-" are not-defined: NaN), else text."""
    if text in ("NaN", "-", ""):
        return math.nan
    try:
        return float(text)
    except ValueError:
        return text


def same_cell(got, text):
    """Whether a DataFrame cell holds what the CSV text says, exactly."""
    want = expected(text)
    if isinstance(got, (bool, np.bool_)):
        return text in (("true", "1") if got else ("false", "0"))
    if got is None or (isinstance(got, float) and math.isnan(got)):
        return isinstance(want, float) and math.isnan(want)
    if isinstance(got, (int, float, np.integer, np.floating)):
        if isinstance(want, str):
            return False
        return float(got) == want or (math.isnan(float(got)) and math.isnan(want))
    return str(got) == text


def compare_frame(df, csv_path):
    """Asserts that ``df`` equals ``csv_path`` cell by cell; returns the cells compared."""
    header, rows = read_csv_text(csv_path)
    assert list(df.columns) == header
    assert len(df) == len(rows)
    n = 0
    for i, row in enumerate(rows):
        for j, text in enumerate(row):
            got = df.iat[i, j]
            assert same_cell(got, text), f"row {i} column {header[j]}: {got!r} vs {text!r}"
            n += 1
    return n


@pytest.fixture(scope="module")
def smoke_cli(tmp_path_factory):
    """The smoke sweep run by the command line (CPU)."""
    out = tmp_path_factory.mktemp("cli") / "smoke"
    cli("sweep", SMOKE, "--backend", "cpu", "--out", out, "--quiet")
    return out


@pytest.fixture(scope="module")
def smoke_py(tmp_path_factory):
    """The smoke sweep run by rotorsweep.sweep (CPU), with its folder."""
    out = tmp_path_factory.mktemp("py") / "smoke"
    return rotorsweep.sweep(SMOKE, backend="cpu", out=out), out


def test_version_is_the_crate_version():
    text = (ROOT / "Cargo.toml").read_text()
    version = re.search(r'\[workspace\.package\]\s*version = "([^"]+)"', text).group(1)
    print("rotorsweep.__version__", rotorsweep.__version__, "crate", version)
    assert rotorsweep.__version__ == version


def test_sweep_equals_cli_csv_cell_by_cell(smoke_cli, smoke_py):
    df, _ = smoke_py
    n = compare_frame(df, smoke_cli / "cases.csv")
    print(f"smoke: {len(df)} rows x {len(df.columns)} columns, {n} cells equal to the CLI's")
    assert isinstance(df["outcome"].dtype, pd.CategoricalDtype)
    assert set(df["outcome"]) == {"touchdown", "unsettled", "stable"}
    assert df["p_a_per_m"].dtype == np.float64


def test_sweep_folder_is_the_cli_folder(smoke_cli, smoke_py):
    _, out = smoke_py
    assert (out / "cases.csv").read_bytes() == (smoke_cli / "cases.csv").read_bytes()
    for name in ("summary.json", "sweep.toml", "cases.sum"):
        assert (out / name).exists(), name


def test_sweep_text_and_temp_folder(tmp_path, monkeypatch):
    """TOML text runs as the file does; without out= the temporary folder is removed."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    df = rotorsweep.sweep(SMOKE.read_text(), backend="cpu")
    assert len(df) == 6
    left = list(tmp_path.glob("rotorsweep-*"))
    print("temporary folders left:", left)
    assert left == []


def test_load_csv_folder(smoke_cli, smoke_py):
    df, _ = smoke_py
    loaded = rotorsweep.load(smoke_cli)
    pd.testing.assert_frame_equal(loaded, df)
    assert "units" in loaded.attrs


def test_parquet_equals_csv(tmp_path):
    import pyarrow.parquet as pq

    out = tmp_path / "pq"
    cli("sweep", SMOKE, "--backend", "cpu", "--out", out, "--quiet", "--format", "csv,parquet")
    table = pq.read_table(out / "cases.parquet")
    n = compare_frame(table.to_pandas(), out / "cases.csv")
    print(f"cases.parquet: {table.num_rows} rows, {n} cells equal to cases.csv")
    # load() reads cases.parquet when there is one: the same frame as from cases.csv
    compare_frame(rotorsweep.load(out), out / "cases.csv")
    # the Parquet file carries the units and the sweep's fingerprint
    meta = table.schema.metadata
    assert b"rotorsweep.fingerprint" in meta or any(b"fingerprint" in k for k in meta), meta.keys()
    assert table.schema.field("outcome").type.__class__.__name__ == "DictionaryType"


def test_sweep_format_parquet_writes_cases_parquet(tmp_path):
    out = tmp_path / "pyq"
    df = rotorsweep.sweep(SMOKE, backend="cpu", out=out, format="csv,parquet")
    assert (out / "cases.parquet").is_file()
    n = compare_frame(df, out / "cases.csv")
    print(f"sweep(format='csv,parquet'): {n} cells equal to cases.csv")
    with pytest.raises(rotorsweep.InputError) as e:
        rotorsweep.sweep(SMOKE, backend="cpu", out=tmp_path / "bad", format="xlsx")
    print("format='xlsx':", e.value)
    assert "xlsx" in str(e.value) and "csv,parquet" in str(e.value)
    assert not (tmp_path / "bad").exists()


def test_load_csv_folder_uses_the_engine_reader(smoke_cli):
    # the engine's typed Arrow reader (no pandas.read_csv): units and the fingerprint
    df = rotorsweep.load(smoke_cli)
    print("attrs:", sorted(df.attrs))
    assert df.attrs["units"]["p_a_per_m"] == "A/m"
    assert "rotorsweep.fingerprint" in df.attrs
    assert str(df["outcome"].dtype) == "category"


def cli_error(*args):
    p = cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    return p.stderr.strip().removeprefix("error: ")


def test_bad_parameter_raises_with_the_cli_message():
    want = cli_error("simulate", "--tau-d", "-1")
    with pytest.raises(rotorsweep.ParameterError) as e:
        rotorsweep.simulate(tau_d_s=-1)
    print("CLI:", want)
    print("Python:", e.value)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == want.replace(" (--tau-d)", "")


def test_unknown_parameter_and_ignored_input():
    with pytest.raises(rotorsweep.ParameterError, match='unknown parameter "tau_d"'):
        rotorsweep.simulate(tau_d=1e-4)
    want = cli_error("simulate", "--scenario", "unbalance", "--force", "5")
    with pytest.raises(rotorsweep.RotorsweepError) as e:
        rotorsweep.simulate(scenario="unbalance", force_n=5)
    print("CLI:", want, "| Python:", e.value)
    assert str(e.value).split(": ", 1)[-1] == want.split(": ", 1)[-1]


def test_bad_sweep_file_and_backend(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMOKE.read_text().replace("force_n", "forse_n"))
    want = cli_error("sweep", bad, "--out", tmp_path / "o1")
    with pytest.raises(rotorsweep.SweepFileError) as e:
        rotorsweep.sweep(bad, out=tmp_path / "o2")
    print("CLI:", want, "| Python:", e.value)
    assert str(e.value) == want
    assert not (tmp_path / "o2").exists()
    want = cli_error("sweep", SMOKE, "--backend", "tpu", "--out", tmp_path / "o3")
    with pytest.raises(rotorsweep.InputError) as e:
        rotorsweep.sweep(SMOKE, backend="tpu", out=tmp_path / "o4")
    assert str(e.value) == want


def parse_lines(text):
    return dict(line.split("=", 1) for line in text.splitlines() if "=" in line)


def test_simulate_equals_cli(tmp_path):
    trace = tmp_path / "trace.csv"
    p = cli("simulate", "--p", "8000", "--t-end", "0.05", "--out", trace, "--every", "7")
    want = parse_lines(p.stdout)
    sim = rotorsweep.simulate(p_a_per_m=8000.0, t_end_s=0.05, every=7)
    assert sim.outcome == want["outcome"]
    for k, v in sim.metrics.items():
        assert same_cell(v, want[k]), (k, v, want[k])
    header, rows = read_csv_text(trace)
    assert list(sim.trace) == header
    for j, name in enumerate(header):
        col = np.array([float(r[j]) for r in rows])
        assert np.array_equal(sim.trace[name], col, equal_nan=True), name
    print(f"simulate: outcome {sim.outcome}, {len(sim.metrics)} metrics, trace {len(rows)} x {len(header)} equal")


def test_linear_equals_cli():
    want = parse_lines(cli("linear", "--p", "9000", "--speed-range", "0:20000:5").stdout)
    got = rotorsweep.linear(p_a_per_m=9000, speed_range=(0, 20000, 5))
    assert set(got) == set(want)
    for k in want:
        if k != "wall_s":
            assert same_cell(got[k], want[k]) or got[k] == want[k], (k, got[k], want[k])
    print("linear:", {k: got[k] for k in ("sensitivity_peak_db", "iso_zone", "worst_at_rpm")})
    with pytest.raises(rotorsweep.InputError, match="does nothing in `linear`"):
        rotorsweep.linear(force_n=5)


def test_campbell_equals_cli(tmp_path):
    cli("campbell", "--rpm-range", "0:30000:1000", "--out", tmp_path / "c")
    got = rotorsweep.campbell(rpm_range="0:30000:1000", out=tmp_path / "p")
    for name, key in [("campbell.csv", "modes"), ("critical_speeds.csv", "critical_speeds")]:
        assert (tmp_path / "p" / name).read_bytes() == (tmp_path / "c" / name).read_bytes()
        pd.testing.assert_frame_equal(got[key], pd.read_csv(tmp_path / "c" / name))
    print("campbell: critical speeds", list(got["critical_speeds"].iloc[:, 0]))


def test_parameters_are_the_table(smoke_cli):
    """parameters() lists the table: its names are cases.csv's parameter columns, in order."""
    table = rotorsweep.parameters()
    header, _ = read_csv_text(smoke_cli / "cases.csv")
    names = list(table["name"])
    print(f"{len(names)} parameters, e.g. {names[:4]}")
    assert [h for h in header if h in set(names)] == names
    assert (table["flag"].str.startswith("--")).all()


def test_ctrl_c_interrupts_a_sweep(tmp_path):
    """SIGINT to a Python process mid-sweep: KeyboardInterrupt (Interrupted) promptly, the
    finished rows on disk."""
    text = SMOKE.read_text().replace("t_end_s = 0.1", "t_end_s = 0.3")
    text = text.replace("values = [20.0, 200.0]", "values = [20.0, 50.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0]")
    (tmp_path / "long.toml").write_text(text.replace("[4000.0, 12039.0, 24000.0]", str([float(8000 + 500 * k) for k in range(40)])))
    script = textwrap.dedent(
        f"""
        import sys, time, rotorsweep
        print("start", flush=True)
        t = time.monotonic()
        try:
            rotorsweep.sweep({str(tmp_path / "long.toml")!r}, backend="cpu", out={str(tmp_path / "out")!r}, threads=1, chunk=4)
        except KeyboardInterrupt as e:
            print("interrupted", type(e).__name__, time.monotonic(), e, flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(2.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    print(out)
    assert p.returncode == 3, out
    fields = out.split()
    assert fields[:2] == ["interrupted", "Interrupted"], out
    delay = float(fields[2]) - sent
    print(f"KeyboardInterrupt {delay:.3f} s after SIGINT")
    assert delay < 2.0
    _, rows = read_csv_text(tmp_path / "out" / "cases.csv")
    assert 0 < len(rows) < 320
    assert "rows are on disk" in out
