//! FastSLAM 1.0 and 2.0 with point landmarks (Montemerlo et al. 2002, 2003; Bailey's
//! `fastslam1` and `fastslam2` simulators are the semantic reference).
//!
//! A Rao–Blackwellised particle filter: each particle is a pose hypothesis with its own map of
//! independent 2 × 2 landmark EKFs, so an update costs O(particles × landmarks seen) and no
//! joint covariance exists. The same motion models ([`aekf_slam::MotionModel`]), range–bearing
//! observations and gates as `aekf-slam`.
//!
//! - **FastSLAM 1.0** ([`Version::One`]): each particle samples its control from the noise model
//!   at every prediction; an observation weights it by its likelihood at the particle's pose.
//! - **FastSLAM 2.0** ([`Version::Two`]): each particle carries its predicted pose covariance;
//!   the associated observations refine that Gaussian one after another (a Kalman update of the
//!   pose with the landmark's uncertainty as noise) and the pose is sampled from the result, the
//!   proposal "improved by the observation". The weight is the product of the marginal
//!   likelihoods `N(v; 0, H_v P_v H_vᵀ + H_f P_f H_fᵀ + R)` met along the refinement
//!   (Montemerlo et al. 2003). Bailey's code writes the same importance weight as
//!   `likelihood × prior / proposal` at the sample, which needs `P_v⁻¹`; the marginal form
//!   needs no inverse and holds while `P_v` is still singular (a pose known exactly at the
//!   start).
//!
//! Association is by known ids ([`FastSlam::observe_known`]) or per particle
//! ([`FastSlam::observe`]): in each particle, each observation takes the landmark with the
//! smallest `NIS + ln det S` below the acceptance gate, or starts a landmark above the
//! new-landmark gate (Bailey's nearest neighbour, with `S` including the particle's pose
//! covariance). An observation that a particle's map does not explain (a new landmark, or one
//! dropped between the gates) weights it by Montemerlo's new-feature likelihood: the density
//! at the new-landmark gate under the sensor noise alone. Without it, a particle that maps a
//! landmark twice would keep its weight while its neighbours that paired are judged, and
//! duplicates would survive resampling. Weights are kept as logarithms; after an update with associated observations
//! the particles are resampled (stratified, as Bailey) when the effective sample size falls
//! below [`Options::resample_below`] of their number. Particles share their maps in chunks of
//! 64 landmarks, copied on write, so resampling copies pointers rather than maps. Randomness is a ChaCha8 stream seeded by
//! [`Options::seed`]: the same inputs give the same filter on every machine.
//!
//! ```
//! use fastslam::{FastSlam, Options};
//! use aekf_slam::{FrontSteered, Observation, Pose, SpeedSteer};
//! let start = Pose { x: 0.0, y: 0.0, phi: 0.0 };
//! let mut slam = FastSlam::new(FrontSteered::default(), start, Options::default())?;
//! slam.observe_known(&[(7, Observation { range: 20.0, bearing: 0.3 })])?;
//! for _ in 0..40 {
//!     slam.predict(&SpeedSteer { speed: 3.0, steer: 0.0 }, 0.025)?;
//! }
//! slam.observe_known(&[(7, Observation { range: 17.1, bearing: 0.35 })])?;
//! let (id, m) = slam.landmarks().next().unwrap();
//! assert_eq!(id, 7);
//! assert!((m[0] - 19.1).abs() < 1.0 && slam.pose().x > 2.5);
//! # Ok::<(), fastslam::Error>(())
//! ```

mod error;
mod map;
mod particle;
mod rng;

pub use error::{Error, Result};

use aekf_slam::{Gates, MotionModel, Observation, ObservationNoise, Outcome, Pose, wrap};
use nalgebra::{Matrix2, Matrix3, SVector};
use particle::{Mat, Particle, linearise, nis};
use rng::Normals;
use std::collections::HashMap;

/// Which FastSLAM.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Version {
    /// Predictions sample the control; weights are likelihoods at the particle's pose.
    One,
    /// The proposal is refined by the observations before the pose is sampled.
    #[default]
    Two,
}

