//! The augmented EKF: state `[x, y, φ, m₁x, m₁y, …]`, covariance `P`.

use crate::covariance::Covariance;
use crate::error::{Error, Result};
use crate::models::{
    Motion, MotionModel, Observation, Pose, check_step, inverse_observe, observe, observe_point,
    wrap,
};
use crate::unscented;
use crate::update::{Block, apply, prepare, update};
use nalgebra::Matrix3;

/// Range and bearing noise, `R = diag(σ_r², σ_θ²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObservationNoise {
    /// σ_r, m (Bailey: 0.1).
    pub range: f64,
    /// σ_θ, rad (Bailey: 1°).
    pub bearing: f64,
}

impl Default for ObservationNoise {
    /// Bailey's simulator: σ_r = 0.1 m, σ_θ = 1°.
    fn default() -> Self {
        Self {
            range: 0.1,
            bearing: 1f64.to_radians(),
        }
    }
}

impl ObservationNoise {
    /// `R = diag(σ_r², σ_θ²)`.
    pub fn matrix(&self) -> [[f64; 2]; 2] {
        [[self.range.powi(2), 0.0], [0.0, self.bearing.powi(2)]]
    }

    /// Both σ finite and positive ([`Error::InvalidNoise`] otherwise).
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [("range", self.range), ("bearing", self.bearing)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidNoise { name, value });
            }
        }
        Ok(())
    }
}

/// How associated observations are applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UpdateMode {
    /// All observations stacked in one update.
    #[default]
    Batch,
    /// One at a time, re-linearising at the updated state after each (Bailey's sequential
    /// update).
    Sequential,
    /// One at a time at the batch's linearisation point: algebraically the batch update.
    SequentialFixedLinearisation,
}

/// How the covariance is updated, in every [`UpdateMode`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CovarianceUpdate {
    /// `P ← P − W₁W₁ᵀ`: a rank-m downdate, exact for the optimal gain and exactly symmetric.
    #[default]
    Downdate,
    /// Joseph's form `P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ`, symmetrised: valid for any gain and
    /// more robust to rounding; slower (O(n²m) instead of a downdate).
    Joseph,
}

/// Filter options.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Options {
    /// Observation noise.
    pub noise: ObservationNoise,
    /// Update mode: batch or sequential.
    pub mode: UpdateMode,
    /// The covariance update's form.
    pub covariance_update: CovarianceUpdate,
    /// Where the Jacobians are evaluated (Bailey: the current estimate).
    pub jacobians: Jacobians,
    /// Adds the second-order terms of the range–bearing model to each innovation and its
    /// covariance (Gelb's second-order filter; Bailey: off). The range is curved in the
    /// vehicle–landmark offset with radius `r`: with metres of pose uncertainty (at a loop
    /// closure) or a landmark a few metres away, the first-order model claims a range accuracy
    /// the geometry does not have, and the update grows overconfident.
    pub second_order: bool,
}

impl Options {
    /// Noise finite and positive; [`Options::second_order`] off under [`Jacobians::Unscented`].
    fn validate(&self) -> Result<()> {
        self.noise.validate()?;
        if self.second_order && self.jacobians == Jacobians::Unscented {
            return Err(Error::IncompatibleOptions(
                "second_order adds what the unscented transform already carries; turn one off",
            ));
        }
        Ok(())
    }
}

