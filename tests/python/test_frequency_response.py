"""The sampled loop responses of `fopid robustness` (frequency_response.csv), recomputed
independently.

The Rust side (tests/tests/python_suite.rs) writes, per gain set, ``frequency_response.csv``
with the Bode and Nyquist pictures and ``loops.json`` (the robot's constants and both loops'
controllers) into ``$FOPID_FREQUENCY_RUNS/<label>/``. The sampled loop is L(z) = C(z) G(z) on
z = e^{j w Ts}: the controller's discrete operators on the zero-order-hold plant. Here it is
rebuilt from the paper's equations alone:

* plant (eq. 14 with eq. 16-17): x = [v, phi, phi'], A = [[a1, 0, 0], [0, 0, 1], [0, 0, a2]],
  B = [[b1, b1], [0, 0], [b2, -b2]], the velocity loop the output v with the input direction
  [1, 1], the azimuth loop phi with [1, -1]; a1 = -2c/(M r^2 + 2 Iw),
  a2 = -2 c l^2/(Iv r^2 + 2 Iw l^2), b1 = k r/(M r^2 + 2 Iw), b2 = k r l/(Iv r^2 + 2 Iw l^2);
* integer case (lambda = mu = 1, no derivative filter): python-control discretises P(s) with a
  zero-order hold (``control.sample_system(P, Ts, 'zoh')``) and the controller is the discrete
  transfer function C(z) = Kp + Ki Ts z/(z - 1) + Kd (z - 1)/(Ts z), the Grunwald-Letnikov
  operators ((1 - z^-1)/Ts)^(-1) and ((1 - z^-1)/Ts)^1, evaluated by
  ``control.frequency_response``;
* fractional case: numpy and scipy, Ad = e^{A Ts} and Bd = int_0^Ts e^{A t} dt B from
  scipy.linalg.expm of [[A, B], [0, 0]] Ts, G = c (zI - Ad)^-1 Bd d solved at every frequency,
  C(z) = Kp + Ki ((1 - z^-1)/Ts)^-lambda + Kd ((1 - z^-1)/Ts)^mu F(z) with the derivative filter
  F(z) = (1 - a)/(1 - a z^-1), a = e^{-Ts/tau} (F = 1 without a filter), complex powers on
  numpy's principal branch (Re(1 - z^-1) >= 0 on the unit circle, so no branch cut is crossed).

S = 1/(1 + L), T = L/(1 + L). Tolerances: |L|, |S|, |T| to 1e-6 relative, arg L to 1e-6 rad
(the phase of the ratio of the two L, so no wrap enters), 20 log10 |L| to 1e-6 dB.
"""

from __future__ import annotations

import csv
import json
import math
import pathlib
import xml.etree.ElementTree as ET

import control
import numpy as np
import pytest
import scipy.linalg

from helpers import env_path

RUNS_ENV = "FOPID_FREQUENCY_RUNS"
LABELS = ("square-integer", "square-fractional")
LOOPS = {"velocity": (0, np.array([1.0, 1.0])), "azimuth": (1, np.array([1.0, -1.0]))}
PICTURES = ("bode_velocity.svg", "bode_azimuth.svg", "nyquist_velocity.svg", "nyquist_azimuth.svg")


def run(label: str) -> pathlib.Path:
    path = env_path(RUNS_ENV, "the directory of the frequency-response runs") / label
    assert path.is_dir(), path
    return path


def state_space(robot: dict) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of eq. 14 for the robot's constants (no motor in these runs)."""
    assert robot.get("motor") is None, "these runs have no motor"
    M, Iv, Iw, l, r, c, k = (robot[key] for key in ("M", "Iv", "Iw", "l", "r", "c", "k"))
    a1 = -2 * c / (M * r * r + 2 * Iw)
    b1 = k * r / (M * r * r + 2 * Iw)
    a2 = -2 * c * l * l / (Iv * r * r + 2 * Iw * l * l)
    b2 = k * r * l / (Iv * r * r + 2 * Iw * l * l)
    A = np.array([[a1, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, a2]])
    B = np.array([[b1, b1], [0.0, 0.0], [b2, -b2]])
    return A, B


