//! Inputs too large for the machine are refused up front, with a message naming the key and
//! the limit: a world of 10⁶ obstacles, 10⁵ rays, a 10 km arena mapped at 1 cm, a run of
//! exact full-memory Grünwald–Letnikov past its sample limit, a trajectory too large to read
//! back, a zip bomb in an FMU or an SSP, and an SSD nested too deep or too large. Each refusal
//! is checked by its key, its number and its limit, all computed here from the input the test
//! builds (the limits are the crates' constants, documented with their memory measurements in
//! docs/robustness.md).
use std::io::Write;

use fopid_cosim::run_record::{RunRecord, RunRecordError};
use fopid_cosim::trajectory::{MAX_TRAJECTORY_BYTES, TooLarge};
use fopid_importer::{Fmu, ImportError, OpenOptions};
use fopid_robot::scenario::{Scenario, builtin};
use fopid_ssp::ssd::{MAX_SSD_BYTES, MAX_SSD_DEPTH, SystemStructure};
use rapier_world::{MAX_OBSTACLES, MAX_RAYS, Obstacle, WorldDescription, WorldError};

/// `square_obstacles` (a 4 m square path in an 8 m arena, rapier plant) with `extra` TOML
/// appended: later tables add to its world or replace nothing it has.
fn square_with(extra: &str) -> String {
    format!("{}\n{extra}", builtin("square_obstacles").unwrap().toml)
}

fn refusal(text: &str) -> String {
    Scenario::from_toml(text, "limits.toml")
        .expect_err("the scenario must be refused")
        .to_string()
}

fn assert_names(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "{p:?} missing from: {message}");
    }
}

#[test]
fn a_world_of_a_million_obstacles_is_refused_before_it_is_built() {
    // 10⁶ circles of radius 3 cm on a 10 cm grid, written as `[[world.obstacles]]` tables: the
    // TOML itself is over the 16 MiB input limit (each table is about 80 bytes).
    let mut extra = String::with_capacity(90_000_000);
    for k in 0..1_000_000u32 {
        let (i, j) = (k / 1000, k % 1000);
        extra += &format!(
            "[[world.obstacles]]\nshape = \"circle\"\ncenter = [{}, {}]\nradius = 0.03\n",
            10.0 + 0.1 * j as f64,
            10.0 + 0.1 * i as f64
        );
    }
    let text = square_with(&extra);
    let message = refusal(&text);
    assert_names(
        &message,
        &[
            &format!("{} bytes", text.len()),
            "the limit of 16777216 bytes",
        ],
    );
}

#[test]
fn a_world_over_the_obstacle_limit_names_the_count_and_the_limit() {
    let circle =
        |k: usize| Obstacle::circle([0.1 * (k % 1000) as f64, 0.1 * (k / 1000) as f64], 0.03);
    let mut world = WorldDescription {
        obstacles: (0..MAX_OBSTACLES).map(circle).collect(),
        ..WorldDescription::default()
    };
    world
        .validate_numbers()
        .expect("exactly the limit is accepted");
    world.obstacles.push(circle(MAX_OBSTACLES));
    let err = world.validate_numbers().unwrap_err();
    assert!(
        matches!(err, WorldError::TooMany { field: "obstacles", count, limit, .. }
            if count == MAX_OBSTACLES + 1 && limit == MAX_OBSTACLES),
        "{err}"
    );
    assert_names(&err.to_string(), &["obstacles = 100001", "limit of 100000"]);
}

#[test]
fn a_hundred_thousand_rays_are_refused_naming_sensors_count() {
    let message = refusal(&square_with("").replace("count = 36", "count = 100000"));
    assert_names(
        &message,
        &["sensors.count = 100000", &format!("limit of {MAX_RAYS}")],
    );
    // The FMUs' range signals are the same limit (one constant).
    assert_eq!(fopid_robot::fmu_models::signals::MAX_RAYS, MAX_RAYS);
}

#[test]
fn a_ten_kilometre_arena_at_one_centimetre_is_refused_naming_the_resolution() {
    let text = square_with("[navigation]\nresolution = 0.01\n")
        .replace("x_min = -2.0", "x_min = -5000.0")
        .replace("y_min = -2.0", "y_min = -5000.0")
        .replace("x_max = 6.0", "x_max = 5000.0")
        .replace("y_max = 6.0", "y_max = 5000.0");
    let message = refusal(&text);
    // The map covers the arena grown by its 0.1 m walls: 10 000.2 m, 1 000 020 cells a side.
    assert_names(
        &message,
        &[
            "[navigation] map grid",
            "1000020 × 1000020 cells of 0.01 m",
            "limit of 20000000 cells",
            "[navigation] resolution",
        ],
    );
}