/// Filter options. `Default`: FastSLAM 2.0 with Bailey's 100 particles, noise and resampling
/// threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// FastSLAM 1.0 or 2.0.
    pub version: Version,
    /// Number of particles (Bailey: 100).
    pub particles: usize,
    /// Observation noise assumed by the filter.
    pub noise: ObservationNoise,
    /// Resample when the effective sample size falls below this fraction of the particles
    /// (Bailey's `NEFFECTIVE`: 0.75).
    pub resample_below: f64,
    /// Seed of the filter's random stream.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            version: Version::Two,
            particles: 100,
            noise: ObservationNoise::default(),
            resample_below: 0.75,
            seed: 0,
        }
    }
}

/// Which association the filter has been used with (they cannot be mixed).
#[derive(Clone, Debug)]
enum Ids {
    Unused,
    /// Known ids: every particle holds the same ids at the same indices.
    Known(HashMap<u64, usize>),
    PerParticle,
}

/// A FastSLAM filter over point landmarks.
#[derive(Clone)]
pub struct FastSlam<M: MotionModel<C>, const C: usize = 2> {
    motion: M,
    options: Options,
    particles: Vec<Particle>,
    normals: Normals,
    ids: Ids,
}

impl<M: MotionModel<C>, const C: usize> FastSlam<M, C> {
    /// `options.particles` particles at `pose`, equally weighted, with no landmarks.
    pub fn new(motion: M, pose: Pose, options: Options) -> Result<Self> {
        if options.particles == 0 || options.particles > 1_000_000 {
            return Err(Error::InvalidOption {
                name: "particles",
                value: options.particles as f64,
                requirement: "must be 1 to 1 000 000",
            });
        }
        if !(options.resample_below >= 0.0 && options.resample_below <= 1.0) {
            return Err(Error::InvalidOption {
                name: "resample_below",
                value: options.resample_below,
                requirement: "must be in [0, 1]",
            });
        }
        options.noise.validate()?;
        let particle = Particle {
            log_weight: 0.0,
            pose: Pose {
                phi: wrap(pose.phi),
                ..pose
            },
            pose_cov: [[0.0; 3]; 3],
            landmarks: map::Map::default(),
            next_id: 0,
        };
        Ok(Self {
            motion,
            options,
            particles: vec![particle; options.particles],
            normals: Normals::new(options.seed),
            ids: Ids::Unused,
        })
    }

    /// The options.
    pub fn options(&self) -> Options {
        self.options
    }

    /// Moves every particle: FastSLAM 1.0 samples each particle's control from the noise model;
    /// FastSLAM 2.0 moves it by the control given and grows its pose covariance,
    /// `P_v ← G_v P_v G_vᵀ + G_u Q G_uᵀ`.
    pub fn predict(&mut self, control: &M::Control, dt: f64) -> Result<()> {
        let u = M::components(control);
        aekf_slam::models::check_step(dt, &u)?;
        let q = self.motion.noise(control);
        match self.options.version {
            Version::One => {
                let lq = aekf_slam::psd_cholesky::<C>(&std::array::from_fn(|i| {
                    std::array::from_fn(|j| q[(i, j)])
                }));
                for p in &mut self.particles {
                    let n: [f64; C] = std::array::from_fn(|_| self.normals.next());
                    let noisy = SVector::<f64, C>::from_fn(|i, _| {
                        u[i] + (0..C).map(|k| lq[i][k] * n[k]).sum::<f64>()
                    });
                    p.pose = self
                        .motion
                        .step(&p.pose, &M::from_components(&noisy), dt)
                        .pose;
                }
            }
            Version::Two => {
                for p in &mut self.particles {
                    let motion = self.motion.step(&p.pose, control, dt);
                    let (gv, gu) = (motion.wrt_pose, motion.wrt_control);
                    let pv = Matrix3::from_fn(|i, j| p.pose_cov[i][j]);
                    let next = gv * pv * gv.transpose() + gu * q * gu.transpose();
                    p.pose_cov = std::array::from_fn(|i| {
                        std::array::from_fn(|j| 0.5 * (next[(i, j)] + next[(j, i)]))
                    });
                    p.pose = motion.pose;
                }
            }
        }
        Ok(())
    }