def read_csv(path: pathlib.Path) -> dict[str, dict[str, np.ndarray]]:
    """The table per loop: column name -> values."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows, f"{path} is empty"
    assert list(rows[0]) == ["omega", "loop", "re_L", "im_L", "mag_L_db", "phase_L_deg", "mag_S",
                             "mag_T"], list(rows[0])
    out = {}
    for name in LOOPS:
        mine = [row for row in rows if row["loop"] == name]
        assert len(mine) > 100, f"{path}: {len(mine)} rows of the {name} loop"
        out[name] = {key: np.array([float(row[key]) for row in mine])
                     for key in rows[0] if key != "loop"}
    return out


def integer_reference(A, B, row, d, gains, omega) -> np.ndarray:
    """L(e^{jwTs}) by python-control (integer orders, no derivative filter)."""
    ts = gains["ts"]
    C_out = np.zeros((1, A.shape[0]))
    C_out[0, row] = 1.0
    plant = control.sample_system(control.ss(A, (B @ d).reshape(-1, 1), C_out, [[0.0]]), ts, "zoh")
    kp, ki, kd = gains["kp"], gains["ki"], gains["kd"]
    # Kp + Ki Ts z/(z - 1) + Kd (z - 1)/(Ts z) over the common denominator Ts z (z - 1).
    num = np.polyadd(np.polyadd(kp * ts * np.array([1.0, -1.0, 0.0]), ki * ts * ts * np.array([1.0, 0.0, 0.0])),
                     kd * np.array([1.0, -2.0, 1.0]))
    controller = control.tf(num, ts * np.array([1.0, -1.0, 0.0]), ts)
    response = control.frequency_response(control.series(controller, plant), omega)
    return np.asarray(response.complex).reshape(-1)


def fractional_reference(A, B, row, d, gains, omega) -> np.ndarray:
    """L(e^{jwTs}) by numpy and scipy (Grunwald-Letnikov operators, derivative filter)."""
    ts, n = gains["ts"], A.shape[0]
    augmented = np.zeros((n + 1, n + 1))
    augmented[:n, :n] = A * ts
    augmented[:n, n] = (B @ d) * ts
    e = scipy.linalg.expm(augmented)
    Ad, bd = e[:n, :n], e[:n, n]
    z = np.exp(1j * omega * ts)
    G = np.array([np.linalg.solve(zi * np.eye(n) - Ad, bd)[row] for zi in z])
    q = (1 - 1 / z) / ts
    F = 1.0
    if gains["derivative_filter"] > 0:
        a = math.exp(-ts / gains["derivative_filter"])
        F = (1 - a) / (1 - a / z)
    C = gains["kp"] + gains["ki"] * q ** (-gains["lambda"]) + gains["kd"] * q ** gains["mu"] * F
    return C * G


def check_against(ours: dict[str, np.ndarray], ref: np.ndarray, where: str) -> None:
    L = ours["re_L"] + 1j * ours["im_L"]
    relative = np.abs(np.abs(L) / np.abs(ref) - 1)
    i = int(np.argmax(relative))
    assert relative[i] <= 1e-6, f"{where}: |L| off by {relative[i]:.2e} at w = {ours['omega'][i]}"
    phase = np.abs(np.angle(L / ref))
    i = int(np.argmax(phase))
    assert phase[i] <= 1e-6, f"{where}: arg L off by {phase[i]:.2e} rad at w = {ours['omega'][i]}"
    # The tabulated magnitude and phase are those of (re_L, im_L), against the reference.
    assert np.max(np.abs(ours["mag_L_db"] - 20 * np.log10(np.abs(ref)))) <= 1e-6, where
    tabulated = np.exp(1j * np.radians(ours["phase_L_deg"]))
    assert np.max(np.abs(np.angle(tabulated * np.conj(ref)))) <= 1e-6, where
    for name, value in (("mag_S", np.abs(1 / (1 + ref))), ("mag_T", np.abs(ref / (1 + ref)))):
        error = np.abs(ours[name] / value - 1)
        i = int(np.argmax(error))
        assert error[i] <= 1e-6, f"{where}: {name} off by {error[i]:.2e} at w = {ours['omega'][i]}"


@pytest.mark.parametrize("label", LABELS)
def test_sampled_loop_responses_match_an_independent_evaluation(label):
    path = run(label)
    loops = json.loads((path / "loops.json").read_text())
    assert loops["integer"] == (label == "square-integer")
    A, B = state_space(loops["robot"])
    table = read_csv(path / "frequency_response.csv")
    for name, (row, d) in LOOPS.items():
        gains, ours = loops[name], table[name]
        omega, where = ours["omega"], f"{label} {name}"
        # The grid: increasing, ending at the Nyquist limit pi/Ts.
        assert np.all(np.diff(omega) > 0), where
        assert abs(omega[-1] * gains["ts"] / math.pi - 1) < 1e-12, f"{where}: last w {omega[-1]}"
        # The tabulated phase is unwrapped: no jump of 180 degrees or more between neighbours.
        assert np.max(np.abs(np.diff(ours["phase_L_deg"]))) < 180, where
        if loops["integer"]:
            assert gains["lambda"] == 1 and gains["mu"] == 1 and gains["derivative_filter"] == 0
            ref = integer_reference(A, B, row, d, gains, omega)
        else:
            assert gains["lambda"] != 1 and gains["mu"] != 1, gains
            ref = fractional_reference(A, B, row, d, gains, omega)
        check_against(ours, ref, where)


@pytest.mark.parametrize("label", LABELS)
def test_the_pictures_are_svg_documents_with_their_margins(label):
    path = run(label)
    for picture in PICTURES:
        root = ET.parse(path / picture).getroot()
        assert root.tag.endswith("svg"), f"{picture}: root {root.tag}"
        text = " ".join(t.text or "" for t in root.iter() if t.tag.endswith("text"))
        assert "critical point" in text if picture.startswith("nyquist") else "Nyquist limit" in text, \
            f"{label}/{picture}: {text[:300]}"
        assert "phase margin PM" in text, f"{label}/{picture}: no phase margin in the legend"