#[test]
fn exact_full_memory_grunwald_letnikov_is_refused_past_its_sample_limit() {
    // method 1 with the default memory_length = 0 at Ts = 1 ms: 10 001 s are 1.0001·10⁷
    // samples, past the 10⁷ limit; 10 000 s are exactly at it.
    let gl = |duration: &str| {
        square_with("")
            .replace("duration = 200.0", &format!("duration = {duration}"))
            .replace("method = 2", "method = 1")
    };
    let message = refusal(&gl("10001.0"));
    assert_names(
        &message,
        &[
            "[velocity] method = 1 with memory_length = 0",
            "1.0001e7 samples",
            "limit of 1e7",
        ],
    );
    Scenario::from_toml(&gl("10000.0"), "at_limit.toml").expect("10⁷ samples are accepted");
}

#[test]
fn a_trajectory_over_the_read_back_limit_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    // A sparse file one byte over the limit: its size is known without writing it.
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(MAX_TRAJECTORY_BYTES + 1).unwrap();
    let err = RunRecord::read(dir.path()).unwrap_err();
    assert!(
        matches!(&err, RunRecordError::TooLarge(TooLarge { bytes, .. }) if *bytes == MAX_TRAJECTORY_BYTES + 1),
        "{err}"
    );
    assert_names(&err.to_string(), &["536870913 bytes", "--output-interval"]);
}

/// A zip of one deflated entry `name` of `size` zero bytes, written in 1 MiB pieces.
fn zip_of_zeros(path: &std::path::Path, name: &str, size: usize) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(size as u64 >= u32::MAX as u64);
    zip.start_file(name, options).unwrap();
    let block = vec![0u8; 1 << 20];
    for _ in 0..size >> 20 {
        zip.write_all(&block).unwrap();
    }
    zip.finish().unwrap();
}

#[test]
fn a_zip_bomb_is_refused_by_its_ratio_before_anything_is_unpacked() {
    let dir = tempfile::tempdir().unwrap();
    let unpack = dir.path().join("unpack");
    std::fs::create_dir(&unpack).unwrap();
    // 64 MiB of zeros deflate about 1000:1 (deflate's longest match is 258 bytes per ~2-bit
    // code), far past the default limit of 100:1. docs/robustness.md gives the 2 GB case.
    let bomb = dir.path().join("bomb.fmu");
    zip_of_zeros(&bomb, "resources/zeros.bin", 64 << 20);
    let options = OpenOptions {
        unpack_parent: Some(unpack.clone()),
        ..OpenOptions::default()
    };
    let Err(err) = Fmu::open_with(&bomb, &options) else {
        panic!("the zip bomb was opened as an FMU")
    };
    assert!(
        matches!(&err, ImportError::CompressionRatio { entry, limit: 100, .. } if entry == "resources/zeros.bin"),
        "{err}"
    );
    assert_names(&err.to_string(), &["zip bomb", "100 times"]);
    // The same archive as an SSP: refused by the same check, nothing left unpacked.
    let ssp = dir.path().join("bomb.ssp");
    std::fs::copy(&bomb, &ssp).unwrap();
    let Err(err) = fopid_ssp::System::open_in(&ssp, &unpack) else {
        panic!("the zip bomb was opened as an SSP")
    };
    let err = err.to_string();
    assert_names(&err, &["zip bomb"]);
    assert_eq!(
        std::fs::read_dir(&unpack).unwrap().count(),
        0,
        "left unpacked"
    );
}

#[test]
fn an_ssd_nested_too_deep_or_too_large_is_refused() {
    // 10⁵ nested elements: the parser stops at the 65th level, before the tree (whose drop
    // recurses once a level) could exhaust the stack.
    let depth = 100_000;
    let deep = format!(
        "<SystemStructureDescription>{}{}</SystemStructureDescription>",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    );
    let err = SystemStructure::parse(&deep).unwrap_err().to_string();
    assert_names(
        &err,
        &[&format!("deeper than the limit of {MAX_SSD_DEPTH} levels")],
    );
    // A comment that takes the text one byte past 64 MiB.
    let head = "<SystemStructureDescription><!--";
    let tail = "--></SystemStructureDescription>";
    let huge = format!(
        "{head}{}{tail}",
        "x".repeat(MAX_SSD_BYTES + 1 - head.len() - tail.len())
    );
    let err = SystemStructure::parse(&huge).unwrap_err().to_string();
    assert_names(&err, &["67108865 bytes", "limit of 67108864 bytes"]);
}
