"""``replay.html`` (``fopid_cosim::replay``) in a real browser: Debian's chromium, headless, driven
by playwright through ``executable_path``. The page's state is read back from ``window.replay``.

Input from the environment (set by ``tests/tests/python_suite.rs``; without it every test here
fails): ``FOPID_REPLAY_RUNS``, a directory with ``moving_obstacles/`` (the example with a bouncing
ball, a patrolling cart and a random walker; navigated on the sensed map, replans) and
``square_obstacles/`` (the main job's scenario), each simulated in-process with ``trajectory.csv``,
``summary.json``, ``navigation.json``, ``scenario.toml`` and ``replay.html``;
``FOPID_CHROMIUM``, the browser (``tests/python/setup-chromium`` installs it).

Truth: the trajectory's CSV (shortest round-trip decimals: Python's ``float`` gives the exact
doubles the run wrote, and so does the page's JSON), the plans of ``navigation.json``, and the
movers' motion tables of ``scenario.toml`` (a waypoint loop at constant speed, a constant
velocity before the first bounce) evaluated here with Python's own arithmetic.
"""

from __future__ import annotations

import bisect
import csv
import json
import pathlib
import time
import tomllib

import pytest
from PIL import Image
from playwright.sync_api import sync_playwright

from helpers import env_path
from replay_screenshot import HEIGHT, WIDTH, launch, screenshot

RUNS = ("moving_obstacles", "square_obstacles")


def run_dir(name: str) -> pathlib.Path:
    return env_path("FOPID_REPLAY_RUNS", "the directory of the replayed runs") / name


def csv_columns(path: pathlib.Path) -> dict[str, list[float]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[i]) for r in body] for i, name in enumerate(header)}


@pytest.fixture(scope="module")
def browser():
    chromium = str(env_path("FOPID_CHROMIUM", "Debian's chromium"))
    with sync_playwright() as p:
        b = launch(p, chromium)
        yield b
        b.close()


def open_page(browser, name: str):
    """The page of run ``name`` opened from disk, with the console errors, page errors and
    every request that is not to a file:// or data: URL collected."""
    page = browser.new_page(viewport={"width": WIDTH, "height": HEIGHT})
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on(
        "request",
        lambda r: None if r.url.startswith(("file://", "data:")) else problems.append(f"request {r.url}"),
    )
    page.goto((run_dir(name) / "replay.html").as_uri())
    page.wait_for_function("window.replay && window.replay.ready")
    return page, problems


@pytest.mark.parametrize("name", RUNS)
def test_the_page_loads_from_disk_without_errors_or_requests(browser, name):
    html = (run_dir(name) / "replay.html").read_text()
    assert "<script src" not in html and "<link rel=\"stylesheet\"" not in html
    started = time.perf_counter()
    page, problems = open_page(browser, name)
    loaded = time.perf_counter() - started
    state = page.evaluate("replay.state()")
    page.close()
    assert problems == [], problems
    assert state["t"] == 0.0 and state["plan_index"] == 0, state
    print(f"{name}: {len(html) / 1e6:.2f} MB loaded in {loaded:.2f} s")


