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
                "wheel torque u, N·m",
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

/// One SVG element as the style tests read it: its name, attributes and text.
#[derive(Debug, Clone)]
struct El {
    name: String,
    attrs: BTreeMap<String, String>,
    text: String,
}

impl El {
    fn num(&self, key: &str) -> f64 {
        self.attrs[key].parse().unwrap()
    }

    /// The points of a polyline.
    fn points(&self) -> Vec<(f64, f64)> {
        self.attrs["points"]
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }

    /// stroke, stroke-width, opacity.
    fn stroke(&self) -> (String, String, String) {
        let a = |k: &str| self.attrs.get(k).cloned().unwrap_or_default();
        (a("stroke"), a("stroke-width"), a("opacity"))
    }
}

/// Every element of an SVG with its attributes (text elements with their trimmed text).
fn elements(path: &Path) -> Vec<El> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = Reader::from_str(&text);
    let mut out: Vec<El> = Vec::new();
    let mut open_text: Option<usize> = None;
    loop {
        let ev = reader.read_event().unwrap();
        let el = |e: &quick_xml::events::BytesStart<'_>| El {
            name: e.name().into_inner().to_owned(),
            attrs: e
                .attributes()
                .map(|a| {
                    let a = a.unwrap();
                    (a.key.into_inner().to_owned(), a.value.into_owned())
                })
                .collect(),
            text: String::new(),
        };
        match ev {
            Event::Start(e) => {
                let x = el(&e);
                if x.name == "text" {
                    open_text = Some(out.len());
                }
                out.push(x);
            }
            Event::Empty(e) => out.push(el(&e)),
            Event::Text(t) => {
                if let Some(i) = open_text {
                    out[i]
                        .text
                        .push_str(t.xml_content(quick_xml::XmlVersion::Implicit1_0).trim());
                }
            }
            Event::End(_) => open_text = None,
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// The text element whose text starts with `label`.
fn text_el<'a>(els: &'a [El], label: &str) -> &'a El {
    els.iter()
        .find(|e| e.name == "text" && e.text.starts_with(label))
        .unwrap_or_else(|| panic!("no text {label:?}"))
}

/// The legend swatch of the entry `label`: the polylines just left of its text (both kinds of
/// legend put a 26 px swatch 10 px left of the label, 6 to 8 px below its top).
fn swatch<'a>(els: &'a [El], label: &str) -> Vec<&'a El> {
    let t = text_el(els, label);
    let (tx, ty) = (t.num("x"), t.num("y"));
    els.iter()
        .filter(|e| e.name == "polyline")
        .filter(|e| {
            e.points()
                .iter()
                .all(|&(x, y)| x >= tx - 40.0 && x < tx && y >= ty && y <= ty + 16.0)
        })
        .collect()
}

/// The legend entry `label` is drawn in its series' style: the swatch's stroke colour, width
/// and opacity are those of polylines elsewhere in the picture, dashed (many two-point
/// pieces) exactly when the swatch is dashed (several pieces).
fn legend_matches_series(path: &Path, label: &str) {
    let els = elements(path);
    let sw = swatch(&els, label);
    assert!(
        !sw.is_empty(),
        "{}: no swatch for {label:?}",
        path.display()
    );
    let style = sw[0].stroke();
    assert!(
        sw.iter().all(|s| s.stroke() == style),
        "{label:?}: mixed swatch"
    );
    let series: Vec<&El> = els
        .iter()
        .filter(|e| e.name == "polyline" && e.stroke() == style)
        .filter(|e| !sw.iter().any(|s| std::ptr::eq(*s, *e)))
        .collect();
    let swatch_dashed = sw.len() > 1;
    // A dash across a vertex of the polyline has three points.
    let series_dashed = series.len() >= 3 && series.iter().all(|e| e.points().len() <= 3);
    let series_solid = series.iter().any(|e| e.points().len() > 3);
    assert!(
        if swatch_dashed {
            series_dashed
        } else {
            series_solid
        },
        "{}: legend {label:?} {style:?} ({} pieces) matches no series ({} polylines of that style)",
        path.display(),
        sw.len(),
        series.len()
    );
}

/// A built-in or example scenario's TOML with `duration` replaced, written into `dir`.
fn shortened(toml: &str, duration: f64, dir: &Path) -> String {
    let text: Vec<String> = toml
        .lines()
        .map(|l| {
            if l.starts_with("duration") {
                format!("duration = {duration:?}")
            } else {
                l.to_owned()
            }
        })
        .collect();
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text.join("\n")).unwrap();
    path.display().to_string()
}