/// Where the filter evaluates its Jacobians.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Jacobians {
    /// At the current estimate: the textbook EKF and Bailey's simulator.
    #[default]
    Current,
    /// First-estimates Jacobians (Huang, Mourikis & Roumeliotis, ICRA 2008): each landmark's
    /// observation Jacobian at the landmark's first estimate, and every Jacobian's pose at the
    /// predicted pose (before that step's update), so that the motion Jacobian after an update
    /// spans the displacement from the predicted pose. The textbook EKF evaluates Jacobians of
    /// one quantity at different estimates; the linearised system then "observes" the global
    /// heading, which no range–bearing sensor can, and the filter grows optimistic over long
    /// runs. These points keep the heading unobservable. Innovations still use the current
    /// estimate. Requires the displacement structure documented at [`MotionModel`].
    FirstEstimates,
    /// No analytic Jacobians: UKF-SLAM. Every step linearises by the unscented transform, over
    /// the states it touches: pose and control noise (prediction), pose and landmark (each
    /// observation), pose and observation noise (a new landmark). The transform's moments are
    /// written as a linear model whose residual covariance joins the noise (the
    /// linear-regression form of the UKF), so association, update modes and O(n) predictions
    /// are the EKF's. Bailey's `ukfslam` is the semantic reference. The transform is already
    /// exact to second order, so [`Options::second_order`] must be off; the point-form
    /// new-landmark test ([`crate::Gates::new_landmark_as_point`]) stays analytic.
    Unscented,
}

/// An augmented-state EKF-SLAM filter over point landmarks with stable ids.
#[derive(Clone)]
pub struct Slam<M: MotionModel<C>, const C: usize = 2> {
    pub(crate) motion: M,
    pub(crate) options: Options,
    pub(crate) x: Vec<f64>,
    pub(crate) p: Covariance,
    pub(crate) ids: Vec<u64>,
    /// Each landmark's position when it entered the state ([`Jacobians::FirstEstimates`]).
    first_estimates: Vec<[f64; 2]>,
    /// How far updates moved the position since the last prediction.
    update_shift: [f64; 2],
    /// Above every id in use: the next id the filter assigns.
    next_id: u64,
    /// The ids the filter assigned itself (never the caller's known-association ids).
    pub(crate) assigned: std::collections::BTreeSet<u64>,
}

impl<M: MotionModel<C>, const C: usize> Slam<M, C> {
    /// A filter at `pose` with zero pose covariance and no landmarks.
    pub fn new(motion: M, pose: Pose, options: Options) -> Result<Self> {
        options.validate()?;
        let mut x = Vec::with_capacity(64);
        x.extend([pose.x, pose.y, wrap(pose.phi)]);
        Ok(Self {
            motion,
            options,
            x,
            p: Covariance::zeros(3),
            ids: Vec::new(),
            first_estimates: Vec::new(),
            update_shift: [0.0; 2],
            next_id: 0,
            assigned: std::collections::BTreeSet::new(),
        })
    }

    /// The options in force.
    pub fn options(&self) -> Options {
        self.options
    }

