//! Unit tests of the controller core against independent truths.

use super::*;

fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

/// I^λ of a unit step through the controller's I-term (Ki = 1, Kp = Kd = 0).
fn step_integral(params: Parameters, t_end: &[f64]) -> Vec<f64> {
    let mut c = Controller::new(params.clone()).unwrap();
    let mut out = Vec::new();
    let mut k = 0u64;
    for &t in t_end {
        let kt = (t / params.ts).round() as u64;
        while k < kt {
            c.commit(1.0, 0.0);
            k += 1;
        }
        out.push(c.evaluate(1.0, 0.0).i_term);
    }
    out
}

#[test]
fn smoke_step() {
    for method in [
        Method::GrunwaldLetnikov,
        Method::Oustaloup,
        Method::RefinedOustaloup,
    ] {
        for lambda in [0.5, 0.87, 1.135] {
            let p = Parameters {
                kp: 0.0,
                ki: 1.0,
                lambda,
                method,
                ..Default::default()
            };
            let v = step_integral(p, &[1.0, 5.0]);
            for (i, t) in [1.0f64, 5.0].iter().enumerate() {
                let exact = t.powf(lambda) / gamma(1.0 + lambda);
                eprintln!(
                    "{method:?} λ={lambda} t={t}: {} exact {} rel {:.3e}",
                    v[i],
                    exact,
                    v[i] / exact - 1.0
                );
            }
        }
    }
}

/// The runtime cascade's product-of-sections response equals the response of its nalgebra
/// state-space realisation C(zI − A)⁻¹B + D (two different realisations of the same filter).
#[test]
fn cascade_state_space_matches_sections() {
    use nalgebra::{Complex, DMatrix};
    for refined in [false, true] {
        let f = oustaloup::Cascade::new(0.5, 5, 1e-3, 900.0, 1e-3, refined);
        let (a, b, c, d) = f.state_space();
        let n = a.nrows();
        for omega in [1e-2, 1.0, 100.0, 1000.0] {
            let z = Complex::from_polar(1.0, omega * 1e-3);
            let m = DMatrix::<Complex<f64>>::identity(n, n) * z - a.map(|v| Complex::new(v, 0.0));
            let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
            let ss = (c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)] + d;
            let direct = f.response(z);
            assert!((ss - direct).norm() <= 1e-9 * direct.norm(), "{ss} vs {direct}");
        }
    }
}
