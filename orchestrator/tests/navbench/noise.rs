//! The noisy variant (`fopid navbench --noise`): every run's sensors carry the task's noise
//! (σ = 0.03 m, 2 % dropouts, 1 % spurious returns) with a seed of its own world; without it
//! the scenarios, the JSON and the Markdown are those of exact sensors; a noisy run replays
//! bit for bit; bad noise is refused naming the key.

use fopid_navigation::MapSource;
use fopid_robot::scenario::Scenario;
use fopid_studies::navbench::{
    self, NavbenchReport, NavbenchRequest, RobotClass, SensorNoise, Tier, report,
};

use super::worlds;

fn noisy() -> NavbenchRequest {
    NavbenchRequest {
        noise: Some(SensorNoise::NOISY),
        ..NavbenchRequest::default()
    }
}

#[test]
fn the_noisy_variant_puts_the_task_noise_on_every_run_seeded_per_world() {
    // The figures of the task.
    assert_eq!(
        SensorNoise::NOISY,
        SensorNoise {
            std: 0.03,
            dropout: 0.02,
            spurious: 0.01
        }
    );
    assert_eq!(
        SensorNoise::NOISY.to_string(),
        "σ = 0.03 m, 2 % dropouts, 1 % spurious returns per ray and scan"
    );
    let exact = navbench::template_for(&NavbenchRequest::default()).unwrap();
    let noisy_template = navbench::template_for(&noisy()).unwrap();
    let ws = worlds(&RobotClass::ALL, 3, 2);
    let mut seeds = Vec::new();
    for w in &ws {
        let plain = navbench::scenario_for(w, MapSource::Sensed, &exact).unwrap();
        let s = navbench::scenario_for(w, MapSource::Sensed, &noisy_template).unwrap();
        let class = w.class.sensors();
        // Exact runs keep the class's sensors as they were: no noise, seed 0.
        assert_eq!(plain.world_description().sensors, class, "{}", w.id);
        let sensors = s.world_description().sensors;
        assert_eq!(
            (sensors.noise_std, sensors.dropout, sensors.spurious),
            (0.03, 0.02, 0.01),
            "{}",
            w.id
        );
        // Everything else is the exact run's.
        let mut back = sensors;
        (back.noise_std, back.dropout, back.spurious, back.seed) = (0.0, 0.0, 0.0, 0);
        assert_eq!(back, class, "{}", w.id);
        let mut rest = s.clone();
        rest.world.as_mut().unwrap().sensors = class;
        assert_eq!(rest, plain, "{}", w.id);
        seeds.push(sensors.seed);
        // The written scenario carries the noise and replays it; an exact one has no rates.
        let text = s.to_toml().unwrap();
        assert!(text.contains("dropout = 0.02") && text.contains("spurious = 0.01"));
        assert!(!plain.to_toml().unwrap().contains("dropout"));
        let back: Scenario = toml::from_str(&text).unwrap();
        assert_eq!(back.world_description().sensors, sensors, "{}", w.id);
    }
    // A seed of its own for each of the 2 × 8 × 2 worlds, the same for the same world.
    let mut distinct = seeds.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!((seeds.len(), distinct.len()), (32, 32));
    let again = worlds(&RobotClass::ALL, 3, 2);
    for (w, seed) in again.iter().zip(&seeds) {
        let s = navbench::scenario_for(w, MapSource::Sensed, &noisy_template).unwrap();
        assert_eq!(s.world_description().sensors.seed, *seed);
    }
}

#[test]
fn bad_noise_is_refused_naming_the_key() {
    for (noise, key) in [
        (
            SensorNoise {
                dropout: 1.0,
                ..SensorNoise::NOISY
            },
            "sensors.dropout",
        ),
        (
            SensorNoise {
                spurious: -0.01,
                ..SensorNoise::NOISY
            },
            "sensors.spurious",
        ),
        (
            SensorNoise {
                std: f64::NAN,
                ..SensorNoise::NOISY
            },
            "sensors.noise_std",
        ),
    ] {
        let e = super::refusal(NavbenchRequest {
            noise: Some(noise),
            ..NavbenchRequest::default()
        });
        assert!(e.contains(key), "{noise:?}: {e}");
    }
}

/// One mixed world on the sensed map with noisy sensors: the same run twice gives the same
/// record, and it differs from the exact run's (the noise acts); the report says which
/// noise was used, and an exact report says nothing of noise.
#[test]
fn a_noisy_run_replays_and_its_report_names_the_noise() {
    let request = NavbenchRequest {
        noise: Some(SensorNoise::NOISY),
        ..super::disc_request(1, MapSource::Sensed, &[Tier::Mixed], 5)
    };
    let ws = navbench::generate_worlds(&request, &|_| {}).unwrap();
    let scenario = |r: &NavbenchRequest| {
        navbench::scenario_for(
            &ws[0],
            MapSource::Sensed,
            &navbench::template_for(r).unwrap(),
        )
        .unwrap()
    };
    let s = scenario(&request);
    let run = |s: &Scenario| {
        let mut r = navbench::run_one(&ws[0], MapSource::Sensed, s);
        r.wall_seconds = 0.0;
        r
    };
    let (a, b) = (run(&s), run(&s));
    assert_eq!(a, b, "same seed, same run");
    let exact_request = NavbenchRequest {
        noise: None,
        ..request.clone()
    };
    let exact = run(&scenario(&exact_request));
    assert_ne!(a.path, exact.path, "the noise changes the run");
    let report = |request: &NavbenchRequest, r: &navbench::RunRecord| NavbenchReport {
        request: request.clone(),
        cruise_speed: 0.25,
        worlds: ws.clone(),
        runs: vec![r.clone()],
        generation_seconds: 0.0,
        run_seconds: 0.0,
    };
    let md = report::markdown(&report(&request, &a));
    assert!(
        md.contains(
            "Noisy range sensors: σ = 0.03 m, 2 % dropouts, 1 % spurious returns per ray and scan"
        ),
        "{md}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&report::json(&report(&request, &a))).unwrap();
    assert_eq!(json["request"]["noise"]["dropout"], 0.02);
    let md = report::markdown(&report(&exact_request, &exact));
    assert!(!md.contains("oisy"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&report::json(&report(&exact_request, &exact))).unwrap();
    assert!(json["request"].get("noise").is_none());
}