    /// Observations of landmarks with known ids; an id the filter has not seen starts that
    /// landmark in every particle. The outcomes (with each pairing's NIS) are those of the
    /// particle weighted highest after the update.
    pub fn observe_known(&mut self, observations: &[(u64, Observation)]) -> Result<Vec<Outcome>> {
        for (i, (_, z)) in observations.iter().enumerate() {
            z.validate(i)?;
        }
        let known = match &mut self.ids {
            Ids::PerParticle => {
                return Err(Error::MixedAssociation {
                    used: "per-particle association",
                });
            }
            ids @ Ids::Unused => {
                *ids = Ids::Known(HashMap::new());
                let Ids::Known(k) = ids else { unreachable!() };
                k
            }
            Ids::Known(k) => k,
        };
        let mut pairs = Vec::new();
        let mut new = Vec::new();
        for (i, (id, _)) in observations.iter().enumerate() {
            match known.get(id) {
                Some(&k) => pairs.push((i, k)),
                None if new.iter().any(|&(_, n)| n == *id) => {}
                None => new.push((i, *id)),
            }
        }
        let base = self.particles[0].landmarks.len();
        for (offset, (_, id)) in new.iter().enumerate() {
            known.insert(*id, base + offset);
        }
        let zs: Vec<Observation> = observations.iter().map(|(_, z)| *z).collect();
        let shared = Associated {
            pairs,
            new,
            penalty: 0.0,
        };
        Ok(self.update(&zs, |_| &shared))
    }

    /// Observations associated in each particle by its own gated nearest neighbour (see the
    /// crate docs); unmatched observations beyond `gates.new_landmark` start landmarks in that
    /// particle, with ids it assigns. `gates.new_landmark_as_point` is not used. The outcomes
    /// are those of the particle weighted highest after the update.
    pub fn observe(&mut self, observations: &[Observation], gates: &Gates) -> Result<Vec<Outcome>> {
        for (i, z) in observations.iter().enumerate() {
            z.validate(i)?;
        }
        if !(gates.accept > 0.0 && gates.new_landmark >= gates.accept) {
            return Err(aekf_slam::Error::InvalidAssociator {
                name: "gates",
                value: gates.accept,
                requirement: "need 0 < accept <= new_landmark",
            }
            .into());
        }
        match self.ids {
            Ids::Known(_) => return Err(Error::MixedAssociation { used: "known ids" }),
            _ => self.ids = Ids::PerParticle,
        }
        let r = self.options.noise.matrix();
        let per_particle: Vec<_> = self
            .particles
            .iter()
            .map(|p| nearest_neighbours(p, observations, gates, &r))
            .collect();
        Ok(self.update(observations, |i| &per_particle[i]))
    }