#[test]
fn legend_symbols_have_their_series_line_styles() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    simulate_square_obstacles(dir, 30.0, true, &[]);
    std::fs::write(
        dir.join("convergence.csv"),
        "iteration,best,mean,pruned,completed,failed,steps_saved,evaluations\n\
         1,3.5,7.25,0,4,0,0,4\n2,0.5,2.0,2,2,0,20,8\n3,0.4,1.5,2,2,0,20,12\n\
         4,0.3,1.0,2,2,0,20,16\n5,0.2,0.9,2,2,0,20,20\n",
    )
    .unwrap();
    ok(&fopid(&["plot", "--dir", dir.to_str().unwrap()]));
    // The reference path is dashed, the replans faint and thin, the first plan opaque;
    // the safety level dashed and thin; the global best thicker than the mean.
    for label in [
        "reference path (waypoints)",
        "actual path",
        "replans (",
        "first plan (",
    ] {
        legend_matches_series(&dir.join("xy.svg"), label);
    }
    for label in [
        "nearest (all rays)",
        "front",
        "chassis radius + safety margin",
    ] {
        legend_matches_series(&dir.join("ranges.svg"), label);
    }
    for label in ["u_r (right)", "u_l (left)"] {
        legend_matches_series(&dir.join("torques.svg"), label);
    }
    for label in ["global best", "iteration mean"] {
        legend_matches_series(&dir.join("convergence.svg"), label);
    }
    // The reference path's swatch is dashed, the replans' at opacity 0.35.
    let els = elements(&dir.join("xy.svg"));
    assert!(swatch(&els, "reference path").len() > 1);
    assert_eq!(swatch(&els, "replans (")[0].stroke().2, "0.35");
    let els = elements(&dir.join("convergence.svg"));
    assert_eq!(swatch(&els, "global best")[0].stroke().1, "3");

    // The XY legend lies outside the plotting area: right of every point of the actual path
    // and of the x axis' last tick label.
    let els = elements(&dir.join("xy.svg"));
    let path_x = els
        .iter()
        .filter(|e| e.name == "polyline" && e.stroke().0 == "#1F77B4" && e.points().len() > 3)
        .flat_map(|e| e.points())
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let ticks_x = els
        .iter()
        .filter(|e| e.name == "text" && e.attrs.get("dy").map(String::as_str) == Some("0.76em"))
        .filter(|e| e.text.parse::<f64>().is_ok())
        .map(|e| e.num("x"))
        .fold(f64::NEG_INFINITY, f64::max);
    for label in ["actual path", "obstacles", "start", "contact points ("] {
        let x = text_el(&els, label).num("x");
        assert!(
            x - 40.0 > path_x && x - 40.0 > ticks_x,
            "legend {label:?} at x = {x}, path up to {path_x}, ticks up to {ticks_x}"
        );
    }
}

#[test]
fn log_axis_labels_are_plain_numbers_that_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    simulate_in_process("circular", &["--output-interval", "0.05"], dir);
    // Costs 0.5 to 7.25: the axis spans 0.5/1.5 to 7.25·1.5 = 0.333..10.875, one decade
    // and a bit: the ticks are 1, 2 and 5 times the powers of ten inside it.
    std::fs::write(
        dir.join("convergence.csv"),
        "iteration,best,mean,pruned,completed,failed,steps_saved,evaluations\n\
         1,3.5,7.25,0,4,0,0,4\n2,0.5,2.0,2,2,0,20,8\n",
    )
    .unwrap();
    ok(&fopid(&["plot", "--dir", dir.to_str().unwrap()]));
    let els = elements(&dir.join("convergence.svg"));
    let y_labels: Vec<&El> = els
        .iter()
        .filter(|e| {
            e.name == "text" && e.attrs.get("text-anchor").map(String::as_str) == Some("end")
        })
        .collect();
    let texts: Vec<&str> = y_labels.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(texts.len(), 5, "{texts:?}");
    for want in ["0.5", "1", "2", "5", "10"] {
        assert!(texts.contains(&want), "no tick {want:?} in {texts:?}");
    }
    for e in &y_labels {
        assert!(!e.text.contains('e'), "exponent label {:?}", e.text);
        // Right-aligned at x: the label (at most 0.7 em a character) starts inside the picture.
        let width = 0.7 * e.num("font-size") * e.text.chars().count() as f64;
        assert!(
            e.num("x") - width > 20.0,
            "{:?} clipped at x = {}",
            e.text,
            e.num("x")
        );
    }
}

#[test]
fn wheel_inputs_are_torques_without_a_motor_and_voltages_with_one() {
    let tmp = tempfile::tempdir().unwrap();
    let plain = tmp.path().join("plain");
    std::fs::create_dir(&plain).unwrap();
    simulate_square_obstacles(&plain, 2.0, true, &[]);
    ok(&fopid(&["plot", "--dir", plain.to_str().unwrap()]));
    let (_, texts, _) = parse_svg(&plain.join("torques.svg"));
    assert!(
        has(&texts, "Wheel torques") && has(&texts, "wheel torque u, N·m"),
        "{texts:?}"
    );
    assert!(!has(&texts, ", V"), "{texts:?}");

    let motor = tmp.path().join("motor");
    std::fs::create_dir(&motor).unwrap();
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/examples/square_motor.toml");
    let scen = shortened(&std::fs::read_to_string(example).unwrap(), 2.0, &motor);
    simulate_in_process(&scen, &[], &motor);
    // square_motor drives the paper's plant through DC motors: the inputs are voltages.
    ok(&fopid(&["plot", "--dir", motor.to_str().unwrap()]));
    let (_, texts, _) = parse_svg(&motor.join("torques.svg"));
    assert!(
        has(&texts, "Motor voltages") && has(&texts, "motor voltage u, V"),
        "{texts:?}"
    );
    assert!(!has(&texts, "torque") && !has(&texts, "N·m"), "{texts:?}");
}