    /// Changes the options (noise, update mode, covariance form) from the next update on.
    pub fn set_options(&mut self, options: Options) -> Result<()> {
        options.validate()?;
        self.options = options;
        Ok(())
    }

    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        Pose {
            x: self.x[0],
            y: self.x[1],
            phi: self.x[2],
        }
    }

    /// The pose covariance.
    pub fn pose_covariance(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::from_fn(|i, j| self.p.get(i, j))
    }

    /// Landmarks as `(id, [x, y])`, in the order they entered the state.
    pub fn landmarks(&self) -> impl Iterator<Item = (u64, [f64; 2])> + '_ {
        self.ids
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, [self.x[3 + 2 * k], self.x[4 + 2 * k]]))
    }

    /// The covariance of landmark `id`.
    pub fn landmark_covariance(&self, id: u64) -> Result<nalgebra::Matrix2<f64>> {
        let c = 3 + 2 * self.index_of(id)?;
        Ok(nalgebra::Matrix2::from_fn(|i, j| self.p.get(c + i, c + j)))
    }

    /// The full state and covariance (for inspection and tests).
    pub fn state(&self) -> (&[f64], nalgebra::DMatrix<f64>) {
        (&self.x, self.p.to_matrix())
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the map is empty.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    pub(crate) fn index_of(&self, id: u64) -> Result<usize> {
        self.ids
            .iter()
            .position(|&i| i == id)
            .ok_or(Error::UnknownLandmark(id))
    }

    /// Prediction: moves the pose and updates the pose block and the pose–map cross-covariances
    /// only (O(n)): `P_vv ← G_v P_vv G_vᵀ + G_u Q G_uᵀ`, `P_vm ← G_v P_vm`. With
    /// [`Jacobians::FirstEstimates`], `G_v` spans the displacement from the pose predicted
    /// before the last update.
    pub fn predict(&mut self, control: &M::Control, dt: f64) -> Result<()> {
        check_step(dt, &M::components(control))?;
        let (pose, gv, new_vv) = if self.options.jacobians == Jacobians::Unscented {
            unscented::motion(&self.motion, &self.pose(), &self.pose_block(), control, dt)
        } else {
            self.linearised_motion(control, dt)
        };
        self.update_shift = [0.0; 2];
        // Cross-covariances P_vm ← G_v P_vm, in place.
        self.p.transform_pose_rows(&gv);
        for (i, j) in (0..3).flat_map(|i| (0..3).map(move |j| (i, j))) {
            self.p.set(i, j, 0.5 * (new_vv[i][j] + new_vv[j][i]));
        }
        self.x[0] = pose.x;
        self.x[1] = pose.y;
        self.x[2] = pose.phi;
        Ok(())
    }

    /// The EKF's prediction: the new pose, `G_v` and `G_v P_vv G_vᵀ + G_u Q G_uᵀ`. With
    /// [`Jacobians::FirstEstimates`], `G_v` spans the displacement from the pose predicted
    /// before the last update.
    fn linearised_motion(
        &self,
        control: &M::Control,
        dt: f64,
    ) -> (Pose, Matrix3<f64>, [[f64; 3]; 3]) {
        let Motion {
            pose,
            wrt_pose: mut gv,
            wrt_control: gu,
        } = self.motion.step(&self.pose(), control, dt);
        if self.options.jacobians == Jacobians::FirstEstimates {
            // ∂(x', y')/∂φ = J·(p̂(k+1|k) − p̂(k|k−1)) = J·(displacement + update shift).
            gv[(0, 2)] -= self.update_shift[1];
            gv[(1, 2)] += self.update_shift[0];
        }
        let q = self.motion.noise(control);
        // Each entry summed term by term in one fixed order (not as matrix products), so that
        // results are the same on every build.
        let pvv = self.pose_covariance();
        let mut new_vv = [[0.0; 3]; 3];
        for (i, row) in new_vv.iter_mut().enumerate() {
            for (j, out) in row.iter_mut().enumerate() {
                let mut acc = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        acc += gv[(i, a)] * pvv[(a, b)] * gv[(j, b)];
                    }
                }
                for a in 0..C {
                    for b in 0..C {
                        acc += gu[(i, a)] * q[(a, b)] * gu[(j, b)];
                    }
                }
                *out = acc;
            }
        }
        (pose, gv, new_vv)
    }

    /// `P_vv` as an array.
    fn pose_block(&self) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| self.p.get(i, j)))
    }

    /// In debug builds, that `P` is exactly symmetric after an update: every step writes both
    /// triangles from the same numbers, so any asymmetry is a bug, not rounding. (A prediction
    /// writes each entry and its mirror in one statement, and is not checked.)
    fn debug_assert_symmetric(&self) {
        if cfg!(debug_assertions) {
            let n = self.p.dim();
            for i in 0..n {
                for j in 0..i {
                    debug_assert_eq!(
                        self.p.get(i, j).to_bits(),
                        self.p.get(j, i).to_bits(),
                        "P[{i}][{j}] = {} but P[{j}][{i}] = {}",
                        self.p.get(i, j),
                        self.p.get(j, i)
                    );
                }
            }
        }
    }

    /// Adds a landmark seen at `z` with the full cross-covariances:
    /// `P_mm = G_v P_vv G_vᵀ + G_z R G_zᵀ`, `P_m· = G_v P_v·`. Returns its new id.
    pub fn augment(&mut self, z: &Observation) -> Result<u64> {
        z.validate(0)?;
        self.p.mirror_pose_rows();
        let id = self.next_id;
        self.augment_with_id(z, id);
        self.assigned.insert(id);
        Ok(id)
    }

    /// The augmentation of [`Slam::augment`] under a given id, after the caller has mirrored the
    /// pose columns (every public entry point that reads map rows does it first).
    pub(crate) fn augment_with_id(&mut self, z: &Observation, id: u64) {
        let r = self.options.noise.matrix();
        let (m, gv, pmm) = if self.options.jacobians == Jacobians::Unscented {
            unscented::new_landmark(&self.pose(), &self.pose_block(), z, &r)
        } else {
            let (m, gv, gz) = inverse_observe(&self.pose(), z);
            (
                m,
                gv,
                linearised_landmark_covariance(&self.pose_block(), &gv, &gz, &r),
            )
        };
        let n = self.p.dim();
        // G_v P_v· over all existing columns.
        let mut cross = [vec![0.0; n], vec![0.0; n]];
        for (row, out) in cross.iter_mut().enumerate() {
            for (k, g) in gv[row].iter().enumerate() {
                for (o, &p) in out.iter_mut().zip(self.p.row(k)) {
                    *o += g * p;
                }
            }
        }
        self.p.grow(2);
        for (i, row) in cross.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                self.p.set(n + i, j, v);
                self.p.set(j, n + i, v);
            }
        }
        let off = 0.5 * (pmm[0][1] + pmm[1][0]);
        self.p.set(n, n, pmm[0][0]);
        self.p.set(n + 1, n + 1, pmm[1][1]);
        self.p.set(n, n + 1, off);
        self.p.set(n + 1, n, off);
        self.x.extend(m);
        self.first_estimates.push(m);
        self.ids.push(id);
        self.next_id = self.next_id.max(id + 1);
    }

    /// The linearised observation of landmark `k` (state index) against `z`.
    pub(crate) fn block(&self, k: usize, z: &Observation) -> (Block, Observation) {
        self.block_at(&self.x, &self.p, k, z, &self.pose())
    }

    /// The observation block of landmark `k` against `z` at state `x` with covariance `p`:
    /// innovation (bearing wrapped) at `x`; Jacobian at `x`, or with first-estimates Jacobians
    /// at `jacobian_pose` and the landmark's first estimate; second-order terms if enabled.
    fn block_at(
        &self,
        x: &[f64],
        p: &Covariance,
        k: usize,
        z: &Observation,
        jacobian_pose: &Pose,
    ) -> (Block, Observation) {
        let c = 3 + 2 * k;
        let (pose, m) = (pose_of(x), [x[c], x[c + 1]]);
        if self.options.jacobians == Jacobians::Unscented {
            return unscented_block(p, c, &pose, m, z, self.options.noise.matrix());
        }
        let (predicted, mut hp, mut hm) = observe(&pose, m);
        if self.options.jacobians == Jacobians::FirstEstimates {
            (_, hp, hm) = observe(jacobian_pose, self.first_estimates[k]);
        }
        let innovation = [
            z.range - predicted.range,
            wrap(z.bearing - predicted.bearing),
        ];
        let mut block = landmark_block(c, hp, hm, innovation, self.options.noise.matrix());
        if self.options.second_order {
            let offset = [m[0] - pose.x, m[1] - pose.y];
            let (bias, extra) = second_order_terms(offset, relative_covariance(p, c));
            for ((v, b), (noise, e)) in block
                .innovation
                .iter_mut()
                .zip(bias)
                .zip(block.noise.iter_mut().zip(extra))
            {
                *v -= b;
                noise[0] += e[0];
                noise[1] += e[1];
            }
            block.innovation[1] = wrap(block.innovation[1]);
        }
        (block, predicted)
    }

    /// The observation of landmark `k` as a point in the vehicle frame
    /// ([`crate::models::observe_point`]): innovation `point(z) − q`, noise carried into that
    /// frame, Jacobian at the same points as [`Self::block`].
    pub(crate) fn point_block(&self, k: usize, z: &Observation) -> Block {
        let c = 3 + 2 * k;
        let pose = self.pose();
        let (q, mut hp, mut hm) = observe_point(&pose, [self.x[c], self.x[c + 1]]);
        if self.options.jacobians == Jacobians::FirstEstimates {
            (_, hp, hm) = observe_point(&pose, self.first_estimates[k]);
        }
        // The observed point, and its noise carried from (r, θ), seen from the vehicle itself.
        let vehicle = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        let (measured, _, g) = inverse_observe(&vehicle, z);
        let r = self.options.noise.matrix();
        let noise = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..2).map(|a| g[i][a] * r[a][a] * g[j][a]).sum())
        });
        landmark_block(c, hp, hm, [measured[0] - q[0], measured[1] - q[1]], noise)
    }

    /// Updates with observations already associated to landmark indices, in the configured
    /// mode, after the caller has mirrored the pose columns (association needed them first).
    /// Leaves the filter unchanged on error.
    pub(crate) fn update_associated(
        &mut self,
        pairs: &[(usize, usize, Observation)],
    ) -> Result<()> {
        if pairs.is_empty() {
            return Ok(());
        }
        let fail = |e: crate::update::NotPositiveDefinite, map: &dyn Fn(usize) -> usize| {
            Error::NotPositiveDefinite {
                observation: e.block.map(map),
            }
        };
        let form = self.options.covariance_update;
        let linearised: Vec<Block> = pairs.iter().map(|(_, k, z)| self.block(*k, z).0).collect();
        let relinearise = match self.options.mode {
            UpdateMode::Batch => {
                // Only the factorisation can fail, and it runs before anything changes.
                let prepared =
                    prepare(&self.p, &linearised).map_err(|e| fail(e, &|b| pairs[b].0))?;
                let before = [self.x[0], self.x[1]];
                apply(&mut self.x, &mut self.p, &prepared, form);
                self.x[2] = wrap(self.x[2]);
                self.note_shift(before);
                self.debug_assert_symmetric();
                return Ok(());
            }
            UpdateMode::Sequential => true,
            UpdateMode::SequentialFixedLinearisation => false,
        };
        // Sequential steps depend on each other: work on a copy so a failure changes nothing.
        let (x0, mut x, mut p) = (self.x.clone(), self.x.clone(), self.p.clone());
        for ((obs, k, z), fixed) in pairs.iter().zip(&linearised) {
            let block = if relinearise {
                self.block_at(&x, &p, *k, z, &pose_of(&x0)).0
            } else {
                // The fixed linear model's innovation at the current state.
                let delta: Vec<f64> = x.iter().zip(&x0).map(|(a, b)| a - b).collect();
                let hd = fixed.apply(&delta);
                Block {
                    innovation: [fixed.innovation[0] - hd[0], fixed.innovation[1] - hd[1]],
                    ..*fixed
                }
            };
            update(&mut x, &mut p, &[block], form).map_err(|e| fail(e, &|_| *obs))?;
            x[2] = wrap(x[2]);
        }
        x[2] = wrap(x[2]);
        let before = [self.x[0], self.x[1]];
        self.x = x;
        self.p = p;
        self.note_shift(before);
        self.debug_assert_symmetric();
        Ok(())
    }

    fn note_shift(&mut self, before: [f64; 2]) {
        self.update_shift[0] += self.x[0] - before[0];
        self.update_shift[1] += self.x[1] - before[1];
    }
}

