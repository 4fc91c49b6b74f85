"""fmpy 0.3.32's SSP simulation (``fmpy.ssp.simulation.simulate_ssp``) of an SSP 1.0 archive
holding FopidController.fmu twice.

The archive is ``tests/interop/SystemStructure.ssd`` + the FMU as
``resources/FopidController.fmu``. fmpy's ``simulate_ssp`` does not apply the SSD's inline
ParameterBindings itself, so the test hands it the parameter set fmpy's own SSD reader parsed
from them (named ``<component>.<variable>``). fmpy's recorded connector values must equal, bit
for bit, those of our reference master written with fmpy.ssp's schedule
(``loop_system.fmpy_ssp_schedule``), and the plant output must settle at the setpoint.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np

from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import ParameterSet, find_components, read_ssd

from test_interop_libcosim import INTEROP, make_ssp

sys.path.insert(0, str(INTEROP))
import loop_system  # noqa: E402

STEPS = 3000


def ssd_parameter_set(ssp: pathlib.Path) -> ParameterSet:
    """The SSD's inline parameter bindings as one fmpy ParameterSet, names prefixed."""
    ssd = read_ssd(str(ssp))
    merged = ParameterSet(name="bindings")
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                for parameter in values.parameters:
                    parameter.name = f"{component.name}.{parameter.name}"
                    merged.parameters.append(parameter)
    return merged


def test_fmpy_simulate_ssp(fmu_path, tmp_path, make_instance) -> None:
    ssp = make_ssp(fmu_path, tmp_path)
    params = ssd_parameter_set(ssp)
    assert {p.name: float(p.value) for p in params.parameters} == {
        **{f"controller.{k}": v for k, v in loop_system.CONTROLLER.items()},
        **{f"plant.{k}": v for k, v in loop_system.PLANT.items()},
    }
    result = simulate_ssp(str(ssp), stop_time=STEPS * loop_system.STEP, step_size=loop_system.STEP,
                          parameter_set=params)
    got = np.column_stack([result["controller.u"], result["plant.u"]])
    want = loop_system.fmpy_ssp_schedule(make_instance, len(got))
    # fmpy's loop runs while time < stop_time with a running-sum time: 3000 or 3001 steps.
    assert len(got) in (STEPS, STEPS + 1), len(got)
    diff = np.flatnonzero((got != want).any(axis=1))
    assert diff.size == 0, f"fmpy.ssp and our master differ from step {diff[0]}: {got[diff[0]]} vs {want[diff[0]]}"
    # The recorded inputs are the connected outputs (connections applied after each step).
    np.testing.assert_array_equal(result["plant.setpoint"], result["controller.u"])
    np.testing.assert_array_equal(result["controller.measurement"], result["plant.u"])
    # Integral action: the plant output approaches the setpoint 1.
    assert abs(got[-1, 1] - 1.0) < 0.1, got[-1]