#[test]
fn a_box_chassis_gets_its_own_range_levels_and_contact_wording() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let toml = fopid_robot::scenario::builtin("pillar_field_box")
        .unwrap()
        .toml;
    let scen = shortened(toml, 3.0, dir);
    simulate_in_process(&scen, &[], dir);
    ok(&fopid(&["plot", "--dir", dir.to_str().unwrap()]));
    let (_, texts, _) = parse_svg(&dir.join("ranges.svg"));
    // The scenario's box: half_length 0.255, half_width 0.215 m, safety margin 0.05 m:
    // inscribed 0.215 m, circumscribed √(0.255² + 0.215²) = 0.334 m.
    assert!(!has(&texts, "chassis radius"), "{texts:?}");
    assert!(has(&texts, "box inscribed distance 0.215 m"), "{texts:?}");
    assert!(
        has(&texts, "box circumscribed distance 0.334 m"),
        "{texts:?}"
    );
    legend_matches_series(&dir.join("ranges.svg"), "box inscribed distance");
    legend_matches_series(&dir.join("ranges.svg"), "box circumscribed distance");
    // The levels sit at 0.215 + 0.05 and 0.334 + 0.05 m: their dashes' y on the axis.
    let (_, xy_texts, _) = parse_svg(&dir.join("xy.svg"));
    assert!(
        !has(&xy_texts, "Enclosing disc within touch") && !has(&xy_texts, "contact points ("),
        "{xy_texts:?}"
    );
    // The count: runs of samples where the centre is within the half-diagonal + 1 mm of a
    // pillar (circle) or the arena's walls, counted here from the CSV.
    let t = fopid_cosim::plot::Trajectory::from_csv(
        &std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
        "trajectory.csv",
    )
    .unwrap();
    let s = fopid_robot::scenario::Scenario::load(&scen).unwrap();
    let w = s.world_description();
    let reach = 0.255f64.hypot(0.215) + rapier_world::TOUCH_TOLERANCE;
    let (mut runs, mut near) = (0, false);
    for (x, y) in t.x.iter().zip(&t.y) {
        let mut d = f64::INFINITY;
        for o in &w.obstacles {
            if let rapier_world::Obstacle::Circle { center, radius, .. } = o {
                d = d.min((x - center[0]).hypot(y - center[1]) - radius);
            }
        }
        if let Some(a) = &w.arena {
            d = d.min(
                (x - a.x_min)
                    .min(a.x_max - x)
                    .min(y - a.y_min)
                    .min(a.y_max - y),
            );
        }
        let now = d <= reach;
        runs += usize::from(now && !near);
        near = now;
    }
    // The legend wraps the label over several text elements (and the XML reader leaves out
    // the apostrophe's entity): compare the words.
    let words = |s: &str| -> String {
        s.replace('\'', "")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    let want = words(&format!(
        "{runs} times the box's enclosing disc came within touching distance of an obstacle \
         or wall (the box itself may not have touched)"
    ));
    let shown = words(&xy_texts.concat());
    assert!(shown.contains(&want), "{want:?} not in {shown:?}");
}

#[test]
fn plots_go_to_out_as_png_of_the_given_size() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    simulate_in_process("circular", &["--output-interval", "0.05"], dir);
    let out = dir.join("pictures");
    let (d, o) = (dir.to_str().unwrap(), out.to_str().unwrap());
    let run = fopid(&[
        "plot", "--dir", d, "--out", o, "--format", "png", "--size", "640x480",
    ]);
    ok(&run);
    assert!(!dir.join("xy.svg").exists() && !dir.join("xy.png").exists());
    for name in ["xy.png", "errors.png", "torques.png"] {
        let file = std::fs::File::open(out.join(name)).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (640, 480), "{name}");
        assert_eq!(info.color_type, png::ColorType::Rgba, "{name}");
        let px = &buf[..info.buffer_size()];
        // Not blank: the series colour #1F77B4 (31, 119, 180) of the actual path / u_r / e_v
        // is drawn, opaque.
        let blue = px
            .chunks(4)
            .filter(|p| p[0] == 31 && p[1] == 119 && p[2] == 180 && p[3] == 255)
            .count();
        assert!(blue > 100, "{name}: {blue} pixels of the series colour");
    }
    // Bad sizes name the flag; a missing directory says so.
    for bad in ["640", "0x480", "640xtall"] {
        let o = fopid(&["plot", "--dir", d, "--size", bad]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains("--size"), "{bad}: {e}");
    }
    let o = fopid(&["plot", "--dir", "no_such_results_dir"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no such directory: no_such_results_dir"), "{e}");
    assert!(!e.contains("summary.json"), "{e}");
}
