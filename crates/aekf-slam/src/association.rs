//! Data association: known ids, Bailey's gated nearest neighbour, and joint compatibility
//! branch and bound (Neira & Tardós 2001).

use crate::error::{Error, Result};
use crate::models::{MotionModel, Observation};
use crate::slam::{Jacobians, Slam};
use crate::update::{Block, block_innovation_covariance, innovation_covariance_only};

/// What happened to one observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Used to update landmark `id`; `nis` is its normalised innovation squared.
    Associated {
        /// Landmark id.
        id: u64,
        /// NIS against that landmark.
        nis: f64,
    },
    /// Started a new landmark.
    NewLandmark {
        /// The new landmark's id.
        id: u64,
    },
    /// Neither close enough to a landmark nor far enough from all of them, or (with
    /// [`Slam::observe_known_gated`]) too far from its named landmark: dropped.
    Rejected {
        /// The smallest new-landmark NIS over the landmarks (with
        /// [`Gates::new_landmark_as_point`], the smaller of the two forms'); for a gated known
        /// id, the NIS against that landmark.
        nis: f64,
    },
}

/// Bailey's two gates on the NIS: accept a landmark below `accept`; start a new landmark when
/// the nearest is above `new_landmark`; reject in between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gates {
    /// Acceptance gate (Bailey: 4.0).
    pub accept: f64,
    /// New-landmark gate (Bailey: 25.0).
    pub new_landmark: f64,
    /// Also test a would-be landmark as a point in the vehicle frame
    /// ([`crate::models::observe_point`]; Bailey: off): it starts a landmark only when its NIS
    /// exceeds `new_landmark` against every mapped landmark in both linearisations. Range and
    /// bearing are exact in the heading and curved in the positions; the point is exact in the
    /// positions and curved in the heading. Where one linearisation fails (metres of pose
    /// uncertainty at a loop closure, a landmark passed at a few metres) the other can still
    /// recognise the mapped landmark, and the observation is rejected instead of mapped twice.
    pub new_landmark_as_point: bool,
}

impl Default for Gates {
    /// Bailey's gates: 4 and 25, range–bearing only.
    fn default() -> Self {
        Self {
            accept: 4.0,
            new_landmark: 25.0,
            new_landmark_as_point: false,
        }
    }
}

/// How observations are matched with landmarks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Associator {
    /// Per observation, the landmark with the smallest `NIS + ln det S` among those with
    /// `NIS < accept` (Bailey's `data_associate`).
    NearestNeighbour(Gates),
    /// The largest set of jointly compatible pairings (joint NIS below the χ² quantile at
    /// `confidence` for its degrees of freedom), ties broken by the smaller joint NIS;
    /// individual pairings gated at the same confidence; at most `max_nodes` search nodes.
    /// Unpaired observations then follow the `gates` for new landmarks.
    JointCompatibility {
        /// Gates for unpaired observations.
        gates: Gates,
        /// χ² confidence, e.g. 0.95.
        confidence: f64,
        /// Bound on the search.
        max_nodes: usize,
    },
}

impl Associator {
    /// JCBB at 95 % with Bailey's gates and 100 000 nodes.
    pub fn jcbb() -> Self {
        Associator::JointCompatibility {
            gates: Gates::default(),
            confidence: 0.95,
            max_nodes: 100_000,
        }
    }

    /// Checks the parameters [`Slam::observe`] would otherwise misread.
    fn validate(&self) -> Result<()> {
        let gates = match *self {
            Associator::NearestNeighbour(gates) => gates,
            Associator::JointCompatibility {
                gates, confidence, ..
            } => {
                if !(confidence > 0.0 && confidence < 1.0) {
                    return invalid("confidence", confidence, "must lie in (0, 1)");
                }
                gates
            }
        };
        gates.validate()
    }
}

