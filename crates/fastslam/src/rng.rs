//! The filter's seeded random stream: uniforms, normals and pose samples.

use crate::particle::Particle;
use aekf_slam::{Pose, psd_cholesky, wrap};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// A ChaCha8 stream (the same draws on every machine).
#[derive(Clone)]
pub(crate) struct Normals(ChaCha8Rng);

impl Normals {
    pub(crate) fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in (0, 1), never 0.
    pub(crate) fn uniform(&mut self) -> f64 {
        ((self.0.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal (Box–Muller).
    pub(crate) fn next(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }

    /// Replaces the particle's pose by a sample of `N(pose, P_v)` and its covariance by zero.
    pub(crate) fn sample_pose(&mut self, p: &mut Particle) {
        let l = psd_cholesky(&p.pose_cov);
        let n = [self.next(), self.next(), self.next()];
        let d: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| l[i][k] * n[k]).sum());
        p.pose = Pose {
            x: p.pose.x + d[0],
            y: p.pose.y + d[1],
            phi: wrap(p.pose.phi + d[2]),
        };
        p.pose_cov = [[0.0; 3]; 3];
    }
}
