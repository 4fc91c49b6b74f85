//! The co-simulation master against analytic truths, and the FMU path against the in-process
//! path (bit for bit).
mod common;
use common::our_fmu;

use fopid_cosim::master::{
    self, ControllerBackend, Controllers, FmuController, RunOptions, RunSummary, StepRecord, Stop,
};
use fopid_robot::gains::{GainsFile, TwoLoopGains};
use fopid_robot::plant::RobotParameters;
use fopid_robot::scenario::{BUILTINS, ResolvedScenario, Scenario};

fn resolve(s: Scenario) -> ResolvedScenario {
    let name = s.name.clone();
    s.resolve(&name).expect("valid scenario")
}

fn run(r: &ResolvedScenario, c: &Controllers, opts: RunOptions) -> (RunSummary, Vec<StepRecord>) {
    let mut m = master::from_scenario(r, c).expect("master builds");
    let mut rows = Vec::new();
    let s = m
        .run(opts, &mut |rec| {
            rows.push(*rec);
            Ok(())
        })
        .expect("run ends without an FMU or plant error");
    (s, rows)
}

/// Circular reference with a P-only velocity loop (gain `k`) and a silent azimuth loop
/// (all gains 0, so u_φ = 0 exactly and θ stays 0): v obeys a scalar linear recursion.
fn p_only(k: f64, duration: f64) -> ResolvedScenario {
    let text = format!(
        r#"
name = "p-only"
duration = {duration}
[reference.circular]
v_d = 0.25
m = -60.0
[velocity]
Kp = {k}
[azimuth]
Kp = 0.0
"#
    );
    resolve(Scenario::from_toml(&text, "p-only").unwrap())
}

/// Exact discrete closed loop of the velocity channel: v_{n+1} = Φ v_n + Γ u_n,
/// u_n = K (v_d − v_n), Φ = e^{a1 h}, Γ = 2 b1 (e^{a1 h} − 1)/a1 (ZOH of v̇ = a1 v + 2 b1 u_v).
struct Scalar {
    phi: f64,
    gamma: f64,
}

impl Scalar {
    fn new(h: f64) -> Self {
        let p = RobotParameters::default();
        let (a1, b1) = (p.a1(), p.b1());
        Scalar {
            phi: (a1 * h).exp(),
            gamma: 2.0 * b1 * (a1 * h).exp_m1() / a1,
        }
    }
    /// Pole p = Φ − ΓK and fixed point v* = ΓK v_d / (1 − p).
    fn pole(&self, k: f64) -> f64 {
        self.phi - self.gamma * k
    }
    fn fixed_point(&self, k: f64, v_d: f64) -> f64 {
        self.gamma * k * v_d / (1.0 - self.pole(k))
    }
    /// The sampled-loop stability limit |p| < 1 ⇔ K < (1 + Φ)/Γ.
    fn critical_gain(&self) -> f64 {
        (1.0 + self.phi) / self.gamma
    }
}

#[test]
fn p_loop_follows_the_exact_discrete_solution_and_its_ise() {
    let (h, k, v_d) = (1e-3, 30.0, 0.25);
    let r = p_only(k, 5.0);
    let (s, rows) = run(&r, &Controllers::InProcess, RunOptions::default());
    assert_eq!(s.stop, Stop::Completed);
    assert_eq!(rows.len(), 5001, "N = 5000 rows plus the final time");
    let sc = Scalar::new(h);
    let (p, vs) = (sc.pole(k), sc.fixed_point(k, v_d));
    for (n, row) in rows.iter().enumerate() {
        assert_eq!(row.time, n as f64 * h, "t_n = n·h exactly");
        let v = vs * (1.0 - p.powi(n as i32));
        assert!(
            (row.plant.v - v).abs() < 1e-13,
            "n = {n}: {} vs {v}",
            row.plant.v
        );
        assert_eq!(row.u_phi, 0.0);
        assert_eq!(row.plant.theta, 0.0);
        assert!((row.u_v - k * (v_d - row.plant.v)).abs() < 1e-12);
    }
    // ISE_v = h Σ_{n<N} (A + B pⁿ)², A = v_d − v*, B = v*: a closed-form geometric sum.
    let (a, b, nn) = (v_d - vs, vs, 5000);
    let ise = h
        * (nn as f64 * a * a
            + 2.0 * a * b * (1.0 - p.powi(nn)) / (1.0 - p)
            + b * b * (1.0 - p.powi(2 * nn)) / (1.0 - p * p));
    assert!((s.ise_v - ise).abs() < 1e-12 * ise, "{} vs {ise}", s.ise_v);
    // θ_d = 2πt/m while θ stays 0: ISE_θ = h Σ (2π n h / m)² for these 5 s (no wrap needed).
    let w = 2.0 * std::f64::consts::PI / -60.0;
    let ise_theta: f64 = (0..nn).map(|n| (w * n as f64 * h).powi(2) * h).sum();
    assert!((s.ise_theta - ise_theta).abs() < 1e-12 * ise_theta);
    assert_eq!(s.ise, s.ise_v + s.ise_theta);
}

