"""Fixtures of the FopidController.fmu interop suite (see helpers.py and README.md).

The FMU under test comes from the environment variable ``FOPID_FMU``; without it every test
fails. Skips are turned into failures: nothing in this suite may pass by not running.
"""

from __future__ import annotations

import os
import pathlib

import pytest

from helpers import FMU_ENV, LOGBOOK, Fopid, UnpackedFmu, unpack


@pytest.fixture(scope="session")
def fmu_path() -> pathlib.Path:
    """Path to FopidController.fmu from $FOPID_FMU (required; never skipped)."""
    value = os.environ.get(FMU_ENV)
    if not value:
        pytest.fail(f"environment variable {FMU_ENV} is not set: it must name FopidController.fmu "
                    "(cargo test -p fopid-tests --release --test python_suite sets it)")
    path = pathlib.Path(value)
    if not path.is_file():
        pytest.fail(f"{FMU_ENV}={value} is not a file")
    return path


@pytest.fixture(scope="session")
def fmu(fmu_path: pathlib.Path, tmp_path_factory: pytest.TempPathFactory) -> UnpackedFmu:
    """The FMU extracted once for the whole session."""
    return unpack(fmu_path, tmp_path_factory.mktemp("fmu"))


@pytest.fixture
def make_instance(fmu: UnpackedFmu):
    """Factory of Fopid instances, all freed at the end of the test."""
    made: list[Fopid] = []

    def factory(*args, **kwargs) -> Fopid:
        inst = Fopid(fmu, *args, **kwargs)
        made.append(inst)
        return inst

    yield factory
    for inst in made:
        inst.free()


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
    value = os.environ.get("FOPID_ROBOT_WORLD_FMU")
    if not value:
        pytest.fail("environment variable FOPID_ROBOT_WORLD_FMU is not set: it must name "
                    "RobotWorld.fmu (cargo test -p fopid-tests --release --test python_suite sets it)")
    path = pathlib.Path(value)
    if not path.is_file():
        pytest.fail(f"FOPID_ROBOT_WORLD_FMU={value} is not a file")
    return path