/// `G_v P_vv G_vᵀ + G_z R G_zᵀ`, each entry summed in the order the filter always used.
fn linearised_landmark_covariance(
    pvv: &[[f64; 3]; 3],
    gv: &[[f64; 3]; 2],
    gz: &[[f64; 2]; 2],
    r: &[[f64; 2]; 2],
) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut acc = 0.0;
            for a in 0..3 {
                let cross: f64 = (0..3).map(|k| gv[i][k] * pvv[k][a]).sum();
                acc += cross * gv[j][a];
            }
            for a in 0..2 {
                for b in 0..2 {
                    acc += gz[i][a] * r[a][b] * gz[j][b];
                }
            }
            acc
        })
    })
}

fn pose_of(x: &[f64]) -> Pose {
    Pose {
        x: x[0],
        y: x[1],
        phi: x[2],
    }
}

/// A block over the pose columns and landmark columns `c, c + 1`.
fn landmark_block(
    c: usize,
    hp: [[f64; 3]; 2],
    hm: [[f64; 2]; 2],
    innovation: [f64; 2],
    noise: [[f64; 2]; 2],
) -> Block {
    Block {
        cols: [0, 1, 2, c, c + 1],
        h: std::array::from_fn(|r| [hp[r][0], hp[r][1], hp[r][2], hm[r][0], hm[r][1]]),
        innovation,
        noise,
    }
}

