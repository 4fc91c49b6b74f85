"""fmpy simulates the FMU with an input and its ``u`` equals an independent numpy
computation of the same discrete GL law (reference.py, written from the formulas) within 1e-9
relative to max|u|.

Input: a setpoint step (0 → 1 at t = 0.05 s) and a sine measurement 0.3·sin(2π·3 t), given as a
step-wise (zero-order-hold) table: each sample's value appears at t_k and again, duplicated, at
t_{k+1}, followed by the next sample's value, so fmpy sees an event at every t_k and applies
exactly the sample value whatever its interpolation does between points.

Alignment of what fmpy 0.3.32 records (fmpy/simulation.py, simulateCS, FMI 2.0 branch), with
output_interval = Ts (one controller sample per communication step):
  * row 0 (t_0): recorded after exitInitializationMode, with the inputs applied at t_0 →
    u for sample 0 with e(0): u_rec(0) = A[0,0] e(0);
  * row k ≥ 1 (t_k): the loop applies the inputs of t_{k−1}, calls doStep(t_{k−1}, Ts) (which
    commits sample k−1) and records right after doStep, before the inputs of t_k are applied.
    The FMU is then at sample k (direct feedthrough, u computed on demand) with the inputs still
    holding e(k−1): u_rec(k) = Σ_{i<k} A[k,i] e(i) + A[k,k] e(k−1).
  So the recorded u at t_k is the sample at t_k, evaluated with the held input of t_{k−1}.
A second run through FMU2Slave sets the inputs at t_k before reading u (what a master does) and
must give u(k) = Σ_{i≤k} A[k,i] e(i) exactly as defined.
The fmpy command line (``fmpy simulate --input-file in.csv``) is run too, on the same CSV input.
"""

from __future__ import annotations

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fmpy
from fmpy.util import read_csv, write_csv

import reference
from helpers import Fopid, fmpy_recorded, stepwise_input

TS = 1e-3
N = 400  # samples 0..N−1 → stop time (N−1)·Ts
TOL = 1e-9

CASES = {
    # name: FMU parameters (lambda, mu non-integer; method 1 = Grünwald–Letnikov)
    "full_memory": dict(Kp=2.0, Ki=1.5, Kd=0.05, **{"lambda": 0.87}, mu=0.9, Ts=TS, method=1,
                        memory_length=0),
    "short_memory_50": dict(Kp=2.0, Ki=1.5, Kd=0.05, **{"lambda": 0.87}, mu=0.9, Ts=TS, method=1,
                            memory_length=50),
    # λ > 1: two exact integrators followed by the windowed GL of order 2 − λ = 0.865.
    "short_memory_50_lambda_1.135": dict(Kp=1.0, Ki=2.0, Kd=0.02, **{"lambda": 1.135}, mu=0.6,
                                         Ts=TS, method=1, memory_length=50),
}


def signals(n: int = N) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(n) * TS
    setpoint = np.where(t >= 0.05, 1.0, 0.0)
    measurement = 0.3 * np.sin(2 * math.pi * 3.0 * t)
    return t, setpoint, measurement


def reference_matrix(params: dict) -> np.ndarray:
    return reference.fopid_matrix(
        N, kp=params["Kp"], ki=params["Ki"], kd=params["Kd"], lam=params["lambda"],
        mu=params["mu"], ts=params["Ts"], memory_length=params["memory_length"],
    )


def assert_close(actual: np.ndarray, expected: np.ndarray, what: str) -> None:
    scale = np.max(np.abs(expected))
    err = np.max(np.abs(actual - expected)) / scale
    worst = int(np.argmax(np.abs(actual - expected)))
    assert err <= TOL, (f"{what}: max |u − u_ref| / max|u_ref| = {err:.3e} > {TOL:g} "
                        f"(worst sample {worst}: {actual[worst]!r} vs {expected[worst]!r})")