impl Gates {
    /// Both gates positive (not NaN; the new-landmark gate may be infinite: never start one),
    /// and a landmark accepted no farther than a new one starts.
    fn validate(&self) -> Result<()> {
        if !(self.accept > 0.0 && self.accept.is_finite()) {
            return invalid("accept gate", self.accept, "must be finite and > 0");
        }
        if self.new_landmark.is_nan() || self.new_landmark <= 0.0 {
            return invalid("new-landmark gate", self.new_landmark, "must be > 0");
        }
        if self.accept > self.new_landmark {
            return invalid(
                "accept gate",
                self.accept,
                "must not exceed the new-landmark gate",
            );
        }
        Ok(())
    }
}

/// [`Error::InvalidAssociator`] for the parameter `name`.
fn invalid<T>(name: &'static str, value: f64, requirement: &'static str) -> Result<T> {
    Err(Error::InvalidAssociator {
        name,
        value,
        requirement,
    })
}

/// The χ² quantile for an even number of degrees of freedom `dof = 2k`, by bisection on the
/// closed-form CDF `1 − e^{−x/2} Σ_{i<k} (x/2)^i / i!`.
pub fn chi2_quantile_even(dof: usize, p: f64) -> f64 {
    let k = dof / 2;
    let cdf = |x: f64| {
        let (h, mut term, mut sum) = (x / 2.0, 1.0, 0.0);
        for i in 0..k {
            if i > 0 {
                term *= h / i as f64;
            }
            sum += term;
        }
        1.0 - (-h).exp() * sum
    };
    let (mut lo, mut hi) = (0.0, 10.0 + 10.0 * dof as f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// The NIS of one observation block, and the Cholesky pivots of its `S` for `ln det S`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scored {
    nis: f64,
    pivots: [f64; 2],
}

impl Scored {
    /// `ln det S`, computed only for the candidates that pass a gate (two logarithms).
    fn log_det(&self) -> f64 {
        2.0 * [self.pivots[0].ln(), self.pivots[1].ln()]
            .iter()
            .sum::<f64>()
    }
}

/// NIS and Cholesky pivots of one observation block against `P`, in stack-allocated 2 × 2
/// matrices: the same factorisation as [`nis`] on the same `S`.
fn block_nis(p: &crate::covariance::Covariance, block: &Block) -> Option<Scored> {
    let s = block_innovation_covariance(p, block);
    // nalgebra's Cholesky factor and lower-triangular solve of a 2 × 2, written out operation
    // for operation (the proptest below checks the bits against the general path): a factor
    // exists when both pivots are positive.
    let pivot = |v: f64| (v > 0.0).then(|| v.sqrt());
    let l00 = pivot(s[0][0])?;
    let l10 = s[1][0] / l00;
    let l11 = pivot(s[1][1] + (-l10) * l10)?;
    let y0 = block.innovation[0] / l00;
    let y1 = (block.innovation[1] + (-y0) * l10) / l11;
    Some(Scored {
        nis: y0 * y0 + y1 * y1,
        pivots: [l00, l11],
    })
}

/// Relative room left between a bound on the NIS and a gate for the rounding of the two
/// computations (which differ in the order of their sums: about 1e-14 relative, as `S` is at
/// least the observation noise).
const BOUND_MARGIN: f64 = 1e-6;

/// NIS and `ln det S` of one block.
fn nis(s: &nalgebra::DMatrix<f64>, v: &[f64]) -> Option<(f64, f64)> {
    let chol = s.clone().cholesky()?;
    let v = nalgebra::DVector::from_column_slice(v);
    let y = chol.l().solve_lower_triangular(&v)?;
    let log_det = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    Some((y.norm_squared(), log_det))
}

impl<M: MotionModel<C>, const C: usize> Slam<M, C> {
    /// The NIS of observation `z` against landmark index `k`, with its block.
    fn score(&self, k: usize, z: &Observation) -> Option<(Scored, Block)> {
        let (block, _) = self.block(k, z);
        block_nis(&self.p, &block).map(|scored| (scored, block))
    }

    /// Whether the range–bearing NIS of `z` against landmark `k` provably exceeds `limit`, from
    /// the range row alone: for a positive definite `S`, `vᵀ S⁻¹ v ≥ v_r² / S_rr`
    /// (Cauchy–Schwarz). It costs a fraction of a score (no bearing, no factorisation), and most
    /// of a map is far beyond every gate from any one observation. Only for Jacobians at the
    /// current estimate without second-order terms, whose range row this repeats; never true
    /// otherwise, or for an infinite `limit`.
    fn beyond(&self, k: usize, z: &Observation, limit: f64) -> bool {
        if !limit.is_finite()
            || self.options.jacobians != Jacobians::Current
            || self.options.second_order
        {
            return false;
        }
        let c = 3 + 2 * k;
        // The same range and innovation as `observe` computes, bit for bit.
        let (dx, dy) = (self.x[c] - self.x[0], self.x[c + 1] - self.x[1]);
        let d = (dx * dx + dy * dy).sqrt();
        let v = z.range - d;
        let h = [-dx / d, -dy / d, dx / d, dy / d];
        let cols = [0, 1, c, c + 1];
        let mut s_rr = self.options.noise.matrix()[0][0];
        for (hi, &ci) in h.iter().zip(&cols) {
            let row = self.p.row(ci);
            for (hj, &cj) in h.iter().zip(&cols) {
                s_rr += hi * hj * row[cj];
            }
        }
        s_rr > 0.0 && v * v / s_rr > limit * (1.0 + BOUND_MARGIN)
    }

    /// The gate beyond which a landmark cannot change an observation's outcome: it is neither
    /// accepted (below `accept`) nor the smallest NIS that decides a new landmark. With
    /// [`Gates::new_landmark_as_point`] that smallest NIS may come from the point form, which
    /// the range row does not bound: no skipping.
    fn skip_limit(gates: &Gates, accept: f64) -> f64 {
        if gates.new_landmark_as_point {
            f64::INFINITY
        } else {
            accept.max(gates.new_landmark)
        }
    }

    /// The NIS that decides whether `z` may start a landmark, against landmark `k` whose
    /// range–bearing NIS is `nis`: with [`Gates::new_landmark_as_point`], the smaller of that
    /// and the NIS of `z` as a point in the vehicle frame.
    fn new_landmark_nis(&self, k: usize, z: &Observation, nis_polar: f64, gates: &Gates) -> f64 {
        if !gates.new_landmark_as_point {
            return nis_polar;
        }
        let block = self.point_block(k, z);
        block_nis(&self.p, &block).map_or(nis_polar, |s| s.nis.min(nis_polar))
    }

    /// Associates, updates with the associated observations (in the configured mode), then adds
    /// new landmarks from the updated pose. On error the filter is unchanged.
    ///
    /// ```
    /// use aekf_slam::{Associator, FrontSteered, Observation, Options, Outcome, Pose, Slam};
    /// let mut slam = Slam::new(FrontSteered::default(), Pose { x: 0.0, y: 0.0, phi: 0.0 }, Options::default())?;
    /// let z = Observation { range: 10.0, bearing: 0.1 };
    /// let first = slam.observe(&[z], &Associator::NearestNeighbour(Default::default()))?;
    /// assert!(matches!(first[0], Outcome::NewLandmark { .. }));
    /// let again = slam.observe(&[z], &Associator::NearestNeighbour(Default::default()))?;
    /// assert!(matches!(again[0], Outcome::Associated { id: 0, .. }));
    /// # Ok::<(), aekf_slam::Error>(())
    /// ```
    pub fn observe(
        &mut self,
        observations: &[Observation],
        associator: &Associator,
    ) -> Result<Vec<Outcome>> {
        for (i, z) in observations.iter().enumerate() {
            z.validate(i)?;
        }
        associator.validate()?;
        self.p.mirror_pose_rows();
        let (pairs, mut outcomes) = match *associator {
            Associator::NearestNeighbour(gates) => self.nearest_neighbour(observations, &gates),
            Associator::JointCompatibility {
                gates,
                confidence,
                max_nodes,
            } => self.jcbb(observations, &gates, confidence, max_nodes),
        };
        self.update_associated(&pairs)?;
        for (i, z) in observations.iter().enumerate() {
            if let Outcome::NewLandmark { .. } = outcomes[i] {
                let id = self.augment(z)?;
                outcomes[i] = Outcome::NewLandmark { id };
            }
        }
        Ok(outcomes)
    }

    /// Updates with observations of known landmark ids; ids the filter has not seen start new
    /// landmarks (with that id). Every pairing is applied, whatever its NIS (reported in each
    /// [`Outcome::Associated`]); [`Slam::observe_known_gated`] drops implausible ones.
    ///
    /// Ids given here and ids the filter assigns ([`Slam::observe`], [`Slam::augment`]) share
    /// one map but never collide: an id the filter assigned is [`Error::IdCollision`] here, and
    /// the filter assigns only ids above every id in use.
    pub fn observe_known(&mut self, observations: &[(u64, Observation)]) -> Result<Vec<Outcome>> {
        self.observe_known_gated(observations, f64::INFINITY)
    }

    /// [`Slam::observe_known`], but a pairing whose NIS reaches `gate` (e.g. the χ² 99.9 %
    /// quantile for 2 degrees of freedom, 13.8) is [`Outcome::Rejected`] with its NIS and not
    /// applied: a wrong id then cannot corrupt the map. `gate` must be positive (infinite: no
    /// gate).
    pub fn observe_known_gated(
        &mut self,
        observations: &[(u64, Observation)],
        gate: f64,
    ) -> Result<Vec<Outcome>> {
        if gate.is_nan() || gate <= 0.0 {
            return invalid("known-association gate", gate, "must be > 0");
        }
        self.p.mirror_pose_rows();
        for (i, (id, z)) in observations.iter().enumerate() {
            z.validate(i)?;
            if self.assigned.contains(id) {
                return Err(Error::IdCollision(*id));
            }
        }
        let mut pairs = Vec::new();
        let mut outcomes = Vec::with_capacity(observations.len());
        for (i, (id, z)) in observations.iter().enumerate() {
            match self.index_of(*id) {
                Ok(k) => {
                    let nis = self.score(k, z).map_or(f64::INFINITY, |s| s.0.nis);
                    if nis < gate {
                        pairs.push((i, k, *z));
                        outcomes.push(Outcome::Associated { id: *id, nis });
                    } else {
                        outcomes.push(Outcome::Rejected { nis });
                    }
                }
                Err(_) => outcomes.push(Outcome::NewLandmark { id: *id }),
            }
        }
        self.update_associated(&pairs)?;
        for (i, (id, z)) in observations.iter().enumerate() {
            if matches!(outcomes[i], Outcome::NewLandmark { .. }) && self.index_of(*id).is_err() {
                self.augment_with_id(z, *id);
            }
        }
        Ok(outcomes)
    }

    fn nearest_neighbour(
        &self,
        observations: &[Observation],
        gates: &Gates,
    ) -> (Vec<(usize, usize, Observation)>, Vec<Outcome>) {
        let mut pairs = Vec::new();
        let limit = Self::skip_limit(gates, gates.accept);
        let outcomes = observations
            .iter()
            .enumerate()
            .map(|(i, z)| {
                let (mut best, mut best_k, mut outer) = (f64::INFINITY, None, f64::INFINITY);
                for k in 0..self.ids.len() {
                    if self.beyond(k, z, limit) {
                        continue;
                    }
                    let Some((scored, _)) = self.score(k, z) else {
                        continue;
                    };
                    let nis = scored.nis;
                    if nis < gates.accept && nis + scored.log_det() < best {
                        best = nis + scored.log_det();
                        best_k = Some((k, nis));
                    }
                    outer = outer.min(self.new_landmark_nis(k, z, nis, gates));
                }
                match best_k {
                    Some((k, nis)) => {
                        pairs.push((i, k, *z));
                        Outcome::Associated {
                            id: self.ids[k],
                            nis,
                        }
                    }
                    None if outer > gates.new_landmark => Outcome::NewLandmark { id: u64::MAX },
                    None => Outcome::Rejected { nis: outer },
                }
            })
            .collect();
        (pairs, outcomes)
    }

    fn jcbb(
        &self,
        observations: &[Observation],
        gates: &Gates,
        confidence: f64,
        max_nodes: usize,
    ) -> (Vec<(usize, usize, Observation)>, Vec<Outcome>) {
        let individual_gate = chi2_quantile_even(2, confidence);
        let limit = Self::skip_limit(gates, individual_gate);
        // Individually compatible candidates per observation, and each one's smallest NIS.
        let mut candidates = Vec::with_capacity(observations.len());
        let mut nearest = Vec::with_capacity(observations.len());
        for z in observations {
            let mut c = Vec::new();
            let mut outer = f64::INFINITY;
            for k in 0..self.ids.len() {
                if self.beyond(k, z, limit) {
                    continue;
                }
                let Some((scored, block)) = self.score(k, z) else {
                    continue;
                };
                let own = scored.nis;
                if own < individual_gate {
                    c.push((k, block));
                }
                outer = outer.min(self.new_landmark_nis(k, z, own, gates));
            }
            candidates.push(c);
            nearest.push(outer);
        }
        let mut search = Search {
            slam_p: &self.p,
            candidates: &candidates,
            best: Vec::new(),
            best_nis: f64::INFINITY,
            nodes: 0,
            max_nodes,
            confidence,
        };
        let mut current = vec![None; observations.len()];
        search.branch(0, &mut current, &mut Vec::new());
        let best = search.best;
        let mut pairs = Vec::new();
        let outcomes = (0..observations.len())
            .map(|i| match best.get(i).copied().flatten() {
                Some(c) => {
                    let (k, block) = candidates[i][c];
                    let nis = block_nis(&self.p, &block).map_or(f64::INFINITY, |v| v.nis);
                    pairs.push((i, k, observations[i]));
                    Outcome::Associated {
                        id: self.ids[k],
                        nis,
                    }
                }
                None if nearest[i] > gates.new_landmark => Outcome::NewLandmark { id: u64::MAX },
                None => Outcome::Rejected { nis: nearest[i] },
            })
            .collect();
        (pairs, outcomes)
    }
}

/// Branch-and-bound state: `current[i]` is the candidate index paired with observation `i`.
struct Search<'a> {
    slam_p: &'a crate::covariance::Covariance,
    candidates: &'a [Vec<(usize, Block)>],
    best: Vec<Option<usize>>,
    best_nis: f64,
    nodes: usize,
    max_nodes: usize,
    confidence: f64,
}