/// The unscented observation block of the landmark at columns `c, c + 1`: the transform over
/// pose and landmark as a linear model, its residual covariance added to the noise `r`.
fn unscented_block(
    p: &Covariance,
    c: usize,
    pose: &Pose,
    m: [f64; 2],
    z: &Observation,
    r: [[f64; 2]; 2],
) -> (Block, Observation) {
    let cols = [0, 1, 2, c, c + 1];
    let joint = std::array::from_fn(|i| std::array::from_fn(|j| p.get(cols[i], cols[j])));
    let (predicted, h, residual) = unscented::observation(pose, m, &joint);
    let block = Block {
        cols,
        h,
        innovation: [z.range - predicted[0], wrap(z.bearing - predicted[1])],
        noise: std::array::from_fn(|i| std::array::from_fn(|j| r[i][j] + residual[i][j])),
    };
    let predicted = Observation {
        range: predicted[0],
        bearing: predicted[1],
    };
    (block, predicted)
}

/// The covariance of the vehicle–landmark offset `m − p` (landmark columns `c, c + 1`):
/// `P_mm + P_pp − P_mp − P_pm`.
fn relative_covariance(p: &Covariance, c: usize) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            p.get(c + i, c + j) + p.get(i, j) - p.get(i, c + j) - p.get(c + i, j)
        })
    })
}

