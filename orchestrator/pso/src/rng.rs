//! One ChaCha8 stream per particle, with a position that a checkpoint can store and restore.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The random stream of one particle: key `seed_from_u64(seed)`, stream = particle index.
#[derive(Debug, Clone)]
pub(crate) struct ParticleRng {
    rng: ChaCha8Rng,
}

impl ParticleRng {
    /// Stream `particle` of the run seeded with `seed`, at its start.
    pub(crate) fn new(seed: u64, particle: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(particle as u64);
        ParticleRng { rng }
    }

    /// The same stream positioned `word_pos` 32-bit words from its start.
    pub(crate) fn at(seed: u64, particle: usize, word_pos: u128) -> Self {
        let mut r = Self::new(seed, particle);
        r.rng.set_word_pos(word_pos);
        r
    }

    /// Position in the stream, in 32-bit words.
    pub(crate) fn word_pos(&self) -> u128 {
        self.rng.get_word_pos()
    }

    /// Uniform in [0, 1): the top 53 bits of one `u64`, times 2⁻⁵³.
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restored_stream_continues_identically() {
        let mut a = ParticleRng::new(7, 3);
        for _ in 0..13 {
            a.uniform();
        }
        let mut b = ParticleRng::at(7, 3, a.word_pos());
        for _ in 0..100 {
            assert_eq!(a.uniform().to_bits(), b.uniform().to_bits());
        }
    }

    #[test]
    fn streams_differ_and_stay_in_unit_interval() {
        let mut a = ParticleRng::new(7, 0);
        let mut b = ParticleRng::new(7, 1);
        let xs: Vec<f64> = (0..1000).map(|_| a.uniform()).collect();
        let ys: Vec<f64> = (0..1000).map(|_| b.uniform()).collect();
        assert_ne!(xs, ys);
        assert!(xs.iter().chain(&ys).all(|&u| (0.0..1.0).contains(&u)));
        // Mean of 2000 U(0,1) draws: 0.5 ± 4.5σ, σ = sqrt(1/12/2000) ≈ 0.00645.
        let mean = xs.iter().chain(&ys).sum::<f64>() / 2000.0;
        assert!((mean - 0.5).abs() < 0.03, "mean {mean}");
    }
}
