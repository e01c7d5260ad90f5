//! The augmented EKF: state `[x, y, φ, m₁x, m₁y, …]`, covariance `P`.

use crate::covariance::Covariance;
use crate::error::{Error, Result};
use crate::models::{MotionModel, Observation, Pose, inverse_observe, observe, wrap};
use crate::update::{Block, apply, prepare, update};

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
    pub(crate) fn matrix(&self) -> [[f64; 2]; 2] {
        [[self.range.powi(2), 0.0], [0.0, self.bearing.powi(2)]]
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

/// Filter options.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Options {
    /// Observation noise.
    pub noise: ObservationNoise,
    /// Update mode.
    pub mode: UpdateMode,
    /// Joseph-form covariance update (valid for any gain; slower).
    pub joseph: bool,
}

/// An augmented-state EKF-SLAM filter over point landmarks with stable ids.
#[derive(Clone)]
pub struct Slam<M: MotionModel> {
    pub(crate) motion: M,
    pub(crate) options: Options,
    pub(crate) x: Vec<f64>,
    pub(crate) p: Covariance,
    pub(crate) ids: Vec<u64>,
    next_id: u64,
}

impl<M: MotionModel> Slam<M> {
    /// A filter at `pose` with zero pose covariance and no landmarks.
    pub fn new(motion: M, pose: Pose, options: Options) -> Result<Self> {
        for (name, value) in [
            ("range", options.noise.range),
            ("bearing", options.noise.bearing),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidNoise { name, value });
            }
        }
        let mut x = Vec::with_capacity(64);
        x.extend([pose.x, pose.y, wrap(pose.phi)]);
        Ok(Self {
            motion,
            options,
            x,
            p: Covariance::zeros(3),
            ids: Vec::new(),
            next_id: 0,
        })
    }

    /// The options in force.
    pub fn options(&self) -> Options {
        self.options
    }

    /// Changes the options (noise, update mode, Joseph form) from the next update on.
    pub fn set_options(&mut self, options: Options) {
        self.options = options;
    }

    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        Pose {
            x: self.x[0],
            y: self.x[1],
            phi: self.x[2],
        }
    }

    /// The pose covariance (3×3, row-major).
    pub fn pose_covariance(&self) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| self.p.get(i, j)))
    }

    /// Landmarks as `(id, [x, y])`, in the order they entered the state.
    pub fn landmarks(&self) -> impl Iterator<Item = (u64, [f64; 2])> + '_ {
        self.ids
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, [self.x[3 + 2 * k], self.x[4 + 2 * k]]))
    }

    /// The covariance (2×2) of landmark `id`.
    pub fn landmark_covariance(&self, id: u64) -> Result<[[f64; 2]; 2]> {
        let k = self.index_of(id)?;
        let c = 3 + 2 * k;
        Ok([
            [self.p.get(c, c), self.p.get(c, c + 1)],
            [self.p.get(c + 1, c), self.p.get(c + 1, c + 1)],
        ])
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
    /// only (O(n)): `P_vv ← G_v P_vv G_vᵀ + G_u Q G_uᵀ`, `P_vm ← G_v P_vm`.
    pub fn predict(&mut self, control: &M::Control, dt: f64) -> Result<()> {
        let mut components = M::components(control);
        components.push(dt);
        if components.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFiniteControl(components));
        }
        let (pose, gv, gu) = self.motion.step(&self.pose(), control, dt);
        let q = self.motion.noise(control);
        let c = M::CONTROL_DIM;
        let n = self.p.dim();
        // Cross-covariances: rows 0..3 of P over the map columns 3..n.
        let mut cross = [vec![0.0; n - 3], vec![0.0; n - 3], vec![0.0; n - 3]];
        for (r, out) in cross.iter_mut().enumerate() {
            for (k, g) in gv[r].iter().enumerate() {
                for (o, &p) in out.iter_mut().zip(&self.p.row(k)[3..]) {
                    *o += g * p;
                }
            }
        }
        let pvv: [[f64; 3]; 3] = self.pose_covariance();
        let mut new_vv = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut acc = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        acc += gv[i][a] * pvv[a][b] * gv[j][b];
                    }
                }
                for a in 0..c {
                    for b in 0..c {
                        acc += gu[a][i] * q[a * c + b] * gu[b][j];
                    }
                }
                new_vv[i][j] = acc;
            }
        }
        for (i, j) in (0..3).flat_map(|i| (0..3).map(move |j| (i, j))) {
            self.p.set(i, j, 0.5 * (new_vv[i][j] + new_vv[j][i]));
        }
        for (i, row) in cross.iter().enumerate() {
            for (k, &v) in row.iter().enumerate() {
                self.p.set(i, 3 + k, v);
                self.p.set(3 + k, i, v);
            }
        }
        self.x[0] = pose.x;
        self.x[1] = pose.y;
        self.x[2] = pose.phi;
        Ok(())
    }

    /// Adds a landmark seen at `z` with the full cross-covariances:
    /// `P_mm = G_v P_vv G_vᵀ + G_z R G_zᵀ`, `P_m· = G_v P_v·`. Returns its new id.
    pub fn augment(&mut self, z: &Observation) -> Result<u64> {
        check_observation(0, z)?;
        let id = self.next_id;
        self.augment_with_id(z, id);
        Ok(id)
    }

    pub(crate) fn augment_with_id(&mut self, z: &Observation, id: u64) {
        let (m, gv, gz) = inverse_observe(&self.pose(), z);
        let n = self.p.dim();
        let r = self.options.noise.matrix();
        // G_v P_v· over all existing columns.
        let mut cross = [vec![0.0; n], vec![0.0; n]];
        for (row, out) in cross.iter_mut().enumerate() {
            for (k, g) in gv[row].iter().enumerate() {
                for (o, &p) in out.iter_mut().zip(self.p.row(k)) {
                    *o += g * p;
                }
            }
        }
        let mut pmm = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let mut acc = 0.0;
                for a in 0..3 {
                    acc += cross[i][a] * gv[j][a];
                }
                for a in 0..2 {
                    for b in 0..2 {
                        acc += gz[i][a] * r[a][b] * gz[j][b];
                    }
                }
                pmm[i][j] = acc;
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
        self.ids.push(id);
        self.next_id = self.next_id.max(id + 1);
    }

    /// The linearised observation of landmark `k` (state index) against `z`.
    pub(crate) fn block(&self, k: usize, z: &Observation) -> (Block, Observation) {
        block_at(&self.x, k, z, &self.options.noise)
    }

    /// Updates with observations already associated to landmark indices, in the configured
    /// mode. Leaves the filter unchanged on error.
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
        let joseph = self.options.joseph;
        let linearised: Vec<Block> = pairs.iter().map(|(_, k, z)| self.block(*k, z).0).collect();
        let relinearise = match self.options.mode {
            UpdateMode::Batch => {
                // Only the factorisation can fail, and it runs before anything changes.
                let prepared =
                    prepare(&self.p, &linearised).map_err(|e| fail(e, &|b| pairs[b].0))?;
                apply(&mut self.x, &mut self.p, &prepared, joseph);
                self.x[2] = wrap(self.x[2]);
                return Ok(());
            }
            UpdateMode::Sequential => true,
            UpdateMode::SequentialFixedLinearisation => false,
        };
        // Sequential steps depend on each other: work on a copy so a failure changes nothing.
        let (x0, mut x, mut p) = (self.x.clone(), self.x.clone(), self.p.clone());
        for ((obs, k, z), fixed) in pairs.iter().zip(&linearised) {
            let block = if relinearise {
                block_at(&x, *k, z, &self.options.noise).0
            } else {
                // The fixed linear model's innovation at the current state.
                let delta: Vec<f64> = x.iter().zip(&x0).map(|(a, b)| a - b).collect();
                let hd = fixed.apply(&delta);
                Block {
                    innovation: [fixed.innovation[0] - hd[0], fixed.innovation[1] - hd[1]],
                    ..*fixed
                }
            };
            update(&mut x, &mut p, &[block], joseph).map_err(|e| fail(e, &|_| *obs))?;
            x[2] = wrap(x[2]);
        }
        x[2] = wrap(x[2]);
        self.x = x;
        self.p = p;
        Ok(())
    }
}

/// The observation block of landmark `k` (state index) against `z`, linearised at state `x`:
/// Jacobian columns pose and landmark, innovation with the bearing wrapped.
fn block_at(
    x: &[f64],
    k: usize,
    z: &Observation,
    noise: &ObservationNoise,
) -> (Block, Observation) {
    let c = 3 + 2 * k;
    let pose = Pose {
        x: x[0],
        y: x[1],
        phi: x[2],
    };
    let (predicted, hp, hm) = observe(&pose, [x[c], x[c + 1]]);
    let h = [
        [hp[0][0], hp[0][1], hp[0][2], hm[0][0], hm[0][1]],
        [hp[1][0], hp[1][1], hp[1][2], hm[1][0], hm[1][1]],
    ];
    let innovation = [
        z.range - predicted.range,
        wrap(z.bearing - predicted.bearing),
    ];
    (
        Block {
            cols: [0, 1, 2, c, c + 1],
            h,
            innovation,
            noise: noise.matrix(),
        },
        predicted,
    )
}

pub(crate) fn check_observation(index: usize, z: &Observation) -> Result<()> {
    if z.range.is_finite() && z.range > 0.0 && z.bearing.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidObservation {
            index,
            range: z.range,
            bearing: z.bearing,
        })
    }
}