@pytest.mark.parametrize("name", RUNS)
def test_seeking_shows_the_robot_at_the_pose_of_the_csv(browser, name):
    """At an embedded row the page's pose is the CSV's, bit for bit; between embedded rows it is
    the linear interpolation of the two neighbouring CSV rows (the documented rule), within
    1 mm of the CSV's own row there."""
    cols = csv_columns(run_dir(name) / "trajectory.csv")
    by_time = {t: i for i, t in enumerate(cols["time"])}
    page, problems = open_page(browser, name)
    shown = page.evaluate("replay.data.rows.time")
    assert set(shown) <= set(cols["time"]), "every embedded row is a row of the CSV"
    step = max(1, len(cols["time"]) // 30) | 1  # odd: rows on and off a stride of 2
    checked_between = 0
    for i in range(0, len(cols["time"]), step):
        t = cols["time"][i]
        s = page.evaluate("t => replay.seek(t)", t)
        k = bisect.bisect_right(shown, t) - 1
        if shown[k] == t:
            assert (s["x"], s["y"], s["theta"]) == (cols["x"][i], cols["y"][i], cols["theta"][i]), (t, s)
            assert s["row_time"] == t and s["exact_row"]
            continue
        a, b = by_time[shown[k]], by_time[shown[k + 1]]
        f = (t - cols["time"][a]) / (cols["time"][b] - cols["time"][a])
        for c in ("x", "y", "theta"):
            want = cols[c][a] + f * (cols[c][b] - cols[c][a])
            assert abs(s[c] - want) <= 1e-12 * max(1.0, abs(want)), (c, t, s[c], want)
            assert abs(s[c] - cols[c][i]) < 1e-3, (c, t, s[c], cols[c][i])
        checked_between += 1
    page.close()
    assert problems == [], problems
    stride = json.loads((run_dir(name) / "replay.html").read_text().split('id="replay-data">')[1].split("</script>")[0])["stride"]
    assert (checked_between > 0) == (stride > 1), (checked_between, stride)


@pytest.mark.parametrize("name", RUNS)
def test_each_replan_appears_at_its_recorded_time(browser, name):
    plans = json.loads((run_dir(name) / "navigation.json").read_text())["plans"]
    assert len(plans) >= 2, f"{name} replans"
    page, problems = open_page(browser, name)
    events = page.locator("#events li").all_inner_texts()
    for k, p in enumerate(plans):
        if k > 0:
            before = page.evaluate("t => replay.seek(t)", p["time"] - 1e-3)
            assert before["plan_index"] == k - 1, (k, p["time"], before)
        s = page.evaluate("t => replay.seek(t)", p["time"])
        assert (s["plan_index"], s["plan_time"], s["plan_reason"]) == (k, p["time"], p["reason"]), (k, s)
        assert s["replans"] == k
        label = f"t = {p['time']:.3f} s: " + ("first plan" if k == 0 else f"replan {k}")
        assert any(e.startswith(label) for e in events), (label, events)
    page.close()
    assert problems == [], problems


def test_the_movers_follow_their_motion_tables(browser):
    """The cart's waypoint loop from (0, 5.2) to (4, 5.2) at 0.2 m/s and the ball's constant
    velocity from its centre, before the ball's first bounce (the east wall at 18.3 s; the run
    ends earlier or the ball is checked only up to 18 s)."""
    scenario = tomllib.loads((run_dir("moving_obstacles") / "scenario.toml").read_text())
    obstacles = {o["name"]: o for o in scenario["world"]["obstacles"]}
    ball, cart = obstacles["ball"], obstacles["cart"]
    (bx, by), (vx, vy) = ball["center"], ball["motion"]["velocity"]
    (cx, cy), speed = cart["center"], cart["motion"]["speed"]
    (px, py) = cart["motion"]["points"][0]
    assert py == cy and px > cx, "the cart's first leg runs along +x"
    page, problems = open_page(browser, "moving_obstacles")
    shown = page.evaluate("replay.data.rows.time")
    times = [t for t in shown if t <= min(18.0, (px - cx) / speed)][:: max(1, len(shown) // 50)]
    assert len(times) > 10
    for t in times:
        movers = {m["name"]: m for m in page.evaluate("t => replay.seek(t)", t)["movers"]}
        assert abs(movers["cart"]["x"] - (cx + speed * t)) < 1e-9 and movers["cart"]["y"] == cy, (t, movers)
        assert abs(movers["ball"]["x"] - (bx + vx * t)) < 1e-9, (t, movers)
        assert abs(movers["ball"]["y"] - (by + vy * t)) < 1e-9, (t, movers)
    page.close()
    assert problems == [], problems


def test_play_advances_and_a_click_on_a_plot_seeks(browser):
    page, problems = open_page(browser, "square_obstacles")
    page.evaluate("replay.speed(8); replay.play()")
    page.wait_for_timeout(400)
    s = page.evaluate("replay.state()")
    page.evaluate("replay.pause()")
    assert s["playing"] and s["t"] > 0.5, s
    plot = page.locator(".plot canvas").first
    box = plot.bounding_box()
    # The plot's time axis runs from x = 46 px (its left margin) to its width less 4 px.
    page.mouse.click(box["x"] + 46 + 0.5 * (box["width"] - 50), box["y"] + box["height"] / 2)
    t = page.evaluate("replay.state().t")
    times = page.evaluate("replay.data.rows.time")
    middle = (times[0] + times[-1]) / 2
    assert abs(t - middle) < 0.01 * (times[-1] - times[0]), (t, middle)
    page.close()
    assert problems == [], problems


def test_a_screenshot_is_written(browser, tmp_path):
    """The README's picture, regenerated into this test's own folder (replay_screenshot.py)."""
    out = tmp_path / "replay.png"
    state = screenshot(browser, run_dir("square_obstacles") / "replay.html", out, at=40.0)
    assert state["t"] == 40.0
    with Image.open(out) as img:
        assert img.format == "PNG" and img.width == WIDTH and img.height >= HEIGHT, img.size
        colours = img.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 50, "a drawn page, not a blank one"