def test_reference_weights_match_published_values():
    """The reference itself against the GL weights w_j = (−1)^j C(α, j) for α = ±0.5, worked by hand
    from w_0 = 1, w_j = w_{j−1}(1 − (α+1)/j): 1, −1/2, −1/8, −1/16, −5/128 and 1, 1/2, 3/8,
    5/16, 35/128 (exact binary fractions)."""
    np.testing.assert_allclose(reference.gl_weights(0.5, 5), [1, -0.5, -0.125, -0.0625, -0.0390625],
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(reference.gl_weights(-0.5, 5), [1, 0.5, 0.375, 0.3125, 0.2734375],
                               rtol=0, atol=1e-15)
    # Full memory: n backward-rectangle integrators then GL^(n−λ) is the direct GL^−λ.
    n = 200
    split = reference.gl_matrix(2 - 1.135, n, TS) @ np.linalg.matrix_power(
        reference.integrator_matrix(n, TS), 2)
    np.testing.assert_allclose(split, reference.gl_matrix(-1.135, n, TS), rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("case", CASES)
def test_fmpy_simulate_matches_numpy_gl(fmu_path, case):
    params = CASES[case]
    t, setpoint, measurement = signals()
    e = setpoint - measurement
    result = fmpy.simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=(N - 1) * TS,
        step_size=TS,
        output_interval=TS,
        input=stepwise_input(t, setpoint, measurement),
        start_values=params,
        output=["u", "error"],
    )
    assert len(result) == N, f"fmpy recorded {len(result)} rows, expected {N}"
    np.testing.assert_array_equal(result["time"], t)
    expected = fmpy_recorded(reference_matrix(params), e)
    assert_close(result["u"], expected, f"fmpy.simulate_fmu [{case}]")
    # The `error` output is e of the sample, evaluated with the same held inputs.
    held_e = np.concatenate([e[:1], e[:-1]])
    np.testing.assert_array_equal(result["error"], held_e)


@pytest.mark.parametrize("case", CASES)
def test_master_loop_matches_numpy_gl(fmu, case):
    """Set inputs at t_k, read u, doStep: u(k) = Σ_{i≤k} A[k,i] e(i) (the defined law)."""
    params = CASES[case]
    _, setpoint, measurement = signals()
    inst = Fopid(fmu, name=f"gl-{case}")
    try:
        inst.initialize(**params)
        u = inst.run(setpoint, measurement, TS)
    finally:
        inst.free()
    assert_close(u, reference_matrix(params) @ (setpoint - measurement), f"FMU2Slave loop [{case}]")


def test_fmpy_cli_simulate_with_input_csv(fmu_path, tmp_path: pathlib.Path):
    """``fmpy simulate --input-file`` (the command line) on a CSV input, full memory."""
    params = CASES["full_memory"]
    t, setpoint, measurement = signals()
    input_csv = tmp_path / "input.csv"
    output_csv = tmp_path / "output.csv"
    write_csv(input_csv, stepwise_input(t, setpoint, measurement))
    start_values = [str(x) for kv in params.items() for x in kv]
    cmd = [str(pathlib.Path(sys.executable).parent / "fmpy"), "simulate", str(fmu_path),
           "--start-time", "0", "--stop-time", repr((N - 1) * TS), "--output-interval", repr(TS),
           "--input-file", str(input_csv), "--output-variables", "u",
           "--output-file", str(output_csv), "--start-values", *start_values]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"fmpy simulate failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    result = read_csv(output_csv)
    assert len(result) == N
    expected = fmpy_recorded(reference_matrix(params), setpoint - measurement)
    assert_close(result["u"], expected, "fmpy simulate CLI")


def test_any_communication_step_holds_inputs_over_the_samples_inside(fmu):
    """Communication steps of 0.5–3.5 Ts (the FMU declares canHandleVariableCommunicationStepSize):
    doStep(t, h) commits the samples i·Ts in [t, t+h) with the inputs held from t; a step with
    no sample inside commits nothing. Reference, from that definition of a sampled controller:
    sample i uses the input set at the last communication point t_n ≤ i·Ts. Read at t_n:
      * t_n a sample time (k_n = t_n/Ts): the direct feedthrough of the inputs just set,
        u = Σ_{i<k_n} A[k_n,i] e(i) + A[k_n,k_n] e(t_n);
      * t_n between samples: the zero-order-held output of the last committed sample
        k = floor(t_n/Ts), u = Σ_{i≤k} A[k,i] e(i) (the FMU's documented hold).
    """
    params = CASES["full_memory"]
    half_steps = [5, 2, 1, 7, 3, 1, 1, 4, 2, 6]  # step sizes in units of Ts/2
    units = [0]
    while units[-1] < 2 * (N - 10):
        units.append(units[-1] + half_steps[len(units) % len(half_steps)])
    times = [u * TS / 2 for u in units]

    def inputs_at(t: float) -> tuple[float, float]:
        return (1.0 if t >= 0.05 else 0.0), 0.3 * math.sin(2 * math.pi * 3.0 * t)

    inst = Fopid(fmu, name="variable-steps")
    try:
        inst.initialize(**params)
        u_vr, in_vr = [inst.vr("u")], [inst.vr("setpoint"), inst.vr("measurement")]
        read = []
        for t, t_next in zip(times[:-1], times[1:]):
            inst.slave.setReal(in_vr, list(inputs_at(t)))
            read.append(inst.slave.getReal(u_vr)[0])
            inst.slave.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        assert inst.errors() == []
    finally:
        inst.free()

    a = reference_matrix(params)
    e_of_sample = np.empty(N)
    for i in range(N):
        n = max(j for j, u in enumerate(units[:-1]) if u <= 2 * i)  # last point t_n ≤ i·Ts
        r, y = inputs_at(times[n])
        e_of_sample[i] = r - y
    expected = []
    for u, t in zip(units[:-1], times[:-1]):
        if u % 2 == 0:  # at sample k = u/2: direct feedthrough of the inputs set at t
            k = u // 2
            r, y = inputs_at(t)
            expected.append(a[k, :k] @ e_of_sample[:k] + a[k, k] * (r - y))
        else:  # between samples: held output of the last committed sample
            k = u // 2
            expected.append(a[k, : k + 1] @ e_of_sample[: k + 1])
    assert_close(np.array(read), np.array(expected), "variable communication steps")
