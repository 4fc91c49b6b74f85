//! Bad configurations, bounds, fixed values and objectives of the wrong dimension are typed
//! errors.

use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::{Coordinate, NoObserver, Pso, PsoConfig, PsoError, SearchSpace, VelocityInit};

#[test]
fn bad_configurations_are_typed_errors() {
    let space = || SearchSpace::uniform(2, -1.0, 1.0).unwrap();
    let setting = |config: PsoConfig| match Pso::new(config, space()) {
        Err(PsoError::InvalidSetting { name, .. }) => name,
        other => panic!("unexpected {other:?}"),
    };
    assert_eq!(
        setting(PsoConfig {
            particles: 0,
            ..PsoConfig::default()
        }),
        "particles"
    );
    assert_eq!(
        setting(PsoConfig {
            iterations: 0,
            ..PsoConfig::default()
        }),
        "iterations"
    );
    assert_eq!(
        setting(PsoConfig {
            c1: -1.0,
            ..PsoConfig::default()
        }),
        "c1"
    );
    assert_eq!(
        setting(PsoConfig {
            c2: f64::NAN,
            ..PsoConfig::default()
        }),
        "c2"
    );
    assert_eq!(
        setting(PsoConfig {
            velocity_clamp: Some(0.0),
            ..PsoConfig::default()
        }),
        "velocity_clamp"
    );
    assert_eq!(
        setting(PsoConfig {
            velocity_init: VelocityInit::Range {
                fraction: f64::INFINITY
            },
            ..PsoConfig::default()
        }),
        "velocity_init.fraction"
    );

    let bounds = |lower: f64, upper: f64| match SearchSpace::new(&[0.0, lower], &[1.0, upper]) {
        Err(PsoError::InvalidBounds { index, .. }) => index,
        other => panic!("unexpected {other:?}"),
    };
    assert_eq!(bounds(1.0, 1.0), 1);
    assert_eq!(bounds(2.0, 1.0), 1);
    assert_eq!(bounds(f64::NAN, 1.0), 1);
    assert_eq!(bounds(0.0, f64::INFINITY), 1);
    assert!(matches!(
        SearchSpace::new(&[0.0], &[1.0, 2.0]),
        Err(PsoError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        SearchSpace::from_coordinates(vec![]),
        Err(PsoError::InvalidSetting { .. })
    ));
    assert!(matches!(
        space().fix(0, 5.0),
        Err(PsoError::InvalidFixed { index: 0, .. })
    ));
    assert!(matches!(
        space().fix(1, f64::NAN),
        Err(PsoError::InvalidFixed { .. })
    ));
    assert!(matches!(
        space().fix(2, 0.0),
        Err(PsoError::DimensionMismatch { .. })
    ));
    let named = SearchSpace::from_coordinates(vec![Coordinate {
        name: "kp_v".into(),
        lower: 3.0,
        upper: 3.0,
        fixed: None,
    }]);
    let e = named.unwrap_err();
    assert!(e.to_string().contains("kp_v"), "{e}");

    // An objective of the wrong dimension.
    let pso = Pso::new(PsoConfig::default(), space()).unwrap();
    let bench = Benchmark::new(Function::Sphere, 3);
    assert!(matches!(
        pso.run(&bench, &mut NoObserver),
        Err(PsoError::DimensionMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
}
