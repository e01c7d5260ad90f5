//! Seeded randomness shared by the vehicle worlds and the sonar scenes: a ChaCha8 stream for
//! sequential draws and a counter-based hash for lattice noise that must not depend on the order
//! in which points are evaluated.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// A ChaCha8 stream of uniforms, normals (Box–Muller) and the distributions built on them.
pub(crate) struct Noise(ChaCha8Rng);

impl Noise {
    /// The stream for `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in the open interval (0, 1): never exactly 0, so `ln` is always finite.
    pub(crate) fn uniform(&mut self) -> f64 {
        ((self.0.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A uniform integer in `0..n` (`n > 0`; the modulo bias is below 2⁻³² for the small `n`
    /// used here).
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        self.0.next_u64() % n
    }

    /// A standard normal.
    pub(crate) fn normal(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }

    /// A Rayleigh amplitude with `E[A²] = 1`: the envelope of a unit-power complex Gaussian.
    pub(crate) fn rayleigh_unit_power(&mut self) -> f64 {
        (-self.uniform().ln()).sqrt()
    }

    /// Gamma(shape, scale = 1/shape), mean 1 (Marsaglia & Tsang 2000; boosted for shape < 1).
    pub(crate) fn gamma_unit_mean(&mut self, shape: f64) -> f64 {
        let (k, boost) = if shape < 1.0 {
            (shape + 1.0, self.uniform().powf(1.0 / shape))
        } else {
            (shape, 1.0)
        };
        let d = k - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let x = self.normal();
            let v = (1.0 + c * x).powi(3);
            if v <= 0.0 {
                continue;
            }
            let u = self.uniform();
            if u.ln() < 0.5 * x * x + d - d * v + d * v.ln() {
                return d * v * boost / shape;
            }
        }
    }
}

/// SplitMix64's finaliser: a bijective 64-bit mix, the counter-based generator behind
/// [`lattice_normal`].
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of independent stream number `stream` derived from `seed`.
pub(crate) fn substream(seed: u64, stream: u64) -> u64 {
    mix(seed ^ mix(stream.wrapping_add(0x6a09_e667_f3bc_c909)))
}

/// A standard normal attached to the lattice point `(i, j)` of the field `seed`: the same value
/// whatever order the points are visited in.
pub(crate) fn lattice_normal(seed: u64, i: i64, j: i64) -> f64 {
    let h = mix(seed ^ mix((i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ mix(j as u64)));
    let u1 = ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = ((mix(h) >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