#[test]
fn divergence_is_detected_exactly_beyond_the_sampled_stability_limit() {
    let h = 1e-3;
    let sc = Scalar::new(h);
    let kc = sc.critical_gain();
    assert!((kc - 1212.0).abs() < 2.0, "K_crit = {kc}");
    // Below the limit: completes (oscillating, decaying pole p ≈ −0.94).
    let (s, _) = run(
        &p_only(0.97 * kc, 2.0),
        &Controllers::InProcess,
        RunOptions::default(),
    );
    assert_eq!(s.stop, Stop::Completed);
    assert!((s.final_outputs.v - sc.fixed_point(0.97 * kc, 0.25)).abs() < 1e-9);
    // Above it: |p| > 1, and the master stops at the first t_n with |v_n| > max_speed = 100.
    let k = 1.03 * kc;
    let (p, vs) = (sc.pole(k), sc.fixed_point(k, 0.25));
    let n_first = (0..)
        .find(|&n| (vs * (1.0 - p.powi(n))).abs() > 100.0)
        .unwrap();
    let (s, _) = run(
        &p_only(k, 2.0),
        &Controllers::InProcess,
        RunOptions::default(),
    );
    match &s.stop {
        Stop::Diverged { time, reason } => {
            assert_eq!(*time, n_first as f64 * h, "{reason}");
            assert!(reason.contains("max_speed"), "{reason}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    assert_eq!(s.steps, n_first as u64);
}

#[test]
fn papers_table2_gains_diverge_in_the_1_ms_loop() {
    // Kp1 = 5789 alone is ~4.8× the sampled velocity loop's limit (1 + Φ)/Γ ≈ 1212.
    assert!(TwoLoopGains::PAPER_TABLE2.velocity.kp > 4.0 * Scalar::new(1e-3).critical_gain());
    for b in &BUILTINS {
        let s = Scenario::from_toml(b.toml, b.name).unwrap();
        let r = resolve(s.with_gains(&GainsFile::paper_table2()));
        let (s, _) = run(&r, &Controllers::InProcess, RunOptions::default());
        match &s.stop {
            Stop::Diverged { time, reason } => {
                assert!(*time <= 0.01, "{}: diverged only at {time} s", b.name);
                assert!(reason.contains("|v|"), "{}: {reason}", b.name);
            }
            other => panic!("{}: expected divergence, got {other:?}", b.name),
        }
    }
}

#[test]
fn cost_bound_stops_when_the_partial_ise_first_exceeds_it() {
    let (h, k, v_d) = (1e-3, 30.0, 0.25);
    let r = p_only(k, 5.0);
    let (full, _) = run(&r, &Controllers::InProcess, RunOptions::default());
    let bound = 0.5 * full.ise;
    // The first n whose partial sum of (e_v² + e_θ²)·h exceeds the bound, from the analytic
    // errors (e_v from the scalar recursion, e_θ = 2π t/m).
    let sc = Scalar::new(h);
    let (p, vs) = (sc.pole(k), sc.fixed_point(k, v_d));
    let w = 2.0 * std::f64::consts::PI / -60.0;
    let (mut acc, mut n_stop) = (0.0, None);
    for n in 0..5000 {
        let e_v = v_d - vs * (1.0 - p.powi(n));
        let e_t = w * n as f64 * h;
        acc += (e_v * e_v + e_t * e_t) * h;
        if acc > bound {
            n_stop = Some(n);
            break;
        }
    }
    let n_stop = n_stop.unwrap();
    let opts = RunOptions {
        record_every: 0,
        cost_bound: Some(bound),
        goal_hold: None,
    };
    let (s, rows) = run(&r, &Controllers::InProcess, opts);
    assert!(rows.is_empty());
    assert_eq!(
        s.stop,
        Stop::CostBound {
            time: n_stop as f64 * h
        }
    );
    assert!(s.ise > bound && s.ise <= full.ise);
}

fn assert_bit_identical(name: &str, a: &[StepRecord], b: &[StepRecord]) {
    assert_eq!(a.len(), b.len(), "{name}: row counts");
    let bits = |r: &StepRecord| {
        let (p, q) = (&r.plant, &r.reference);
        [
            r.time, p.x, p.y, p.theta, p.v, p.omega, q.v_d, q.theta_d, q.x_ref, q.y_ref, r.u_v,
            r.u_phi, r.u_r, r.u_l, r.e_v, r.e_theta,
        ]
        .map(f64::to_bits)
    };
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(bits(x), bits(y), "{name}: row {i} differs: {x:?} vs {y:?}");
    }
}

#[test]
fn fmu_through_the_c_abi_is_bit_identical_to_in_process() {
    let (_dir, fmu) = our_fmu();
    let fmu_c = Controllers::Fmu {
        fmu: fmu.clone(),
        logging_on: false,
    };
    for b in &BUILTINS {
        let r = resolve(Scenario::from_toml(b.toml, b.name).unwrap());
        let (sa, ra) = run(&r, &Controllers::InProcess, RunOptions::default());
        let (sb, rb) = run(&r, &fmu_c, RunOptions::default());
        assert_eq!(sa.stop, Stop::Completed, "{}", b.name);
        assert_bit_identical(b.name, &ra, &rb);
        assert_eq!(sa, sb, "{}", b.name);
    }
}

#[test]
fn fmu_and_in_process_agree_when_h_differs_from_ts() {
    // h = 2 Ts (two samples per doStep) and h = Ts/2 (held output between samples).
    let (_dir, fmu) = our_fmu();
    for h in [2e-3, 5e-4] {
        let mut s = Scenario::load("square").unwrap();
        s.communication_step = h;
        s.duration = 10.0;
        let r = resolve(s);
        let (sa, ra) = run(&r, &Controllers::InProcess, RunOptions::default());
        let c = Controllers::Fmu {
            fmu: fmu.clone(),
            logging_on: false,
        };
        let (sb, rb) = run(&r, &c, RunOptions::default());
        assert_eq!(sa.stop, Stop::Completed, "h = {h}");
        assert_eq!(sa, sb, "h = {h}");
        assert_bit_identical(&format!("h = {h}"), &ra, &rb);
        if h < 1e-3 {
            // Between samples the controller holds its output (zero-order hold).
            assert_eq!(ra[1].u_v.to_bits(), ra[0].u_v.to_bits());
            assert_ne!(ra[2].u_v.to_bits(), ra[1].u_v.to_bits());
        }
    }
}

#[test]
fn fmu_errors_carry_the_fmus_logged_message() {
    let (_dir, fmu) = our_fmu();
    // A parameter the FMU rejects (bypassing the scenario's own validation).
    let mut params = fopid_fmu::core::Parameters {
        lambda: 2.5,
        ..Default::default()
    };
    let e = FmuController::new(&fmu, "velocity", &params, 0.0, None, true).unwrap_err();
    assert!(e.to_string().contains("lambda"), "{e}");
    assert_eq!(e.instance, "velocity");
    // A doStep that does not start where the last one ended.
    params.lambda = 0.5;
    let mut c = FmuController::new(&fmu, "azimuth", &params, 0.0, None, true).unwrap();
    c.evaluate(1.0, 0.0).unwrap();
    c.do_step(0.0, 1e-3).unwrap();
    let e = c.do_step(0.5, 1e-3).unwrap_err();
    assert_eq!(e.call, "fmi2DoStep");
    assert!(
        e.message
            .contains("does not match the end of the previous step"),
        "{e}"
    );
}

#[test]
fn all_five_scenarios_run_stably_with_the_default_gains() {
    use std::f64::consts::PI;
    for b in &BUILTINS {
        let s = Scenario::from_toml(b.toml, b.name).unwrap();
        let r = resolve(s);
        let opts = RunOptions {
            record_every: 100,
            cost_bound: None,
            goal_hold: None,
        };
        let (s, rows) = run(&r, &Controllers::InProcess, opts);
        assert_eq!(s.stop, Stop::Completed, "{}", b.name);
        assert!(
            s.ise_v.is_finite() && s.ise_theta.is_finite(),
            "{}: {s:?}",
            b.name
        );
        let o = s.final_outputs;
        let last = rows.last().unwrap();
        match b.name {
            "circular" => {
                // Integral action (of fractional order λ < 1: the error decays like t^-λ,
                // not exponentially): v → v_d and ω → 2π/m, so the robot runs on a circle
                // of radius v_d |m| / 2π ≈ 2.387 m.
                assert!((o.v - 0.25).abs() < 1e-3, "{o:?}");
                assert!((o.omega - 2.0 * PI / -60.0).abs() < 1e-4, "{o:?}");
                assert!((o.v / o.omega.abs() - 0.25 * 60.0 / (2.0 * PI)).abs() < 2e-3);
                assert!(s.final_position_error.unwrap() < 0.02, "{s:?}");
            }
            "linear" => {
                assert!(
                    (o.theta - PI / 6.0).abs() < 1e-3 && (o.v - 0.25).abs() < 1e-3,
                    "{o:?}"
                );
                // On a straight line through the start at 30°: the lateral offset settles.
                let lateral = -o.x * (PI / 6.0).sin() + o.y * (PI / 6.0).cos();
                assert!(lateral.abs() < 0.05, "{lateral}");
            }
            "sinusoidal" => {
                assert!((o.v - 1.0).abs() < 0.01, "{o:?}");
                assert!(last.e_theta.abs() < 0.05, "{last:?}");
            }
            _ => {
                // Path planning: stopped at the last waypoint.
                assert!(s.final_position_error.unwrap() < 0.03, "{}: {s:?}", b.name);
                assert!(o.v.abs() < 1e-3, "{}: still moving {o:?}", b.name);
            }
        }
    }
}

/// Counts heap allocations made by the current thread (other tests run on other threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a
// thread-local `Cell` with const initialisation, which never allocates.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours, passed through.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours, passed through.
        unsafe { std::alloc::System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn the_step_loop_does_not_allocate() {
    let (_dir, fmu) = our_fmu();
    let backends = [
        Controllers::InProcess,
        Controllers::Fmu {
            fmu,
            logging_on: false,
        },
    ];
    for c in &backends {
        let count = |duration: f64| {
            let mut s = Scenario::load("square").unwrap();
            s.duration = duration;
            let r = resolve(s);
            let mut m = master::from_scenario(&r, c).unwrap();
            let before = ALLOCATIONS.with(|a| a.get());
            let opts = RunOptions {
                record_every: 10,
                cost_bound: None,
                goal_hold: None,
            };
            let s = m.run(opts, &mut |_| Ok(())).unwrap();
            assert_eq!(s.stop, Stop::Completed);
            ALLOCATIONS.with(|a| a.get()) - before
        };
        // Oustaloup and the paper plant hold fixed-size state: 10 000 more steps, no more
        // allocations than 1000 steps.
        let (short, long) = (count(1.0), count(11.0));
        assert_eq!(short, long, "{c:?}: {short} vs {long} allocations");
    }
}
