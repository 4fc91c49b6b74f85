"""Analytic checks through the real C ABI (fmpy FMU2Slave): the I-term of a unit step.

Truth: the Riemann–Liouville fractional integral of the unit step, I^λ 1(t) = t^λ / Γ(1+λ)
(scipy.special.gamma), for λ = 0.5, 0.87, 1.135 at t = 1 s and 5 s. The controller runs with
Kp = Kd = 0, Ki = 1, setpoint 1, measurement 0, so u is exactly the I-term.

Time alignment (documented convention, exact for λ = 1): the discrete operators include the
current sample and, for the integer part, use the backward rectangle c(k) = c(k−1) + T e(k). The
sample e(k) therefore stands for e on (t_{k−1}, t_k], and a unit step sampled from k = 0 on is
the continuous unit step starting at t = −Ts. With λ = 1 that gives u(k) = (k+1)·Ts exactly, so
u(k) is compared with the analytic value at t = (k+1)·Ts, i.e. t = 1 s is sample k = 999 (the
control held over the last sample interval [0.999, 1) s). The same convention is applied to
every method. Its own check, λ = 1 against t exactly, runs first. (The Oustaloup methods use
trapezoidal integrators, whose natural alignment is (k+½)·Ts; the half-sample difference is
at most λ·Ts/(2t) < 0.06 % here, far inside their 1 % tolerance.)

Tolerances: full-memory Grünwald–Letnikov (method 1, memory_length 0) within 0.1 %,
Oustaloup (method 2, defaults N = 5, band [1e-3, 1e3] rad/s) within 1 %.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import gamma

from helpers import Fopid, rel_err

TS = 1e-3
TIMES = (1.0, 5.0)


def step_i_term(fmu, lam: float, method: int) -> dict[float, float]:
    """u(k) for the unit step at the samples k with (k+1)·Ts in TIMES."""
    inst = Fopid(fmu, name=f"istep-{lam}-{method}")
    try:
        inst.initialize(Kp=0.0, Ki=1.0, Kd=0.0, **{"lambda": lam}, mu=0.5, Ts=TS, method=method,
                        memory_length=0)
        wanted = {int(round(t / TS)) - 1: t for t in TIMES}
        last = max(wanted)
        u_vr = [inst.vr("u")]
        inst.set(setpoint=1.0, measurement=0.0)  # inputs held from here on
        out = {}
        for k in range(last + 1):
            if k in wanted:
                out[wanted[k]] = inst.slave.getReal(u_vr)[0]
            inst.slave.doStep(currentCommunicationPoint=k * TS, communicationStepSize=TS)
        return out
    finally:
        inst.free()


def test_lambda_one_is_the_exact_running_integral(fmu):
    """The alignment convention itself: λ = 1 is the backward rectangle, u(k) = (k+1)·Ts."""
    got = step_i_term(fmu, 1.0, method=1)
    for t, u in got.items():
        assert abs(u - t) <= 1e-12 * t, f"I^1 step at t={t}: {u!r} != {t}"


@pytest.mark.parametrize("lam", [0.5, 0.87, 1.135])
@pytest.mark.parametrize("method,tol", [(1, 1e-3), (2, 1e-2)], ids=["GL-full", "Oustaloup"])
def test_fractional_integral_of_unit_step(fmu, lam, method, tol):
    got = step_i_term(fmu, lam, method)
    for t, u in got.items():
        exact = t**lam / gamma(1 + lam)
        err = rel_err(u, exact)
        assert np.isfinite(u) and err <= tol, (
            f"method {method}, λ={lam}, t={t}: u={u:.9g}, t^λ/Γ(1+λ)={exact:.9g}, "
            f"relative error {err:.3e} > {tol:g}")
