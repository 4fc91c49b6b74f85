//! The SVG plots (`fopid plot`, `fopid_cosim::plot`): well-formed XML with the expected series and
//! labels, contact points that agree with the physics engine's collision events, no font
//! lookup, and a PNG rendering when `rsvg-convert` is installed.
use crate::common;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use quick_xml::Reader;
use quick_xml::events::Event;

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Parses an SVG completely; returns the root element name, the texts of every `<text>`
/// element, and element counts by name. Panics on malformed XML or unbalanced tags.
fn parse_svg(path: &Path) -> (String, Vec<String>, BTreeMap<String, usize>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = Reader::from_str(&text);
    let (mut root, mut texts, mut counts) = (None, Vec::new(), BTreeMap::new());
    let mut stack: Vec<String> = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                let name = e.name().into_inner().to_owned();
                root.get_or_insert_with(|| name.clone());
                *counts.entry(name.clone()).or_insert(0) += 1;
                stack.push(name);
            }
            Ok(Event::Empty(e)) => {
                let name = e.name().into_inner().to_owned();
                root.get_or_insert_with(|| name.clone());
                *counts.entry(name).or_insert(0) += 1;
            }
            Ok(Event::End(e)) => {
                let name = e.name().into_inner().to_owned();
                assert_eq!(
                    stack.pop().as_deref(),
                    Some(name.as_str()),
                    "{}",
                    path.display()
                );
            }
            Ok(Event::Text(t)) => {
                if stack.last().map(String::as_str) == Some("text") {
                    texts.push(
                        t.xml_content(quick_xml::XmlVersion::Implicit1_0)
                            .into_owned(),
                    );
                }
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("{}: malformed XML: {e}", path.display()),
        }
    }
    assert!(stack.is_empty(), "{}: unclosed {stack:?}", path.display());
    (root.unwrap_or_default(), texts, counts)
}

fn has(texts: &[String], label: &str) -> bool {
    texts.iter().any(|t| t.contains(label))
}

/// The built-in square_obstacles scenario, shortened to `duration` s, optionally without its
/// avoidance layer (then the robot drives straight into the circle at (2, 0.1)).
fn scenario(dir: &Path, duration: f64, avoidance: bool) -> String {
    let text = fopid_robot::scenario::builtin("square_obstacles")
        .unwrap()
        .toml;
    let mut out = Vec::new();
    let mut skip = false;
    for l in text.lines() {
        if l.starts_with('[') {
            skip = !avoidance && l.trim() == "[avoidance]";
        }
        if skip {
            continue;
        }
        if l.starts_with("duration") {
            out.push(format!("duration = {duration:?}"));
        } else {
            out.push(l.to_owned());
        }
    }
    let path = dir.join("scenario.toml");
    std::fs::write(&path, out.join("\n")).unwrap();
    path.display().to_string()
}

/// `fopid args` without any font configuration: the plots must not need one.
fn fopid(args: &[&str]) -> std::process::Output {
    common::fopid_command(args)
        .env("FONTCONFIG_FILE", "/nonexistent/fonts.conf")
        .env("FONTCONFIG_PATH", "/nonexistent")
        .env("XDG_DATA_DIRS", "/nonexistent")
        .output()
        .expect("fopid runs")
}

/// `fopid simulate --scenario SCENARIO --in-process EXTRA… --out DIR`, without fonts, required
/// to succeed.
fn simulate_in_process(scenario: &str, extra: &[&str], dir: &Path) {
    let mut extra = extra.to_vec();
    extra.insert(0, "--in-process");
    ok(&fopid(&common::simulate_args(scenario, &extra, dir)));
}

/// Writes [`scenario`] into `dir` and runs it there in process (see [`simulate_in_process`]);
/// returns the scenario file.
fn simulate_square_obstacles(dir: &Path, duration: f64, avoidance: bool, extra: &[&str]) -> String {
    let scen = scenario(dir, duration, avoidance);
    simulate_in_process(&scen, extra, dir);
    scen
}

#[test]
fn every_plot_is_well_formed_svg_with_its_series_and_labels() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    simulate_square_obstacles(dir, 30.0, true, &["--output-interval", "0.01"]);
    let d = dir.to_str().unwrap();
    // A convergence file in the tuner's format (with an infinite best and an empty mean).
    std::fs::write(
        dir.join("convergence.csv"),
        "iteration,best,mean,pruned,completed,failed,steps_saved,evaluations\n\
         1,inf,,0,0,4,0,4\n2,3.5,7.25,1,2,1,10,8\n3,0.5,2.0,2,2,0,20,12\n",
    )
    .unwrap();
    let o = fopid(&["plot", "--dir", d]);
    ok(&o);
    let listed = String::from_utf8_lossy(&o.stdout);
    let expect: [(&str, &[&str]); 5] = [
        (
            "xy.svg",
            &[
                "Path - square_obstacles",
                "x, m",
                "y, m",
                "reference path (waypoints)",
                "actual path",
                "obstacles",
                "arena walls",
                "start",
                "goal (within 0.1 m)",
                "contact points (0)",
            ],
        ),
        (
            "errors.svg",
            &[
                "e_v, m/s",
                "e_θ, rad",
                "time, s",
                "Velocity error",
                "Azimuth error",
            ],
        ),
        (
            "torques.svg",
            &[
                "Wheel torques",
                "u_r (right)",
                "u_l (left)",
                "wheel input u, N·m",
                "time, s",
            ],
        ),
        (
            "ranges.svg",
            &[
                "Range readings",
                "nearest (all rays)",
                "front",
                "left (+90°)",
                "right (-90°)",
                "chassis radius + safety margin",
                "range, m",
            ],
        ),
        (
            "convergence.svg",
            &[
                "PSO convergence",
                "global best",
                "iteration mean",
                "iteration",
                "log scale",
            ],
        ),
    ];
    for (file, labels) in expect {
        let path = dir.join(file);
        assert!(listed.contains(file), "fopid plot lists {file}: {listed}");
        let (root, texts, counts) = parse_svg(&path);
        assert_eq!(root, "svg", "{file}");
        for l in labels {
            assert!(has(&texts, l), "{file}: no text {l:?} in {texts:?}");
        }
        assert!(
            counts.get("polyline").copied().unwrap_or(0) >= 1,
            "{file}: no line series: {counts:?}"
        );
    }
    // The obstacles are polygons (circle, box, triangle); the start a triangle marker.
    let (_, _, counts) = parse_svg(&dir.join("xy.svg"));
    assert!(
        counts.get("polygon").copied().unwrap_or(0) >= 3,
        "{counts:?}"
    );
}

