"""Fixtures of the FopidController.fmu interop suite (see helpers.py and README.md).

The FMU under test comes from the environment variable ``FOPID_FMU``; without it every test
fails. Skips are turned into failures: nothing in this suite may pass by not running.
"""

from __future__ import annotations

import functools
import pathlib

import pytest

from helpers import FMU_ENV, LOGBOOK, Fopid, UnpackedFmu, env_path, fmu_under_test, freed_at_the_end


# fmu_path: FopidController.fmu from $FOPID_FMU (required; never skipped); fmu: the FMU
# extracted once for the whole session.
fmu_path, fmu = fmu_under_test(FMU_ENV, "FopidController.fmu", "fmu")


@pytest.fixture(scope="session")
def u_vr(fmu: UnpackedFmu) -> int:
    """The valueReference of the controller's output u, from the FMU's model description."""
    return fmu.variables["u"].vr


@pytest.fixture
def make_instance(fmu: UnpackedFmu):
    """Factory of Fopid instances, all freed at the end of the test."""
    yield from freed_at_the_end(functools.partial(Fopid, fmu))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A skipped test is a failed test here: the suite must never pass by not running."""
    outcome = yield
    report = outcome.get_result()
    if report.skipped and not hasattr(report, "wasxfail"):
        report.outcome = "failed"
        report.longrepr = f"test was skipped, which this suite does not allow: {report.longrepr}"


@pytest.fixture(scope="session", autouse=True)
def every_message_reached_its_instance():
    """At the end: every logged message came back with the componentEnvironment of the
    instance that logged it. Messages without one (None) come only from fmpy's own default
    callbacks (simulate_fmu), whose componentEnvironment is NULL."""
    yield
    wrong = [(env, str(rec)) for env, rec in LOGBOOK.stray if env is not None]
    assert not wrong, f"log messages with an unknown componentEnvironment: {wrong[:5]}"


@pytest.fixture(scope="session")
def robot_world_path() -> pathlib.Path:
    """Path to RobotWorld.fmu (packaged for the scenario square_obstacles) from
    $FOPID_ROBOT_WORLD_FMU (required; never skipped)."""
    return env_path("FOPID_ROBOT_WORLD_FMU", "RobotWorld.fmu")


@pytest.fixture(scope="session")
def navigator_path() -> pathlib.Path:
    """Path to Navigator.fmu (packaged for the scenario square_obstacles) from
    $FOPID_NAVIGATOR_FMU (required; never skipped)."""
    return env_path("FOPID_NAVIGATOR_FMU", "Navigator.fmu")


@pytest.fixture(scope="session")
def ssp_runs() -> pathlib.Path:
    """The directory of the SSP archives and our master's runs of them, $FOPID_SSP_RUNS."""
    return env_path("FOPID_SSP_RUNS", "the directory of the SSP runs")
