"""Bad inputs through fmpy: every bad input is refused with fmi2Error (or NULL), a logged
message that names what was wrong, and the process survives.

Truth: the FMI 2.0.4 standard — the state machine of §4.2.4 (which call is legal in which
state), §2.1.3/§2.1.5 (fmi2Error, logger), the value references and causality/variability
of modelDescription.xml (which variables exist, which may be set when) — plus this FMU's own
stricter rules (NaN/Inf rejected, λ, μ ∈ (0, 2), Ts > 0, garbage state bytes rejected;
docs/robustness.md, "Bad-input matrix").

Each case runs through the real ABI (fmpy's FMU2Slave, or its raw ctypes function pointers for
NULL arguments) on its own instance, then checks: the returned status is fmi2Error (3) or the
returned component is NULL; the logger callback, reached through the caller's
componentEnvironment, received an error message matching the case's pattern; and afterwards
a fresh instance still computes u = Kp·e exactly (the process survived and no state leaked).
"""

from __future__ import annotations

import ctypes
import math
import pathlib
import re
from dataclasses import dataclass
from typing import Callable

import pytest

from fmpy.fmi2 import fmi2Real

from helpers import FMI2_ERROR, FMI2_OK, Fopid, call_status

TS = 1e-3
BAD_GUID = "{00000000-0000-0000-0000-000000000000}"


@dataclass
class Outcome:
    """What a case produced: the status (None = a NULL component) and the instance that logged."""

    status: int | None
    inst: Fopid


def initialized(fmu, name: str, stop_time: float | None = None, **params) -> Fopid:
    inst = Fopid(fmu, name=name)
    inst.initialize(stop_time=stop_time, **params)
    return inst


def resource_uri(fmu) -> bytes:
    return pathlib.Path(fmu.unzipdir, "resources").as_uri().encode()


# ----------------------------------------------------------------------------------- the cases
def wrong_guid(fmu):
    inst = Fopid(fmu, name="wrong-guid", instantiate=False)
    comp = inst.slave.fmi2Instantiate(b"wrong-guid", 1, BAD_GUID.encode(), resource_uri(fmu),
                                      ctypes.byref(inst.callbacks), 0, 1)
    inst.slave.component = comp  # freed by Fopid.free if the FMU wrongly accepted
    return Outcome(None if not comp else FMI2_OK, inst)


def model_exchange_type(fmu):
    inst = Fopid(fmu, name="model-exchange", instantiate=False)
    comp = inst.slave.fmi2Instantiate(b"model-exchange", 0, fmu.guid.encode(), resource_uri(fmu),
                                      ctypes.byref(inst.callbacks), 0, 1)
    inst.slave.component = comp  # freed by Fopid.free if the FMU wrongly accepted
    return Outcome(None if not comp else FMI2_OK, inst)


def null_instance_name(fmu):
    inst = Fopid(fmu, name="null-name", instantiate=False)
    comp = inst.slave.fmi2Instantiate(None, 1, fmu.guid.encode(), resource_uri(fmu),
                                      ctypes.byref(inst.callbacks), 0, 1)
    inst.slave.component = comp
    return Outcome(None if not comp else FMI2_OK, inst)


def null_guid(fmu):
    inst = Fopid(fmu, name="null-guid", instantiate=False)
    comp = inst.slave.fmi2Instantiate(b"null-guid", 1, None, resource_uri(fmu),
                                      ctypes.byref(inst.callbacks), 0, 1)
    inst.slave.component = comp
    return Outcome(None if not comp else FMI2_OK, inst)


def unknown_vr_get(fmu):
    inst = initialized(fmu, "unknown-vr-get")
    return Outcome(call_status(inst.slave.getReal, [987654]), inst)


def unknown_vr_set(fmu):
    inst = initialized(fmu, "unknown-vr-set")
    return Outcome(call_status(inst.slave.setReal, [987654], [1.0]), inst)


def real_vr_as_integer(fmu):
    inst = initialized(fmu, "real-vr-as-integer")
    return Outcome(call_status(inst.slave.getInteger, [inst.vr("Kp")]), inst)


def null_value_reference_array(fmu):
    inst = initialized(fmu, "null-vr")
    values = (fmi2Real * 1)()
    status = inst.slave._functions["fmi2GetReal"](inst.slave.component, None, 1, values)
    return Outcome(status, inst)


def nan_input(fmu):
    inst = initialized(fmu, "nan-input")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("setpoint")], [math.nan]), inst)


def inf_input(fmu):
    inst = initialized(fmu, "inf-input")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("measurement")], [-math.inf]), inst)


def inf_parameter(fmu):
    inst = Fopid(fmu, name="inf-parameter")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("Kp")], [math.inf]), inst)


def nan_tunable_parameter_during_run(fmu):
    inst = initialized(fmu, "nan-tunable")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("Ki")], [math.nan]), inst)