#[test]
fn contact_points_agree_with_the_physics_engines_collision_events() {
    // Without avoidance the robot drives along y = 0 into the circle (centre (2, 0.1),
    // radius 0.3): rapier raises a collision event; the plot finds the contact by geometry
    // (chassis disc radius 0.42 m touching the obstacle), independently of rapier.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let scen = simulate_square_obstacles(dir, 12.0, false, &[]);
    let d = dir.to_str().unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let collisions = summary["collisions"].as_u64().unwrap();
    assert!(collisions >= 1, "the robot hits the circle: {summary}");
    assert_eq!(summary["first_collision"]["obstacle"], "circle");
    ok(&fopid(&["plot", "--dir", d, "--scenario", &scen]));
    let (_, texts, _) = parse_svg(&dir.join("xy.svg"));
    let label = texts
        .iter()
        .find(|t| t.contains("contact points ("))
        .unwrap_or_else(|| panic!("a contact legend entry in {texts:?}"));
    let n: u64 = label
        .trim()
        .trim_start_matches("contact points (")
        .trim_end_matches(')')
        .parse()
        .unwrap();
    // Pushing against the circle, the contact chatters: rapier counts every collision start
    // of its contact manifold, the plot every run of samples within 1 mm; both see contact.
    assert!(
        n >= 1,
        "geometric contacts {n}, rapier collision-start events {collisions}"
    );
    eprintln!("contacts: geometric {n}, rapier collision-start events {collisions}");

    // The first contact point, from the same geometry on the CSV, lies where the chassis
    // disc touches the circle: 0.3 + 0.42 m from its centre.
    let t = fopid_cosim::plot::Trajectory::from_csv(
        &std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
        "trajectory.csv",
    )
    .unwrap();
    let s = fopid_robot::scenario::Scenario::load(&scen).unwrap();
    let scene = fopid_cosim::plot::Scene::from_scenario(&s);
    let p = scene.contact_points(&t.x, &t.y, 1e-3)[0];
    let d = (p[0] - 2.0).hypot(p[1] - 0.1);
    assert!((d - 0.72).abs() < 2e-3, "first contact at distance {d}");
    // …and at the time rapier raised its first collision event (within 5 ms).
    let k = t.x.iter().position(|&x| x == p[0]).unwrap();
    let rapier_t = summary["first_collision"]["time"].as_f64().unwrap();
    assert!(
        (t.time[k] - rapier_t).abs() <= 5e-3,
        "geometric first contact at t = {} s, rapier's at {rapier_t} s",
        t.time[k]
    );
}

#[test]
fn plots_need_no_font_library_and_render_to_png() {
    // Nothing font-related is linked (plotters is built without ttf/font-kit/ab_glyph).
    if let Ok(o) = Command::new("ldd")
        .arg(env!("CARGO_BIN_EXE_fopid"))
        .output()
    {
        let libs = String::from_utf8_lossy(&o.stdout).to_lowercase();
        for lib in ["fontconfig", "freetype"] {
            assert!(!libs.contains(lib), "fopid links {lib}: {libs}");
        }
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let d = dir.to_str().unwrap();
    simulate_in_process("circular", &["--output-interval", "0.05"], dir);
    ok(&fopid(&["plot", "--dir", d]));
    let (_, texts, _) = parse_svg(&dir.join("xy.svg"));
    assert!(has(&texts, "reference path (ideal robot)"), "{texts:?}");
    assert!(
        !dir.join("ranges.svg").exists(),
        "the paper's plant has no range sensors"
    );
    match Command::new("rsvg-convert")
        .args(["-o"])
        .arg(dir.join("xy.png"))
        .arg(dir.join("xy.svg"))
        .output()
    {
        Ok(o) if o.status.success() => {
            let png = std::fs::read(dir.join("xy.png")).unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
            // IHDR: width and height as in the SVG (960 × 720).
            let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
            let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
            assert_eq!((w, h), (960, 720));
        }
        _ => eprintln!("rsvg-convert not available: PNG rendering not checked"),
    }
}

#[test]
fn bad_plot_input_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().to_str().unwrap();
    let o = fopid(&["plot", "--dir", d, "--scenario", "circular"]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("trajectory.csv"), "{e}");
    std::fs::write(tmp.path().join("trajectory.csv"), "time,x\n0,1\n").unwrap();
    let o = fopid(&["plot", "--dir", d, "--scenario", "circular"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("no column \"y\""), "{e}");
    let o = fopid(&["plot", "--dir", d]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("--scenario"), "{e}");
}