    /// Weights and updates every particle with its association, then resamples if the
    /// weights have spread; the outcomes of the particle weighted highest.
    fn update<'a>(
        &mut self,
        zs: &[Observation],
        association: impl Fn(usize) -> &'a Associated,
    ) -> Vec<Outcome> {
        let r = self.options.noise.matrix();
        let version = self.options.version;
        // The outcomes of the particle weighted highest so far (the first among equals, as
        // `best`), and a buffer for the current one: two allocations per update, not one per
        // particle.
        let (mut best, mut best_weight) = (Vec::new(), f64::NEG_INFINITY);
        let mut out = Vec::with_capacity(zs.len());
        for (index, p) in self.particles.iter_mut().enumerate() {
            let a = association(index);
            let (pairs, new) = (&a.pairs, &a.new);
            p.log_weight += a.penalty;
            out.clear();
            out.resize(zs.len(), Outcome::Rejected { nis: f64::INFINITY });
            for &(i, k) in pairs {
                let lin = linearise(&p.pose, &p.pose_cov, &p.landmarks[k], &zs[i], &r);
                let nis = nis(&lin.s, &lin.innovation).map_or(f64::INFINITY, |n| n.0);
                out[i] = Outcome::Associated {
                    id: p.landmarks[k].id,
                    nis,
                };
            }
            if !pairs.is_empty() {
                match version {
                    Version::Two => {
                        for &(i, k) in pairs {
                            p.log_weight += p.refine_proposal(k, &zs[i], &r);
                        }
                        self.normals.sample_pose(p);
                    }
                    Version::One => {
                        for &(i, k) in pairs {
                            p.log_weight += p.log_likelihood(k, &zs[i], &r);
                        }
                    }
                }
                for &(i, k) in pairs {
                    p.update_landmark(k, &zs[i], &r);
                }
            } else if !new.is_empty() && version == Version::Two {
                self.normals.sample_pose(p);
            }
            for &(i, id) in new {
                p.add_landmark(id, &zs[i], &r);
                out[i] = Outcome::NewLandmark { id };
            }
            if index == 0 || p.log_weight > best_weight {
                best_weight = p.log_weight;
                std::mem::swap(&mut best, &mut out);
            }
        }
        self.resample();
        best
    }

    /// Normalises the weights, and resamples (stratified) when the effective sample size is
    /// below the threshold.
    fn resample(&mut self) {
        let max = self.max_log_weight();
        if !max.is_finite() {
            // Every particle lost all support: keep them, equally weighted.
            self.particles.iter_mut().for_each(|p| p.log_weight = 0.0);
            return;
        }
        let w: Vec<f64> = self
            .particles
            .iter()
            .map(|p| (p.log_weight - max).exp())
            .collect();
        let total: f64 = w.iter().sum();
        let n_eff = total * total / w.iter().map(|v| v * v).sum::<f64>();
        let n = self.particles.len();
        if n_eff >= self.options.resample_below * n as f64 {
            let log_total = total.ln();
            for p in &mut self.particles {
                p.log_weight -= max + log_total;
            }
            return;
        }
        let mut chosen = Vec::with_capacity(n);
        let (mut cumulative, mut k) = (w[0] / total, 0);
        for i in 0..n {
            let u = (i as f64 + self.normals.uniform()) / n as f64;
            while u > cumulative && k + 1 < n {
                k += 1;
                cumulative += w[k] / total;
            }
            chosen.push(k);
        }
        let uniform = -(n as f64).ln();
        self.particles = chosen
            .into_iter()
            .map(|k| Particle {
                log_weight: uniform,
                ..self.particles[k].clone()
            })
            .collect();
    }

    /// The largest log weight (−∞ when no particle has support).
    fn max_log_weight(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| p.log_weight)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Index of the particle with the highest weight (the first among equals).
    fn best(&self) -> usize {
        let mut best = 0;
        for (i, p) in self.particles.iter().enumerate() {
            if p.log_weight > self.particles[best].log_weight {
                best = i;
            }
        }
        best
    }

    /// Normalised weights.
    fn weights(&self) -> Vec<f64> {
        let max = self.max_log_weight();
        let w: Vec<f64> = self
            .particles
            .iter()
            .map(|p| {
                if max.is_finite() {
                    (p.log_weight - max).exp()
                } else {
                    1.0
                }
            })
            .collect();
        let total: f64 = w.iter().sum();
        w.into_iter().map(|v| v / total).collect()
    }

    /// The weighted mean pose (the heading as a circular mean).
    pub fn pose(&self) -> Pose {
        self.mean_pose(&self.weights())
    }

    /// The mean pose under normalised weights `w`.
    fn mean_pose(&self, w: &[f64]) -> Pose {
        let (mut x, mut y, mut s, mut c) = (0.0, 0.0, 0.0, 0.0);
        for (p, w) in self.particles.iter().zip(w) {
            x += w * p.pose.x;
            y += w * p.pose.y;
            s += w * p.pose.phi.sin();
            c += w * p.pose.phi.cos();
        }
        Pose {
            x,
            y,
            phi: s.atan2(c),
        }
    }

    /// The pose covariance of the particle cloud: `Σ wᵢ (P_vᵢ + dᵢ dᵢᵀ)`, `dᵢ` each pose's offset
    /// from the mean (heading wrapped).
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        let w = self.weights();
        let mean = self.mean_pose(&w);
        let mut cov = Matrix3::zeros();
        for (p, w) in self.particles.iter().zip(w) {
            let d = nalgebra::Vector3::new(
                p.pose.x - mean.x,
                p.pose.y - mean.y,
                wrap(p.pose.phi - mean.phi),
            );
            cov += (Matrix3::from_fn(|i, j| p.pose_cov[i][j]) + d * d.transpose()) * w;
        }
        cov
    }

    /// The map of the particle weighted highest: `(id, position)` in insertion order.
    pub fn landmarks(&self) -> impl Iterator<Item = (u64, [f64; 2])> + '_ {
        self.particles[self.best()]
            .landmarks
            .iter()
            .map(|l| (l.id, l.mean))
    }

    /// The covariance of landmark `id` in the particle weighted highest.
    pub fn landmark_covariance(&self, id: u64) -> Result<Matrix2<f64>> {
        self.particles[self.best()]
            .landmarks
            .iter()
            .find(|l| l.id == id)
            .map(|l| Matrix2::from_fn(|i, j| l.cov[i][j]))
            .ok_or(Error::UnknownLandmark(id))
    }

    /// The effective sample size `1 / Σ wᵢ²` of the normalised weights.
    pub fn effective_sample_size(&self) -> f64 {
        1.0 / self.weights().iter().map(|w| w * w).sum::<f64>()
    }
}

