"""Stability margins of fractional-order loops, recomputed independently with numpy and scipy.

The Rust side (tests/tests/python_suite.rs) writes, per gain set, the robot's constants, the two
loops' gains and the margins `fopid robustness` reports into ``$FOPID_MARGIN_RUNS/*.json``. Here
the loop responses are rebuilt from the paper's equations alone:

* plant (eq. 14 with eq. 16-17): without a motor G_v = 2 b1/(s - a1), G_phi = 2 b2/(s (s - a2));
  with a DC motor the state space of eq. 14 with the armature currents, solved at every
  frequency with numpy (L > 0), or eq. 14 with k -> G k_t/R, c -> c + G^2 k_t^2/R (L = 0);
* controller (eq. 23): C = Kp + Ki (j w)^-lambda + Kd (j w)^mu / (tau_f j w + 1), complex powers
  on numpy's principal branch.

Gain crossovers come from scipy's brentq on |L| - 1, phase crossovers from brentq on Im L with
Re L < 0 (the gain margin: the smallest 1/|L| >= 1 there; the lower gain margin of a
conditionally stable loop: the largest 1/|L| < 1), the sensitivity peak from a dense grid refined
by scipy's bounded scalar minimiser.
"""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from helpers import env_path

RUNS_ENV = "FOPID_MARGIN_RUNS"


def runs() -> list[pathlib.Path]:
    files = sorted(env_path(RUNS_ENV, "the directory of the margin runs").glob("*.json"))
    assert len(files) == 3, files
    return files


def first_order_constants(robot: dict):
    """(a1, b1, a2, b2) of eq. 14, with a motor without inductance folded into k and c."""
    M, Iv, Iw, l, r, c, k = (robot[key] for key in ("M", "Iv", "Iw", "l", "r", "c", "k"))
    motor = robot.get("motor")
    if motor is not None:
        k = motor["gear_ratio"] * motor["torque_constant"] / motor["resistance"]
        c = c + (motor["gear_ratio"] * motor["torque_constant"]) ** 2 / motor["resistance"]
    a1 = -2 * c / (M * r * r + 2 * Iw)
    b1 = k * r / (M * r * r + 2 * Iw)
    a2 = -2 * c * l * l / (Iv * r * r + 2 * Iw * l * l)
    b2 = k * r * l / (Iv * r * r + 2 * Iw * l * l)
    return a1, b1, a2, b2


def plant(robot: dict, loop: str):
    """G(jw) of the velocity ('v') or azimuth ('phi') loop as a numpy function of w."""
    motor = robot.get("motor")
    if motor is not None and motor.get("inductance", 0.0) > 0.0:
        A, b, row = state_space(robot, loop)

        def response(w):
            w = np.atleast_1d(w)
            out = np.empty(w.shape, dtype=complex)
            for i, wi in enumerate(w):
                out[i] = np.linalg.solve(1j * wi * np.eye(5) - A, b)[row]
            return out

        return response
    a1, b1, a2, b2 = first_order_constants(robot)
    if loop == "v":
        return lambda w: 2 * b1 / (1j * np.atleast_1d(w) - a1)
    return lambda w: 2 * b2 / (1j * np.atleast_1d(w) * (1j * np.atleast_1d(w) - a2))


def controller(p: dict):
    def response(w):
        s = 1j * np.atleast_1d(w)
        d = s ** p["mu"]
        if p["derivative_filter"] > 0:
            d = d / (1 + p["derivative_filter"] * s)
        return p["kp"] + p["ki"] * s ** (-p["lambda"]) + p["kd"] * d
    return response


def phase_margin(L, grid, values):
    """(PM in degrees, w_c): the smallest of 180 + arg L at the crossings of |L| = 1 on the grid."""
    pm, wc = None, None
    mag = np.abs(values) - 1
    for i in np.nonzero(np.sign(mag[:-1]) != np.sign(mag[1:]))[0]:
        w = brentq(lambda x: abs(L(x)) - 1, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)
        margin = 180 + np.degrees(np.angle(L(w)))
        margin = margin - 360 if margin > 180 else margin
        if pm is None or margin < pm:
            pm, wc = margin, w
    return pm, wc


def imaginary_zero(L, grid, i):
    """The w between grid[i] and grid[i + 1] where Im L = 0."""
    return brentq(lambda x: L(x).imag, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)


def gain_margins(L, crossings):
    """(GM, w_p, lower GM, w_l) from the phase crossovers among `crossings` (Re L < 0): the
    smallest 1/|L| >= 1 and the largest below 1."""
    gm, wp, lower, wl = np.inf, None, None, None
    for w in crossings:
        if L(w).real >= 0:
            continue
        margin = 1 / abs(L(w))
        if 1 <= margin < gm:
            gm, wp = margin, w
        elif margin < 1 and (lower is None or margin > lower):
            lower, wl = margin, w
    return gm, wp, lower, wl