/// Gelb's second-order terms of the range–bearing model in the offset `d = m − p` with
/// covariance `C` (the model is linear in the heading): the mean `½ tr(∇²h_a C)` and the
/// covariance `½ tr(∇²h_a C ∇²h_b C)` for `h = (range, bearing)`.
pub(crate) fn second_order_terms(d: [f64; 2], c: [[f64; 2]; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    use nalgebra::Matrix2;
    let (dx, dy) = (d[0], d[1]);
    let r2 = dx * dx + dy * dy;
    let (r3, r4) = (r2 * r2.sqrt(), r2 * r2);
    let range = Matrix2::new(dy * dy, -dx * dy, -dx * dy, dx * dx) / r3;
    let bearing = Matrix2::new(
        2.0 * dx * dy,
        dy * dy - dx * dx,
        dy * dy - dx * dx,
        -2.0 * dx * dy,
    ) / r4;
    let c = Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1]);
    let hc = [range * c, bearing * c];
    let bias = std::array::from_fn(|a| 0.5 * hc[a].trace());
    let covariance =
        std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (hc[a] * hc[b]).trace()));
    (bias, covariance)
}

#[cfg(test)]
mod tests {
    use super::second_order_terms;
    use crate::models::wrap;

    /// Mean and covariance of `(range, bearing)` of `d ~ N(mean, c)`, by a 281 × 281 grid over
    /// ±7σ of the whitened offset (exact to far below the differences tested).
    fn exact_moments(mean: [f64; 2], c: [[f64; 2]; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
        let l00 = c[0][0].sqrt();
        let l10 = c[1][0] / l00;
        let l11 = (c[1][1] - l10 * l10).sqrt();
        let bearing0 = mean[1].atan2(mean[0]);
        let step = 0.05;
        let (mut w_sum, mut m, mut s) = (0.0, [0.0; 2], [[0.0; 2]; 2]);
        let mut samples = Vec::new();
        for i in -140..=140 {
            for j in -140..=140 {
                let (u, v) = (i as f64 * step, j as f64 * step);
                let w = (-0.5 * (u * u + v * v)).exp();
                let d = [mean[0] + l00 * u, mean[1] + l10 * u + l11 * v];
                let h = [d[0].hypot(d[1]), wrap(d[1].atan2(d[0]) - bearing0)];
                w_sum += w;
                m[0] += w * h[0];
                m[1] += w * h[1];
                samples.push((w, h));
            }
        }
        m = [m[0] / w_sum, m[1] / w_sum];
        for (w, h) in samples {
            let e = [h[0] - m[0], h[1] - m[1]];
            for a in 0..2 {
                for b in 0..2 {
                    s[a][b] += w * e[a] * e[b] / w_sum;
                }
            }
        }
        ([m[0], m[1] + bearing0], s)
    }

    /// Against the exact moments of a landmark 5 m away with about a metre of offset
    /// uncertainty: the second-order mean is several times closer than the first-order one, the
    /// bearing variance closer, and the range variance over- rather than under-stated (the
    /// truncated filter drops third-order terms that reduce it), which errs on the safe side.
    #[test]
    fn second_order_terms_against_the_exact_moments() {
        let (d, c) = ([4.0, 3.0], [[0.8, 0.3], [0.3, 0.5]]);
        let (exact_mean, exact_cov) = exact_moments(d, c);
        let (r, bearing) = (5.0, 3f64.atan2(4.0));
        let h = [[d[0] / r, d[1] / r], [-d[1] / (r * r), d[0] / (r * r)]];
        let first_cov = |a: usize, b: usize| -> f64 {
            (0..2)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .map(|(i, j)| h[a][i] * c[i][j] * h[b][j])
                .sum()
        };
        let (bias, extra) = second_order_terms(d, c);
        let first_mean = [r, bearing];
        for a in 0..2 {
            let first = (exact_mean[a] - first_mean[a]).abs();
            let second = (exact_mean[a] - first_mean[a] - bias[a]).abs();
            assert!(second < 0.25 * first, "mean {a}: {second} vs {first}");
        }
        let bearing_first = (exact_cov[1][1] - first_cov(1, 1)).abs();
        let bearing_second = (exact_cov[1][1] - first_cov(1, 1) - extra[1][1]).abs();
        assert!(bearing_second < 0.8 * bearing_first);
        assert!(first_cov(0, 0) + extra[0][0] > exact_cov[0][0]);
        let det = extra[0][0] * extra[1][1] - extra[0][1] * extra[1][0];
        assert!(extra[0][0] > 0.0 && det >= 0.0, "positive semi-definite");
        // In the small-uncertainty limit the range bias is exactly ½ tr(∇²r C), and the extra
        // covariance vanishes with the square of C.
        let tiny = [[0.008, 0.003], [0.003, 0.005]];
        let (exact_mean, _) = exact_moments(d, tiny);
        let (bias, tiny_extra) = second_order_terms(d, tiny);
        assert!(((exact_mean[0] - r) / bias[0] - 1.0).abs() < 0.01);
        assert!((tiny_extra[0][0] / extra[0][0] - 1e-4).abs() < 1e-12);
    }
}