def _bad_fixed(fmu, name: str, var: str, value):
    """Set before initialisation: refused either at once or at exitInitializationMode."""
    inst = Fopid(fmu, name=name)
    inst.slave.setupExperiment(startTime=0.0)
    setter = inst.slave.setInteger if isinstance(value, int) else inst.slave.setReal
    status = call_status(setter, [inst.vr(var)], [value])
    if status == FMI2_OK:
        status = call_status(inst.slave.enterInitializationMode)
        if status == FMI2_OK:
            status = call_status(inst.slave.exitInitializationMode)
    return Outcome(status, inst)


def lambda_too_large(fmu):
    return _bad_fixed(fmu, "lambda-2.5", "lambda", 2.5)


def mu_zero(fmu):
    return _bad_fixed(fmu, "mu-0", "mu", 0.0)


def ts_negative(fmu):
    return _bad_fixed(fmu, "Ts-negative", "Ts", -1.0)


def unknown_method(fmu):
    return _bad_fixed(fmu, "method-7", "method", 7)


def do_step_before_initialisation(fmu):
    inst = Fopid(fmu, name="step-before-init")
    return Outcome(call_status(inst.slave.doStep, 0.0, TS), inst)


def do_step_zero_h(fmu):
    inst = initialized(fmu, "step-h-zero")
    return Outcome(call_status(inst.slave.doStep, 0.0, 0.0), inst)


def do_step_negative_h(fmu):
    inst = initialized(fmu, "step-h-negative")
    return Outcome(call_status(inst.slave.doStep, 0.0, -TS), inst)


def do_step_wrong_communication_point(fmu):
    inst = initialized(fmu, "step-wrong-time")
    inst.slave.doStep(0.0, TS)
    # The previous step ended at Ts; claiming to start at 5·Ts skips time.
    return Outcome(call_status(inst.slave.doStep, 5 * TS, TS), inst)


def do_step_past_stop_time(fmu):
    inst = initialized(fmu, "step-past-stop", stop_time=0.01)
    return Outcome(call_status(inst.slave.doStep, 0.0, 0.02), inst)


def set_an_output(fmu):
    inst = initialized(fmu, "set-output")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("u")], [1.0]), inst)


def set_fixed_parameter_after_init(fmu):
    inst = initialized(fmu, "fixed-after-init")
    return Outcome(call_status(inst.slave.setReal, [inst.vr("lambda")], [0.5]), inst)


def deserialize_garbage(fmu):
    inst = initialized(fmu, "garbage-state")
    garbage = bytes(range(256)) * 4
    return Outcome(call_status(inst.slave.deSerializeFMUstate, garbage), inst)