impl Search<'_> {
    fn pairings(h: &[Option<usize>]) -> usize {
        h.iter().filter(|c| c.is_some()).count()
    }

    fn joint_nis(&self, blocks: &[Block]) -> Option<f64> {
        if blocks.is_empty() {
            return Some(0.0);
        }
        let s = innovation_covariance_only(self.slam_p, blocks);
        let v: Vec<f64> = blocks.iter().flat_map(|b| b.innovation).collect();
        nis(&s, &v).map(|x| x.0)
    }

    fn branch(&mut self, i: usize, current: &mut Vec<Option<usize>>, blocks: &mut Vec<Block>) {
        self.nodes += 1;
        if self.nodes > self.max_nodes {
            return;
        }
        let n = self.candidates.len();
        if i == n {
            let (pairs, best_pairs) = (Self::pairings(current), Self::pairings(&self.best));
            let joint = self.joint_nis(blocks).unwrap_or(f64::INFINITY);
            if pairs > best_pairs || (pairs == best_pairs && joint < self.best_nis) {
                self.best = current.clone();
                self.best_nis = joint;
            }
            return;
        }
        for c in 0..self.candidates[i].len() {
            let (k, block) = self.candidates[i][c];
            // One landmark per observation set.
            if current
                .iter()
                .enumerate()
                .any(|(j, cj)| cj.is_some_and(|cj| self.candidates[j][cj].0 == k))
            {
                continue;
            }
            blocks.push(block);
            let gate = chi2_quantile_even(2 * blocks.len(), self.confidence);
            if self.joint_nis(blocks).is_some_and(|nis| nis < gate) {
                current[i] = Some(c);
                self.branch(i + 1, current, blocks);
                current[i] = None;
            }
            blocks.pop();
        }
        // Leave observation i unpaired, if that can still beat the best.
        if Self::pairings(current) + (n - i - 1) >= Self::pairings(&self.best) {
            self.branch(i + 1, current, blocks);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{block_nis, nis};
    use crate::covariance::Covariance;
    use crate::update::{Block, innovation_covariance_only};
    use proptest::prelude::*;

    #[test]
    fn a_landmark_far_from_the_observation_is_skipped_and_a_near_one_is_not() {
        use crate::models::{FrontSteered, Observation, Pose};
        let origin = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        let mut slam =
            crate::Slam::new(FrontSteered::default(), origin, crate::Options::default()).unwrap();
        slam.augment(&Observation {
            range: 10.0,
            bearing: 0.0,
        })
        .unwrap();
        let (far, near) = (
            Observation {
                range: 30.0,
                bearing: 0.0,
            },
            Observation {
                range: 10.05,
                bearing: 0.0,
            },
        );
        assert!(slam.beyond(0, &far, 25.0));
        assert!(!slam.beyond(0, &near, 25.0));
        assert!(!slam.beyond(0, &far, f64::INFINITY));
    }

    proptest! {
        /// The closed-form 2 × 2 score is the general one, bit for bit, including where `S` is
        /// not positive definite (negative noise).
        #[test]
        fn block_nis_is_the_general_nis(
            a in prop::collection::vec(-2.0..2.0f64, 49),
            h in prop::collection::vec(-3.0..3.0f64, 10),
            v in (-5.0..5.0f64, -3.0..3.0f64),
            noise in (-1.0..1.0f64, -0.1..0.1f64),
            landmark in 0usize..2,
        ) {
            // P = A Aᵀ over a 7-dimensional state (pose and two landmarks).
            let mut p = Covariance::zeros(7);
            for i in 0..7 {
                for j in 0..7 {
                    p.set(i, j, (0..7).map(|k| a[i * 7 + k] * a[j * 7 + k]).sum());
                }
            }
            let c = 3 + 2 * landmark;
            let block = Block {
                cols: [0, 1, 2, c, c + 1],
                h: [std::array::from_fn(|k| h[k]), std::array::from_fn(|k| h[5 + k])],
                innovation: [v.0, v.1],
                noise: [[noise.0, 0.0], [0.0, noise.1]],
            };
            let general = nis(&innovation_covariance_only(&p, &[block]), &block.innovation);
            let scored = block_nis(&p, &block).map(|s| (s.nis, s.log_det()));
            prop_assert_eq!(scored, general);
        }

        /// The range-row bound never skips a landmark whose NIS is within the limit: after
        /// random landmarks and motion, every landmark `beyond` says exceeds a limit has a
        /// larger NIS (or no positive definite `S`).
        #[test]
        fn the_range_bound_skips_only_landmarks_beyond_the_limit(
            landmarks in prop::collection::vec((0.5..40.0f64, -3.1..3.1f64), 1..12),
            controls in prop::collection::vec((0.0..4.0f64, -0.5..0.5f64), 0..40),
            observations in prop::collection::vec((0.1..50.0f64, -3.1..3.1f64), 1..8),
            limit in prop_oneof![Just(4.0), Just(5.991), Just(25.0), 0.01..100.0f64],
        ) {
            use crate::models::{FrontSteered, Observation, Pose, SpeedSteer};
            let origin = Pose { x: 0.0, y: 0.0, phi: 0.0 };
            let mut slam =
                crate::Slam::new(FrontSteered::default(), origin, crate::Options::default()).unwrap();
            for &(range, bearing) in &landmarks {
                slam.augment(&Observation { range, bearing }).unwrap();
            }
            for &(speed, steer) in &controls {
                slam.predict(&SpeedSteer { speed, steer }, 0.1).unwrap();
            }
            // As `observe` does before it scores.
            slam.p.mirror_pose_rows();
            for &(range, bearing) in &observations {
                let z = Observation { range, bearing };
                for k in 0..landmarks.len() {
                    if slam.beyond(k, &z, limit) {
                        let nis = slam.score(k, &z).map_or(f64::INFINITY, |s| s.0.nis);
                        prop_assert!(nis > limit, "landmark {k}: NIS {nis}, limit {limit}");
                    }
                }
            }
        }
    }
}
