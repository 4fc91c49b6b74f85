"""Third-party validators accept FopidController.fmu.

Truth: fmpy 0.3.32's validator (XML schema, variable names, ModelStructure, start values,
causality/variability combinations, units) and fmu-manipulation-toolbox 2.0's ``fmutool -check``
(FMI 2.0 XSD plus the semantic rules of FMI 2.0.5 §2.2.7–2.2.8). Both run as their own command
line tools in a subprocess, exactly as a user would run them; their output is shown on failure.
"""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

from fmpy.validation import validate_fmu

BIN = pathlib.Path(sys.executable).parent


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_fmpy_validate_api_reports_no_problem(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validation.validate_fmu found problems:\n" + "\n".join(problems)


def test_fmpy_validate_cli_reports_no_problem(fmu_path):
    proc = run([str(BIN / "fmpy"), "validate", str(fmu_path)])
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"fmpy validate exited {proc.returncode}:\n{out}"
    # fmpy's CLI prints this line when validate_fmu returned no problem.
    assert "No problems found." in out, out


def test_fmutool_check_passes(fmu_path):
    proc = run([str(BIN / "fmutool"), "-input", str(fmu_path), "-check"])
    out = proc.stdout + proc.stderr
    # Exit status 7 (ExitCode.CHECK_FAILED) means the checkers logged errors.
    assert proc.returncode == 0, f"fmutool -check exited {proc.returncode}:\n{out}"
    plain = re.sub(r"\x1b\[[0-9;]*m", "", out)  # drop colorama's colour codes
    assert not re.search(r"^\s*(ERROR|CRITICAL)\b", plain, re.MULTILINE), plain
    # Both built-in checkers really ran and found the FMU compliant.
    assert "compliant with FMI-2.0" in plain, plain
    assert "No semantic error against the FMI-2 standard" in plain, plain