def deserialize_truncated_state(fmu):
    inst = initialized(fmu, "truncated-state")
    inst.run([1.0] * 10, [0.0] * 10, TS)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    return Outcome(call_status(inst.slave.deSerializeFMUstate, blob[: len(blob) // 2]), inst)


def set_fmu_state_null(fmu):
    inst = initialized(fmu, "set-state-null")
    return Outcome(inst.slave._functions["fmi2SetFMUstate"](inst.slave.component, None), inst)


def set_fmu_state_garbage_pointer(fmu):
    # A pointer the FMU never handed out: it must be looked up, never dereferenced.
    inst = initialized(fmu, "set-state-garbage")
    bogus = ctypes.c_void_p(0xDEADBEEF)
    return Outcome(inst.slave._functions["fmi2SetFMUstate"](inst.slave.component, bogus), inst)


def unknown_log_category(fmu):
    inst = Fopid(fmu, name="unknown-category")
    return Outcome(call_status(inst.slave.setDebugLogging, True, ["logNoSuchCategory"]), inst)


def enter_initialization_twice(fmu):
    inst = Fopid(fmu, name="enter-init-twice")
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    return Outcome(call_status(inst.slave.enterInitializationMode), inst)


def do_step_after_terminate(fmu):
    inst = initialized(fmu, "step-after-terminate")
    inst.slave.terminate()
    return Outcome(call_status(inst.slave.doStep, 0.0, TS), inst)


def input_derivatives_not_supported(fmu):
    # canInterpolateInputs is false: fmi2SetRealInputDerivatives must be refused.
    inst = initialized(fmu, "input-derivatives")
    return Outcome(call_status(inst.slave.setRealInputDerivatives, [inst.vr("setpoint")], [1], [0.5]),
                   inst)


@dataclass(frozen=True)
class Case:
    run: Callable
    pattern: str  # regex (case-insensitive) the logged error message must match


CASES: dict[str, Case] = {
    "wrong GUID -> NULL": Case(wrong_guid, r"guid"),
    "fmuType ModelExchange -> NULL": Case(model_exchange_type, r"model ?exchange|fmuType"),
    "NULL instanceName -> NULL": Case(null_instance_name, r"instanceName"),
    "NULL fmuGUID -> NULL": Case(null_guid, r"guid"),
    "unknown value reference (get)": Case(unknown_vr_get, r"987654"),
    "unknown value reference (set)": Case(unknown_vr_set, r"987654"),
    "Real value reference read as Integer": Case(real_vr_as_integer, r"\b10\b|Kp"),
    "NULL value-reference array": Case(null_value_reference_array, r"null"),
    "NaN input": Case(nan_input, r"setpoint"),
    "-Inf input": Case(inf_input, r"measurement"),
    "Inf parameter": Case(inf_parameter, r"\bKp\b"),
    "NaN tunable parameter while running": Case(nan_tunable_parameter_during_run, r"\bKi\b"),
    "lambda = 2.5": Case(lambda_too_large, r"\blambda\b"),
    "mu = 0": Case(mu_zero, r"\bmu\b"),
    "Ts = -1": Case(ts_negative, r"\bTs\b"),
    "method = 7": Case(unknown_method, r"\bmethod\b"),
    "doStep before initialisation": Case(do_step_before_initialisation, r"doStep|illegal|state"),
    "doStep with h = 0": Case(do_step_zero_h, r"communicationStepSize|step ?size"),
    "doStep with h < 0": Case(do_step_negative_h, r"communicationStepSize|step ?size"),
    "doStep at a wrong currentCommunicationPoint": Case(do_step_wrong_communication_point,
                                                        r"currentCommunicationPoint|communication point"),
    "doStep past the stop time": Case(do_step_past_stop_time, r"stop ?time"),
    "set an output": Case(set_an_output, r"\bu\b"),
    "set a fixed parameter after initialisation": Case(set_fixed_parameter_after_init, r"\blambda\b"),
    "deSerializeFMUstate garbage bytes": Case(deserialize_garbage, r"not a serialized|corrupt|invalid|signature"),
    "deSerializeFMUstate truncated state": Case(deserialize_truncated_state, r"truncated|corrupt|invalid|too short"),
    "setFMUstate(NULL)": Case(set_fmu_state_null, r"null|0x0\b"),
    "setFMUstate(pointer never handed out)": Case(set_fmu_state_garbage_pointer, r"0xdeadbeef"),
    "unknown log category": Case(unknown_log_category, r"logNoSuchCategory"),
    "enterInitializationMode twice": Case(enter_initialization_twice, r"enterInitializationMode|illegal"),
    "doStep after terminate": Case(do_step_after_terminate, r"doStep|illegal|state"),
    "setRealInputDerivatives (canInterpolateInputs=false)": Case(
        input_derivatives_not_supported, r"SetRealInputDerivatives|interpolat|derivative"),
}


def assert_fresh_instance_works(fmu) -> None:
    """A new instance after the failure: u = Kp·(setpoint − measurement) for a P controller."""
    inst = Fopid(fmu, name="fresh")
    try:
        inst.initialize(Kp=3.0, Ki=0.0, Kd=0.0)
        u = inst.run([1.0, 2.0, -0.5], [0.25, 0.5, 0.5], TS)
        assert list(u) == [2.25, 4.5, -3.0], f"fresh instance after the failure computed {list(u)}"
        assert inst.errors() == [], [str(r) for r in inst.errors()]
    finally:
        inst.free()


def test_matrix_is_the_one_the_docs_describe():
    """docs/robustness.md and the suite's README give the number of cases; each case runs its
    own bad call (no case registered twice under two names)."""
    root = pathlib.Path(__file__).resolve().parents[2]
    claims = {
        "docs/robustness.md": r"The Python suite repeats (\d+) of the ABI\s+cases",
        "tests/python/README.md": r"`test_bad_input\.py` \| (\d+) bad calls",
    }
    for doc, pattern in claims.items():
        found = re.search(pattern, (root / doc).read_text(encoding="utf-8"))
        assert found, f"{doc} no longer says how many cases test_bad_input.py has (/{pattern}/)"
        assert int(found.group(1)) == len(CASES), f"{doc} says {found.group(1)} cases, the matrix has {len(CASES)}"
    runs = [case.run for case in CASES.values()]
    assert len(set(runs)) == len(runs), "two cases run the same function"


@pytest.mark.parametrize("name", CASES)
def test_bad_input_is_refused_with_a_message(fmu, name):
    case = CASES[name]
    outcome = case.run(fmu)
    try:
        if outcome.status is None or name.endswith("-> NULL"):
            assert outcome.status is None, f"{name}: fmi2Instantiate returned a component, expected NULL"
        else:
            assert outcome.status == FMI2_ERROR, f"{name}: status {outcome.status}, expected fmi2Error (3)"
        errors = outcome.inst.errors()
        assert errors, (f"{name}: no error message reached the logger; all records: "
                        f"{[str(r) for r in outcome.inst.log]}")
        assert any(re.search(case.pattern, r.message, re.IGNORECASE) for r in errors), (
            f"{name}: no logged error matches /{case.pattern}/i: {[str(r) for r in errors]}")
    finally:
        outcome.inst.free()
    assert_fresh_instance_works(fmu)