def refined_peak(f, grid, on_grid):
    """max f: the grid maximum of `on_grid` (f on the grid), refined by a bounded search in ln w
    between its neighbours."""
    i = int(np.argmax(on_grid))
    lo, hi = np.log(grid[max(i - 1, 0)]), np.log(grid[min(i + 1, len(grid) - 1)])
    best = minimize_scalar(lambda x: -f(np.exp(x)), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12})
    return max(-best.fun, on_grid[i])


def reference_margins(robot: dict, gains: dict, loop: str) -> dict:
    G, C = plant(robot, loop), controller(gains)
    L = lambda w: (C(w) * G(w))[0]
    grid = np.logspace(-4, 5, 9 * 2000 + 1)
    values = C(grid) * G(grid)
    pm, wc = phase_margin(L, grid, values)
    im = values.imag
    crossings = [imaginary_zero(L, grid, i)
                 for i in np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
                 if values.real[i] < 0 or values.real[i + 1] < 0]
    gm, wp, lower, wl = gain_margins(L, crossings)
    ms = refined_peak(lambda w: 1 / abs(1 + L(w)), grid, 1 / np.abs(1 + values))
    return {"pm": pm, "wc": wc, "gm": gm, "wp": wp, "lower": lower, "wl": wl, "ms": ms}


def assert_margins_match(ours: dict, ref: dict, where: str):
    """Our PM, GM, lower GM with their crossovers and Ms against the reference's."""
    if ref["pm"] is None:
        assert ours["phase_margin_deg"] is None, where
    else:
        assert abs(ours["phase_margin_deg"] - ref["pm"]) < 1e-6, where
        assert abs(ours["gain_crossover"] / ref["wc"] - 1) < 1e-8, where
    if np.isinf(ref["gm"]):
        # serde_json writes an infinite gain margin as null
        assert ours["gain_margin"] is None or ours["gain_margin"] == float("inf"), where
    else:
        assert abs(ours["gain_margin"] / ref["gm"] - 1) < 1e-8, where
        assert abs(ours["phase_crossover"] / ref["wp"] - 1) < 1e-8, where
    if ref["lower"] is None:
        assert ours["lower_gain_margin"] is None, where
    else:
        assert abs(ours["lower_gain_margin"] / ref["lower"] - 1) < 1e-8, where
        assert abs(ours["lower_phase_crossover"] / ref["wl"] - 1) < 1e-8, where
    assert abs(ours["sensitivity_peak"] / ref["ms"] - 1) < 1e-7, where


@pytest.mark.parametrize("index", range(3))
def test_margins_match_a_numeric_bode_evaluation(index):
    path = runs()[index]
    data = json.loads(path.read_text())
    fractional = 0
    for ours, loop, gains in zip(data["margins"], ("v", "phi"), (data["velocity"], data["azimuth"])):
        ref = reference_margins(data["robot"], gains, loop)
        fractional += gains["lambda"] != 1 or gains["mu"] != 1
        where = f"{path.stem} {ours['loop']}: ours {ours}, reference {ref}"
        assert_margins_match(ours, ref, where)
    assert fractional > 0, f"{path.stem}: no fractional loop"


# The sampled loops (loop_robustness::sampled): the same gains with full-memory GL operators,
# L(z) = C(z) G_zoh(z) on z = e^{jwTs}, 0 < w <= pi/Ts, rebuilt here from the plant constants:
# G_zoh(z) = e (zI - Ad)^-1 bd with [[Ad, bd], [0, 1]] = expm([[A, b], [0, 0]] Ts) (scipy), and
# C(z) = Kp + Ki D^-lambda + Kd D^mu (1 - a)/(1 - a z^-1), D = (1 - z^-1)/Ts, a = exp(-Ts/tau),
# complex powers on numpy's principal branch (arg D is in (0, pi/2]).


def state_space(robot: dict, loop: str):
    """(A, b, row) of the loop: b is B times the loop's input direction (eq. 16-17)."""
    M, Iv, Iw, l, r, c, k = (robot[key] for key in ("M", "Iv", "Iw", "l", "r", "c", "k"))
    motor = robot.get("motor")
    row = 0 if loop == "v" else 1
    if motor is not None and motor.get("inductance", 0.0) > 0.0:
        g = motor["gear_ratio"] * motor["torque_constant"]
        R, L = motor["resistance"], motor["inductance"]
        m_eff, j_eff = M * r * r + 2 * Iw, Iv * r * r + 2 * Iw * l * l
        A = np.array([
            [-2 * c / m_eff, 0, 0, r * g / m_eff, r * g / m_eff],
            [0, 0, 1, 0, 0],
            [0, 0, -2 * c * l * l / j_eff, r * l * g / j_eff, -r * l * g / j_eff],
            [-g / (r * L), 0, -g * l / (r * L), -R / L, 0],
            [-g / (r * L), 0, g * l / (r * L), 0, -R / L],
        ])
        b = np.array([0, 0, 0, 1 / L, 1 / L]) if loop == "v" else np.array([0, 0, 0, 1 / L, -1 / L])
        return A, b, row
    a1, b1, a2, b2 = first_order_constants(robot)
    A = np.array([[a1, 0, 0], [0, 0, 1], [0, 0, a2]])
    b = np.array([2 * b1, 0, 0]) if loop == "v" else np.array([0, 0, 2 * b2])
    return A, b, row