/// One particle's gated nearest-neighbour association; new landmarks take ids above the
/// particle's own.
fn nearest_neighbours(
    p: &Particle,
    observations: &[Observation],
    gates: &Gates,
    r: &Mat<2>,
) -> Associated {
    let (mut pairs, mut new) = (Vec::new(), Vec::new());
    let mut unexplained = 0;
    for (i, z) in observations.iter().enumerate() {
        let (mut best, mut best_k, mut outer) = (f64::INFINITY, None, f64::INFINITY);
        for (k, landmark) in p.landmarks.iter().enumerate() {
            if range_alone_exceeds(p, landmark, z, r, gates.new_landmark) {
                continue;
            }
            let lin = linearise(&p.pose, &p.pose_cov, landmark, z, r);
            let Some((q, log_det, _)) = nis(&lin.s, &lin.innovation) else {
                continue;
            };
            if q < gates.accept && q + log_det < best {
                best = q + log_det;
                best_k = Some(k);
            }
            outer = outer.min(q);
        }
        match best_k {
            Some(k) => pairs.push((i, k)),
            None if outer > gates.new_landmark => {
                new.push((i, p.next_id + new.len() as u64));
                unexplained += 1;
            }
            None => unexplained += 1,
        }
    }
    // Montemerlo's new-feature likelihood: what the gate admits as a pairing at the least.
    let log_det_r = (r[0][0] * r[1][1] - r[0][1] * r[1][0]).ln();
    let penalty = unexplained as f64 * particle::log_gaussian(gates.new_landmark, log_det_r);
    Associated {
        pairs,
        new,
        penalty,
    }
}

/// One particle's association: pairings `(observation, landmark index)`, new landmarks
/// `(observation, id)`, and the log weight of the observations its map does not explain.
#[derive(Debug)]
struct Associated {
    pairs: Vec<(usize, usize)>,
    new: Vec<(usize, u64)>,
    penalty: f64,
}

