"""Our SSP master (``fopid simulate --ssp FILE --coupling jacobi``, the library's
``ssp::simulate_ssp``) against libcosim on the same SSP 1.0 archive.

The archive is the interop loop (``tests/interop/SystemStructure.ssd``: a FOPID controller
closed with a second instance configured as an exact integrator, both direct feedthrough, so
a Gauss–Seidel master has no order for them and Jacobi is the only coupling). libcosim's
fixed-step algorithm and our Jacobi coupling are the same schedule (initialisation: one round
of set/get/transfer per component; each step: set, step all, get, transfer), so both
instances' u must agree at every one of the 3000 communication points, bit for bit. Our run is
made by ``tests/tests/python_suite.rs`` into ``$FOPID_SSP_RUNS/FopidLoop-jacobi``.
"""

from __future__ import annotations

import csv
import json

import numpy as np
from libcosimpy.CosimExecution import CosimExecution

from test_interop_libcosim import STEPS, make_ssp, run_libcosim


def test_our_jacobi_master_is_libcosim_bit_for_bit(fmu_path, tmp_path, ssp_runs, u_vr) -> None:
    execution = CosimExecution.from_ssp_file(str(make_ssp(fmu_path, tmp_path)))
    libcosim = run_libcosim(execution, STEPS, u_vr)
    run = ssp_runs / "FopidLoop-jacobi"
    with (run / "signals.csv").open(newline="") as f:
        header, *rows = csv.reader(f)
    assert header == ["time", "controller.u", "plant.u"]
    ours = np.array(rows, dtype=float)
    # Our rows: t_n = n·1 ms for n = 0..3000 (the last point after the last step).
    assert ours.shape == (STEPS + 1, 3)
    np.testing.assert_array_equal(ours[:, 0], np.arange(STEPS + 1) * 0.001)
    diff = np.flatnonzero((ours[:STEPS, 1:] != libcosim).any(axis=1))
    assert diff.size == 0, f"from step {diff[0]}: ours {ours[diff[0], 1:]} vs libcosim {libcosim[diff[0]]}"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["coupling"] == "jacobi" and summary["steps"] == STEPS
    # The integrator plant settles near the setpoint 1 (integral action, as in libcosim's run).
    assert abs(summary["last"]["plant.u"] - 1.0) < 0.1