def sampled_loop(robot: dict, gains: dict, loop: str, ts: float):
    from scipy.linalg import expm

    A, b, row = state_space(robot, loop)
    n = len(b)
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = A * ts, b * ts
    e = expm(aug)
    Ad, bd = e[:n, :n], e[:n, n]

    def L(w):
        # w a number or an array of them: one (zI - Ad) solve per frequency, in batches (numpy
        # solves a stack matrix by matrix, as it solves one), so the dense grids below cost no
        # Python call per point.
        w = np.asarray(w, dtype=float)
        z = np.exp(1j * w * ts)
        flat = z.reshape(-1)
        g = np.empty(flat.shape, dtype=complex)
        for start in range(0, flat.size, 20000):
            batch = flat[start:start + 20000]
            m = batch[:, None, None] * np.eye(n) - Ad
            rhs = np.broadcast_to(bd, (batch.size, n))[..., None]
            g[start:start + 20000] = np.linalg.solve(m, rhs)[:, row, 0]
        g = g.reshape(z.shape)
        d = (1 - 1 / z) / ts
        tau = gains["derivative_filter"]
        f = 1.0
        if tau > 0:
            a = np.exp(-ts / tau)
            f = (1 - a) / (1 - a / z)
        cz = gains["kp"] + gains["ki"] * d ** (-gains["lambda"]) + gains["kd"] * d ** gains["mu"] * f
        return (cz * g)[()]  # a number for a number

    return L


def reference_sampled(robot: dict, gains: dict, loop: str, ts: float, omega_low: float) -> dict:
    L = sampled_loop(robot, gains, loop, ts)
    nyquist = np.pi / ts
    grid = np.logspace(np.log10(omega_low), np.log10(nyquist), 4000 * 8)
    values = L(grid)
    pm, wc = phase_margin(L, grid, values)
    im = values.imag
    crossings = [imaginary_zero(L, grid, i)
                 for i in np.nonzero(np.sign(im[:-2]) != np.sign(im[1:-1]))[0]]
    crossings.append(nyquist)  # z = -1: L is real there
    gm, wp, lower, wl = gain_margins(L, crossings)

    def peak(f):
        return refined_peak(f, grid, f(grid))

    ms = peak(lambda w: 1 / abs(1 + L(w)))
    mt = peak(lambda w: abs(L(w) / (1 + L(w))))
    # Encirclements: Z = P + nu/2 - Delta/pi (module docs of sampled.rs), P = 0 (no plant
    # eigenvalue in the right half plane here, asserted), nu from the low-frequency slope of |L|,
    # Delta the unwrapped change of arg(1 + L) on a dense grid from 1e-7 rad/s.
    assert np.all(np.linalg.eigvals(state_space(robot, loop)[0]).real <= 1e-9)
    low = np.logspace(-7, np.log10(nyquist), 400000)
    phase = np.unwrap(np.angle(1 + L(low)))
    nu = -np.log(abs(L(2e-7)) / abs(L(1e-7))) / np.log(2)
    nu = max(nu, 0.0)
    z = nu / 2 - (phase[-1] - phase[0]) / np.pi
    return {"pm": pm, "wc": wc, "gm": gm, "wp": wp, "lower": lower, "wl": wl, "ms": ms, "mt": mt,
            "z": z}


@pytest.mark.parametrize("index", range(3))
def test_sampled_margins_match_a_numeric_evaluation_on_the_unit_circle(index):
    path = runs()[index]
    data = json.loads(path.read_text())
    for ours, loop, gains, ts in zip(data["sampled_margins_full_gl"], ("v", "phi"),
                                     (data["velocity"], data["azimuth"]), data["ts"]):
        ref = reference_sampled(data["robot"], gains, loop, ts, ours["omega_low"])
        where = f"{path.stem} {ours['loop']}: ours {ours}, reference {ref}"
        assert abs(ref["z"] - round(ref["z"])) < 0.05, where
        assert ours["unstable_roots"] == round(ref["z"]), where
        assert ours["stable"] == (round(ref["z"]) == 0), where
        assert_margins_match(ours, ref, where)
        assert abs(ours["complementary_peak"] / ref["mt"] - 1) < 1e-7, where