/// Whether the range alone puts the NIS of `z` against `landmark` above `gate`: for a positive
/// definite `S`, `NIS ≥ v_r² / S_rr`. Cheaper than the full NIS (no bearing, no 2 × 2 inverse),
/// and it skips only landmarks that neither gate could pair, so association is unchanged. The
/// bound is computed apart from the NIS (its own range and sums), so it must clear the gate
/// by a relative 1e-6, far more than their rounding can differ (the same rule as
/// `aekf-slam`'s association).
fn range_alone_exceeds(
    p: &Particle,
    landmark: &particle::Landmark,
    z: &Observation,
    r: &Mat<2>,
    gate: f64,
) -> bool {
    let (dx, dy) = (landmark.mean[0] - p.pose.x, landmark.mean[1] - p.pose.y);
    let d = dx.hypot(dy);
    let (ux, uy) = (dx / d, dy / d);
    let v = z.range - d;
    let pv = &p.pose_cov;
    let pf = &landmark.cov;
    let s_rr = ux * ux * (pv[0][0] + pf[0][0])
        + 2.0 * ux * uy * (pv[0][1] + pf[0][1])
        + uy * uy * (pv[1][1] + pf[1][1])
        + r[0][0];
    v * v > gate * s_rr * (1.0 + 1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aekf_slam::models::observe;
    use aekf_slam::{FrontSteered, MotionModel};

    #[test]
    fn bad_options_and_inputs_are_refused() {
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        let model = FrontSteered::default();
        for options in [
            Options {
                particles: 0,
                ..Options::default()
            },
            Options {
                resample_below: f64::NAN,
                ..Options::default()
            },
        ] {
            assert!(matches!(
                FastSlam::new(model, pose, options),
                Err(Error::InvalidOption { .. })
            ));
        }
        let mut slam = FastSlam::new(model, pose, Options::default()).unwrap();
        let control = aekf_slam::SpeedSteer {
            speed: f64::NAN,
            steer: 0.0,
        };
        assert!(slam.predict(&control, 0.025).is_err());
        let bad = Observation {
            range: -1.0,
            bearing: 0.0,
        };
        assert!(slam.observe_known(&[(1, bad)]).is_err());
        let z = Observation {
            range: 10.0,
            bearing: 0.0,
        };
        slam.observe_known(&[(1, z)]).unwrap();
        assert!(matches!(
            slam.observe(&[z], &Gates::default()),
            Err(Error::MixedAssociation { .. })
        ));
    }

    #[test]
    fn stratified_resampling_keeps_the_heavy_particles() {
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        let mut slam = FastSlam::new(FrontSteered::default(), pose, Options::default()).unwrap();
        for (i, p) in slam.particles.iter_mut().enumerate() {
            p.pose.x = i as f64;
            p.log_weight = if i < 10 { 0.0 } else { -50.0 };
        }
        slam.resample();
        assert!(slam.particles.iter().all(|p| p.pose.x < 10.0));
        // Ten particles of equal weight, a hundred draws: ten copies each.
        for i in 0..10 {
            let copies = slam
                .particles
                .iter()
                .filter(|p| p.pose.x == i as f64)
                .count();
            assert_eq!(copies, 10);
        }
        assert!((slam.effective_sample_size() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn a_particle_observing_its_landmark_agrees_with_the_truth() {
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        for version in [Version::One, Version::Two] {
            let options = Options {
                version,
                ..Options::default()
            };
            let mut slam = FastSlam::new(FrontSteered::default(), pose, options).unwrap();
            let landmark = [20.0, 5.0];
            let mut truth = pose;
            let control = aekf_slam::SpeedSteer {
                speed: 3.0,
                steer: 0.05,
            };
            for step in 0..200 {
                truth = FrontSteered::default().step(&truth, &control, 0.025).pose;
                slam.predict(&control, 0.025).unwrap();
                if step % 8 == 7 {
                    let z = observe(&truth, landmark).0;
                    slam.observe_known(&[(3, z)]).unwrap();
                }
            }
            let est = slam.pose();
            assert!(
                (est.x - truth.x).hypot(est.y - truth.y) < 1.0,
                "{version:?}: {est:?} against {truth:?}"
            );
            let (_, m) = slam.landmarks().next().unwrap();
            assert!((m[0] - landmark[0]).hypot(m[1] - landmark[1]) < 1.0);
            let c = slam.pose_covariance();
            assert!(c.cholesky().is_some(), "{version:?}: {c}");
        }
    }
}
