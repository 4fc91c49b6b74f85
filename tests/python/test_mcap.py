"""``run.mcap`` (``fopid export --mcap DIR``) read by the ``mcap`` package, the MCAP project's own
Python reader: every channel read back, each with Foxglove's schema name and JSON encodings, and
the messages equal to the results directory they came from.

Input from the environment (set by ``tests/tests/python_suite.rs``; without it every test here
fails): ``FOPID_MCAP_RUNS``, a directory with ``box_on_path/``, the built-in ``box_on_path``
(the rapier world, 36 range rays, navigated, a disc chassis) simulated with ``trajectory.csv``,
``summary.json``, ``navigation.json`` and ``scenario.toml``, then exported to ``run.mcap``.

Truth: the CSV's decimals are shortest round-trip texts, so Python's ``float`` gives back the
exact doubles the run wrote, and the JSON numbers of the messages must be the same doubles; the
pose's heading is a unit quaternion about z, (0, 0, sin θ/2, cos θ/2) (Foxglove's convention),
computed here with Python's own math to the last bit or so; the log time is t in ns.
"""

from __future__ import annotations

import base64
import csv
import json
import math
import pathlib
import tomllib
from fractions import Fraction
from functools import cache

from mcap.reader import make_reader

from helpers import env_path

# The topics and their Foxglove schema names (Foxglove's well-known schemas; /signals is ours).
SCHEMAS = {
    "/robot/pose": "foxglove.FrameTransform",
    "/world": "foxglove.SceneUpdate",
    "/scan": "foxglove.LaserScan",
    "/plan": "foxglove.SceneUpdate",
    "/map": "foxglove.Grid",
    "/signals": "fopid.Signals",
}


def run() -> pathlib.Path:
    return env_path("FOPID_MCAP_RUNS", "the directory of the exported runs") / "box_on_path"


def csv_columns(path: pathlib.Path) -> dict[str, list[float]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[i]) for r in body] for i, name in enumerate(header)}


@cache
def messages() -> dict[str, list[tuple[int, dict]]]:
    """Every message by topic: (log time, JSON body), each channel's encodings checked."""
    by_topic: dict[str, list[tuple[int, dict]]] = {}
    with (run() / "run.mcap").open("rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert channel.message_encoding == "json", channel.topic
            assert schema.encoding == "jsonschema", channel.topic
            assert schema.name == SCHEMAS[channel.topic], (channel.topic, schema.name)
            assert json.loads(schema.data)["title"] == schema.name
            assert message.publish_time == message.log_time
            by_topic.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return by_topic


def at_time(log_time: int, t: float) -> bool:
    """log_time is t in ns, rounded to the nearest (exact rational arithmetic)."""
    return abs(Fraction(log_time) - Fraction(t) * 10**9) <= Fraction(1, 2)


def stamp(message: dict) -> int:
    return message["timestamp"]["sec"] * 10**9 + message["timestamp"]["nsec"]


def test_every_channel_reads_back_with_its_schema():
    with (run() / "run.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert topics == SCHEMAS
    counts = summary.statistics.channel_message_counts
    by_topic = messages()
    for cid, channel in summary.channels.items():
        assert counts[cid] == len(by_topic[channel.topic]), channel.topic


def test_poses_are_the_trajectory_at_its_times():
    traj = csv_columns(run() / "trajectory.csv")
    poses = messages()["/robot/pose"]
    assert len(poses) == len(traj["time"]) > 1000
    for n, (log_time, m) in enumerate(poses):
        t, x, y, theta = (traj[k][n] for k in ("time", "x", "y", "theta"))
        assert at_time(log_time, t), (n, log_time, t)
        assert stamp(m) == log_time
        assert (m["parent_frame_id"], m["child_frame_id"]) == ("world", "base_link")
        assert m["translation"] == {"x": x, "y": y, "z": 0.0}, n
        q = m["rotation"]
        assert q["x"] == 0.0 and q["y"] == 0.0
        assert math.isclose(q["z"], math.sin(theta / 2), rel_tol=0, abs_tol=2 * math.ulp(1.0)), n
        assert math.isclose(q["w"], math.cos(theta / 2), rel_tol=0, abs_tol=2 * math.ulp(1.0)), n


def test_scans_and_signals_are_the_rows():
    traj = csv_columns(run() / "trajectory.csv")
    scenario = tomllib.loads((run() / "scenario.toml").read_text())
    sensors = scenario["world"]["sensors"]
    by_topic = messages()
    rays = [k for k in traj if k.startswith("range_")]
    assert len(rays) == sensors["count"] == 36
    scans, signals = by_topic["/scan"], by_topic["/signals"]
    assert len(scans) == len(signals) == len(traj["time"])
    for n, ((ts, scan), (tg, sig)) in enumerate(zip(scans, signals)):
        assert ts == tg and at_time(ts, traj["time"][n])
        assert scan["frame_id"] == "base_link"
        # ray i at −fov/2 + i·fov/(count−1): evenly spread from start to end
        assert (scan["start_angle"], scan["end_angle"]) == (-sensors["fov"] / 2, sensors["fov"] / 2)
        assert scan["ranges"] == [traj[r][n] for r in rays], n
        assert {k: v for k, v in sig.items() if k != "timestamp"} == {
            k: traj[k][n] for k in traj if not k.startswith("range_")
        }, n


def test_plans_scene_and_map_are_the_results_directory():
    nav = json.loads((run() / "navigation.json").read_text())
    scenario = tomllib.loads((run() / "scenario.toml").read_text())
    by_topic = messages()
    plans = by_topic["/plan"]
    assert len(plans) == len(nav["plans"]) > 1
    for (log_time, m), p in zip(plans, nav["plans"]):
        assert at_time(log_time, p["time"])
        (entity,) = m["entities"]
        points = entity["lines"][0]["points"]
        assert [[q["x"], q["y"]] for q in points] == p["points"]
        assert {kv["key"]: kv["value"] for kv in entity["metadata"]}["reason"] == p["reason"]
    ((_, world),) = by_topic["/world"]
    entities = {e["id"]: e for e in world["entities"]}
    (box,) = scenario["world"]["obstacles"]
    cube = entities["obstacle/" + box["name"]]["cubes"][0]
    assert [cube["pose"]["position"][k] for k in "xy"] == box["center"]
    assert [cube["size"][k] for k in "xy"] == [2 * h for h in box["half_extents"]]
    robot = entities["robot"]
    assert robot["frame_id"] == "base_link" and robot["frame_locked"]
    assert len(robot["cylinders"]) == 1, "the default chassis is a disc"
    ((map_time, grid),) = by_topic["/map"]
    assert map_time == by_topic["/robot/pose"][-1][0], "the final map at the last row"
    r = nav["final_map"]["resolution"]
    assert grid["cell_size"] == {"x": r, "y": r}
    data = base64.b64decode(grid["data"])
    columns = grid["column_count"]
    assert len(data) % columns == 0 and grid["fields"] == [{"name": "occupied", "offset": 0, "type": 1}]
    origin = grid["pose"]["position"]
    cells = sorted(
        (origin["x"] + (k % columns + 0.5) * r, origin["y"] + (k // columns + 0.5) * r)
        for k, v in enumerate(data) if v
    )
    want = sorted(tuple(c) for c in nav["final_map"]["occupied"])
    assert len(cells) == len(want) > 0
    assert all(math.dist(a, b) < 1e-9 for a, b in zip(cells, want))
