"""``trajectory.arrow`` (``fopid simulate --format arrow``) read by pyarrow, the Arrow project's
own implementation: a valid Arrow IPC file (Feather v2) whose columns hold the same numbers as
the ``trajectory.csv`` of the same run, bit for bit.

Input from the environment (set by ``tests/tests/python_suite.rs``; without it every test here
fails): ``FOPID_ARROW_RUNS``, a directory with ``trajectory.csv/trajectory.csv`` and
``trajectory.arrow/trajectory.arrow``, the built-in ``square_obstacles`` (the rapier world, 36
range rays, 200 s) simulated twice with every step recorded.

Truth: the CSV's decimals are shortest round-trip texts, so Python's ``float`` (correctly
rounded) gives back the exact doubles the master wrote; pyarrow must give the same doubles.
"""

from __future__ import annotations

import csv
import math
import pathlib

import numpy as np
import pyarrow as pa
import pyarrow.feather as feather
import pyarrow.ipc as ipc

from helpers import env_path


def runs() -> pathlib.Path:
    return env_path("FOPID_ARROW_RUNS", "the directory of the CSV and Arrow runs")


def csv_columns(path: pathlib.Path) -> dict[str, list[float]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[i]) for r in body] for i, name in enumerate(header)}


def first_differing_bits(got: np.ndarray, want: list[float]) -> int | None:
    """The first row whose two doubles differ in any bit (a NaN equals a NaN of any payload),
    or None."""
    want = np.array(want, dtype=np.float64)
    same = (got.view(np.uint64) == want.view(np.uint64)) | (np.isnan(got) & np.isnan(want))
    bad = np.flatnonzero(~same)
    return int(bad[0]) if bad.size else None


def test_pyarrow_reads_the_same_numbers_as_the_csv():
    d = runs()
    expected = csv_columns(d / "trajectory.csv" / "trajectory.csv")
    with pa.memory_map(str(d / "trajectory.arrow" / "trajectory.arrow")) as source:
        reader = ipc.open_file(source)
        table = reader.read_all()
        batches = reader.num_record_batches
    assert table.column_names == list(expected), "same columns in the same order"
    assert table.num_rows == len(expected["time"]) == 200_001
    assert batches == math.ceil(200_001 / 8192), "record batches of 8192 rows"
    for field in table.schema:
        want = pa.bool_() if field.name == "avoiding" else pa.float64()
        assert field.type == want, field
        assert not field.nullable, field
    for name, values in expected.items():
        got = table.column(name).to_numpy()
        if name == "avoiding":
            got = got.astype(np.float64)
        row = first_differing_bits(got, values)
        assert row is None, f"{name}: row {row}: arrow {got[row]!r}, csv {values[row]!r}"
    assert sum(expected["avoiding"]) > 0, "the run steered around obstacles (a real check)"


def test_the_file_is_feather_v2():
    # Feather v2 is the Arrow IPC file format: pandas' read_feather goes through this call.
    table = feather.read_table(str(runs() / "trajectory.arrow" / "trajectory.arrow"))
    assert table.num_rows == 200_001
