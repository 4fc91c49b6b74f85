//! Standard test functions for the optimiser (global minimum 0 at the listed x*).
//!
//! Definitions as in pyswarms 1.3.0 `pyswarms.utils.functions.single_obj` (and the usual
//! literature), n = dimension:
//! - Sphere: `Σ x_i²`, x* = 0, bounds ±100 in the tests.
//! - Rosenbrock: `Σ_{i<n−1} 100(x_{i+1} − x_i²)² + (1 − x_i)²`, x* = 1, bounds ±30.
//! - Rastrigin: `10n + Σ (x_i² − 10 cos 2πx_i)`, x* = 0, bounds ±5.12.
//! - Ackley: `−20 exp(−0.2 √(Σx_i²/n)) − exp(Σ cos(2πx_i)/n) + 20 + e`, x* = 0, bounds ±32.

use std::f64::consts::{E, PI};

use super::{Evaluation, Objective, PsoError, SearchSpace};

/// Which test function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// Σ x².
    Sphere,
    /// The Rosenbrock valley.
    Rosenbrock,
    /// Rastrigin's multimodal function.
    Rastrigin,
    /// Ackley's function.
    Ackley,
}

impl Function {
    /// All four, in the order above.
    pub const ALL: [Function; 4] = [
        Function::Sphere,
        Function::Rosenbrock,
        Function::Rastrigin,
        Function::Ackley,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Function::Sphere => "sphere",
            Function::Rosenbrock => "rosenbrock",
            Function::Rastrigin => "rastrigin",
            Function::Ackley => "ackley",
        }
    }

    /// The customary symmetric search bound b (the domain is [−b, b] per coordinate).
    pub fn bound(self) -> f64 {
        match self {
            Function::Sphere => 100.0,
            Function::Rosenbrock => 30.0,
            Function::Rastrigin => 5.12,
            Function::Ackley => 32.0,
        }
    }

    /// The global minimiser x* in `dimension` dimensions (f(x*) = 0).
    pub fn minimiser(self, dimension: usize) -> Vec<f64> {
        match self {
            Function::Rosenbrock => vec![1.0; dimension],
            _ => vec![0.0; dimension],
        }
    }

    /// f(x).
    pub fn value(self, x: &[f64]) -> f64 {
        match self {
            Function::Sphere => x.iter().map(|v| v * v).sum(),
            Function::Rosenbrock => x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum(),
            Function::Rastrigin => {
                10.0 * x.len() as f64
                    + x.iter()
                        .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
                        .sum::<f64>()
            }
            Function::Ackley => {
                let n = x.len() as f64;
                let sq = x.iter().map(|v| v * v).sum::<f64>() / n;
                let cs = x.iter().map(|v| (2.0 * PI * v).cos()).sum::<f64>() / n;
                -20.0 * (-0.2 * sq.sqrt()).exp() - cs.exp() + 20.0 + E
            }
        }
    }
}

/// A test function in a given dimension, as an [`Objective`] (never prunes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Benchmark {
    /// The function.
    pub function: Function,
    /// The dimension n.
    pub dimension: usize,
}

impl Benchmark {
    /// `function` in `dimension` dimensions.
    pub fn new(function: Function, dimension: usize) -> Self {
        Benchmark {
            function,
            dimension,
        }
    }

    /// The customary search space `[−b, b]ⁿ`.
    pub fn space(&self) -> Result<SearchSpace, PsoError> {
        let b = self.function.bound();
        SearchSpace::uniform(self.dimension, -b, b)
    }
}

impl Objective for Benchmark {
    fn dimension(&self) -> usize {
        self.dimension
    }

    fn evaluate(&self, x: &[f64], _prune_above: f64) -> Evaluation {
        Evaluation::completed(self.function.value(x))
    }
}
