//! The margins part of `robustness.md` and of the printed table: the sampled loop first (the
//! loop as it runs, [`super::sampled`]), then the continuous-time figures ([`super::margins`]),
//! each table saying which it is.
use super::margins::{Crossings, Margins};
use super::sampled::SampledMargins;

/// The two margin tables, sampled then continuous, with the sampled loops' warnings.
pub(crate) fn margins_table(sampled: &[SampledMargins; 2], continuous: &[Margins; 2]) -> String {
    let ts = std::f64::consts::PI / sampled[0].nyquist_frequency;
    let mut t = format!(
        "Sampled loop (as it runs: Ts = {} ms, zero-order hold, z = e^{{jωTs}}, ω ≤ π/Ts):\n\n\
         | loop | stable (Z) | GM | GM (dB) | ω_p (rad/s) | lower GM | PM | ω_c (rad/s) | \
         dφ/dlnω at ω_c | Ms | Mt | π/Ts (rad/s) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
        significant(1e3 * ts)
    );
    for m in sampled {
        t += &format!(
            "| {:?} | {} ({}) | {} | {} | {} | {} | {} |\n",
            m.which,
            if m.stable { "yes" } else { "NO" },
            m.unstable_roots,
            crossing_cells(&m.crossings),
            opt(m.phase_slope, ""),
            significant(m.sensitivity_peak),
            significant(m.complementary_peak),
            significant(m.nyquist_frequency),
        );
    }
    for m in sampled {
        for note in m.approximation.iter().chain(&m.warnings) {
            t += &format!("\n- {:?}: {note}", m.which);
        }
    }
    if sampled.iter().any(|m| !m.stable) {
        t += "\n\nAn unstable sampled loop's margins are those of its Nyquist curve, not a \
              stability reserve.";
    }
    t += "\n\nContinuous time (no sampling), as FOMCON reports them:\n\n\
          | loop | GM | GM (dB) | ω_p (rad/s) | lower GM | PM | ω_c (rad/s) | Ms |\n\
          |---|---|---|---|---|---|---|---|\n";
    for m in continuous {
        t += &format!(
            "| {:?} | {} | {} |\n",
            m.which,
            crossing_cells(&m.crossings),
            significant(m.sensitivity_peak)
        );
    }
    t
}

/// The GM, GM (dB), ω_p, lower GM, PM and ω_c cells of a table row, joined by " | ".
fn crossing_cells(x: &Crossings) -> String {
    [
        significant(x.gain_margin),
        significant(x.gain_margin_db),
        opt(x.phase_crossover, ""),
        opt(x.lower_gain_margin, ""),
        opt(x.phase_margin_deg, "°"),
        opt(x.gain_crossover, ""),
    ]
    .join(" | ")
}

/// `x` with four significant digits and `unit`, or "—" for None.
fn opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("—".to_owned(), |x| format!("{}{unit}", significant(x)))
}

/// `x` with four significant digits (∞ for an infinite margin).
pub(crate) fn significant(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "∞" } else { "−∞" }.to_owned();
    }
    let a = x.abs();
    if a == 0.0 || (1e-2..1e5).contains(&a) {
        let decimals = if a == 0.0 {
            0
        } else {
            (3 - a.log10().floor() as i32).max(0) as usize
        };
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}
