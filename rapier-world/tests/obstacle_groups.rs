//! The compact form of `[[world.obstacles]]` (`centers = [[x, y], …]`, `obstacle_groups`):
//! the truth is the long form the documentation says it stands for, one entry per centre
//! named `name[k]`, written out by hand here.
use rapier_world::{Environment, Obstacle};

fn parse(text: &str) -> Result<Environment, String> {
    toml::from_str::<Environment>(text).map_err(|e| e.to_string())
}

/// Three pillars and two crates in the compact form, between two single obstacles, read as
/// the seven single obstacles in the same order (built here one by one).
#[test]
fn the_compact_form_reads_as_one_entry_per_centre_in_order() {
    // The inline-array form of [[obstacles]] (the same TOML).
    let compact = r#"obstacles = [
    { shape = "circle", name = "first", center = [0.0, 3.0], radius = 0.5 },
    { shape = "circle", name = "pillar", radius = 0.15, centers = [[1.0, 2.0], [3.0, 1.0], [2.5, -1.0]] },
    { shape = "box", half_extents = [0.3, 0.2], angle = 0.4, centers = [[-2.0, 0.0], [-3.0, 1.5]] },
]"#;
    let expected = vec![
        Obstacle::circle([0.0, 3.0], 0.5).named("first"),
        Obstacle::circle([1.0, 2.0], 0.15).named("pillar[0]"),
        Obstacle::circle([3.0, 1.0], 0.15).named("pillar[1]"),
        Obstacle::circle([2.5, -1.0], 0.15).named("pillar[2]"),
        Obstacle::rectangle([-2.0, 0.0], [0.3, 0.2], 0.4),
        Obstacle::rectangle([-3.0, 1.5], [0.3, 0.2], 0.4),
    ];
    let a = parse(compact).unwrap();
    assert_eq!(a.obstacles, expected);
    // Unnamed entries keep the index name of where they end up.
    assert_eq!(a.obstacles[4].display_name(4), "obstacle[4]");
    // Written back, the scenario holds the single form, which reads back the same.
    let written = toml::to_string(&a).unwrap();
    assert!(!written.contains("centers"), "{written}");
    assert_eq!(parse(&written).unwrap(), a);
}

/// A moving group: every member carries the shared motion.
#[test]
fn a_shared_motion_goes_to_every_member() {
    let e = parse(
        r#"
[[obstacles]]
shape = "circle"
name = "ball"
radius = 0.2
centers = [[1.0, 0.0], [2.0, 0.0]]
motion = { kind = "constant_velocity", velocity = [0.0, 0.3] }
"#,
    )
    .unwrap();
    assert_eq!(e.obstacles.len(), 2);
    assert!(e.obstacles.iter().all(|o| o.motion().is_some()));
}

/// Each mistake is refused naming the entry and what is wrong.
#[test]
fn a_bad_compact_entry_is_refused_naming_it_and_the_key() {
    let cases: [(&str, &[&str]); 6] = [
        (
            "shape = \"polygon\"\nvertices = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]\ncenters = [[1.0, 1.0]]",
            &[
                "obstacles[0]",
                "`centers` is for shape = \"circle\" or \"box\"",
                "\"polygon\"",
            ],
        ),
        (
            "shape = \"circle\"\nname = \"p\"\nradius = 0.1\ncenter = [0.0, 0.0]\ncenters = [[1.0, 1.0]]",
            &["obstacles[0] (p)", "either `center`", "not both"],
        ),
        (
            "shape = \"circle\"\nradius = 0.1\ncenters = []",
            &["obstacles[0]", "`centers` is empty"],
        ),
        (
            "shape = \"circle\"\nradius = 0.1\ncenters = [[1.0, 1.0], [2.0]]",
            &["obstacles[0]", "`centers` must be a list of [x, y] pairs"],
        ),
        (
            "shape = \"circle\"\nname = \"p\"\ncenters = [[1.0, 1.0]]",
            &["obstacles[0] (p)", "centers[0]", "missing field `radius`"],
        ),
        (
            "shape = \"box\"\nhalf_extents = [0.1, 0.1]\nsize = 2\ncenters = [[1.0, 1.0]]",
            &["obstacles[0]", "centers[0]", "unknown field `size`"],
        ),
    ];
    for (entry, expected) in cases {
        let text = format!("[[obstacles]]\n{entry}\n");
        let e = parse(&text).expect_err(&text);
        for part in expected {
            assert!(e.contains(part), "{text}\nerror: {e}\nmissing: {part}");
        }
    }
}

/// A single entry's error still names its key, now with the entry.
#[test]
fn a_single_entry_error_names_the_entry_and_the_key() {
    let e = parse("[[obstacles]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 0.2\n\n[[obstacles]]\nshape = \"circle\"\nname = \"q\"\ncenter = [1.0, 0.0]\n").unwrap_err();
    assert!(
        e.contains("obstacles[1] (q)") && e.contains("missing field `radius`"),
        "{e}"
    );
}
