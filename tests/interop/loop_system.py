"""The closed-loop system of the interop tests (other masters running our FMU) and two reference
masters for it.

System (declared identically in ``OspSystemStructure.xml`` and ``SystemStructure.ssd`` next to
this file; ``test_declared_systems_match`` in ``tests/python/test_interop_libcosim.py`` checks
the declarations against ``CONTROLLER`` / ``PLANT`` below):

* ``controller``: FopidController, Kp 2, Ki 0.5, λ 0.87, Kd 0.01, μ 0.9, setpoint 1;
* ``plant``: a second FopidController instance configured as an exact discrete integrator
  (Kp 0, Ki 1, λ 1 → u(k) = Ts Σ_{j≤k} setpoint(j)), closing the loop:
  controller.u → plant.setpoint, plant.u → controller.measurement.

The reference masters below drive the same FMU through fmpy's ``FMU2Slave`` (plain ctypes
calls into the C ABI, no co-simulation engine), each written out call by call with the
schedule of one third-party master, so the third-party master's numbers can be compared bit
for bit with a master of our own:

* :func:`libcosim_schedule` — libcosim's fixed-step algorithm as observed through its time
  series observer: in initialisation mode, one round of (set inputs, get outputs, transfer)
  per simulator; then exit initialisation, set, get, transfer; then per step
  (set inputs, doStep, get outputs, transfer). The repeated set/get in initialisation mode is
  what makes libcosim differ from a naive master.
* :func:`fmpy_ssp_schedule` — ``fmpy.ssp.simulation.simulate_ssp`` 0.3.32: connectors start at
  0.0; no outputs are read before the first step; per step each component sets its inputs,
  steps and reads its outputs, then all connections are applied.
"""

from __future__ import annotations

import numpy as np

CONTROLLER = {"setpoint": 1.0, "Kp": 2.0, "Ki": 0.5, "lambda": 0.87, "Kd": 0.01, "mu": 0.9}
PLANT = {"Kp": 0.0, "Ki": 1.0, "lambda": 1.0}
STEP = 0.001
CONNECTIONS = [(("controller", "u"), ("plant", "setpoint")), (("plant", "u"), ("controller", "measurement"))]


class _Loop:
    """Two instances (made by ``make_instance``, a Fopid factory) wired as the system."""

    def __init__(self, make_instance) -> None:
        self.inst = {"controller": make_instance(name="controller"), "plant": make_instance(name="plant")}
        self.params = {"controller": CONTROLLER, "plant": PLANT}
        self.pending: dict[str, dict[str, float]] = {"controller": {}, "plant": {}}
        self.out: dict[str, float] = {}

    def setup(self) -> None:
        for name, inst in self.inst.items():
            inst.slave.setupExperiment(startTime=0.0)
            inst.set(**self.params[name])

    def set_inputs(self) -> None:
        for name, inst in self.inst.items():
            if self.pending[name]:
                inst.set(**self.pending[name])

    def get_outputs(self) -> None:
        for name, inst in self.inst.items():
            self.out[name] = inst.get("u")

    def transfer(self) -> None:
        for (src, var), (dst, port) in CONNECTIONS:
            assert var == "u"
            self.pending[dst][port] = self.out[src]

    def record(self) -> tuple[float, float]:
        return self.out["controller"], self.out["plant"]


def libcosim_schedule(make_instance, steps: int) -> np.ndarray:
    """u of (controller, plant) at steps 0..steps under libcosim's schedule; row 0 is read
    right after initialisation, row n after the n-th doStep."""
    loop = _Loop(make_instance)
    loop.setup()
    for inst in loop.inst.values():
        inst.slave.enterInitializationMode()
    for _ in loop.inst:  # one propagation round per simulator
        loop.set_inputs()
        loop.get_outputs()
        loop.transfer()
    for inst in loop.inst.values():
        inst.slave.exitInitializationMode()
    loop.set_inputs()
    loop.get_outputs()
    rows = [loop.record()]
    loop.transfer()
    for n in range(steps):
        loop.set_inputs()
        for inst in loop.inst.values():
            inst.slave.doStep(currentCommunicationPoint=n * STEP, communicationStepSize=STEP)
        loop.get_outputs()
        rows.append(loop.record())
        loop.transfer()
    return np.array(rows)


def fmpy_ssp_schedule(make_instance, steps: int) -> np.ndarray:
    """u of (controller, plant) after each of ``steps`` steps under fmpy.ssp's schedule."""
    loop = _Loop(make_instance)
    loop.setup()
    for inst in loop.inst.values():
        inst.slave.enterInitializationMode()
        inst.slave.exitInitializationMode()
    loop.pending = {"controller": {"measurement": 0.0}, "plant": {"setpoint": 0.0}}
    rows = []
    time = 0.0
    for _ in range(steps):
        loop.set_inputs()
        for inst in loop.inst.values():
            # fmpy advances time as a running sum; so does this reference.
            inst.slave.doStep(currentCommunicationPoint=time, communicationStepSize=STEP)
        loop.get_outputs()
        rows.append(loop.record())
        loop.transfer()
        time += STEP
    return np.array(rows)
