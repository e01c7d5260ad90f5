//! One particle: a pose hypothesis with its own map of independent 2 × 2 landmark EKFs.

use crate::map::Map;
use aekf_slam::models::{inverse_observe, observe};
use aekf_slam::{Observation, Pose, wrap};

/// A 2 × 2 or 3 × 3 matrix as nested arrays (row-major).
pub(crate) type Mat<const N: usize> = [[f64; N]; N];

/// A landmark's Gaussian in one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Landmark {
    pub id: u64,
    pub mean: [f64; 2],
    pub cov: Mat<2>,
}

/// A pose hypothesis, its log weight, and its map.
#[derive(Clone, Debug)]
pub(crate) struct Particle {
    pub log_weight: f64,
    pub pose: Pose,
    /// FastSLAM 2.0: the pose covariance predicted since the pose was last sampled (zero in
    /// FastSLAM 1.0, whose predictions sample).
    pub pose_cov: Mat<3>,
    pub landmarks: Map,
    /// Above every id this particle assigned (per-particle association).
    pub next_id: u64,
}

/// The linearised observation of one landmark from a pose with covariance `pose_cov`.
pub(crate) struct Linearised {
    /// `z − ẑ`, bearing wrapped.
    pub innovation: [f64; 2],
    /// `∂z/∂pose`.
    pub hv: [[f64; 3]; 2],
    /// `∂z/∂m`.
    pub hf: Mat<2>,
    /// `H_f P_f H_fᵀ + R`: the landmark's innovation covariance at a known pose.
    pub s_landmark: Mat<2>,
    /// `H_v P_v H_vᵀ + s_landmark`: with the pose uncertain too.
    pub s: Mat<2>,
}

pub(crate) fn linearise(
    pose: &Pose,
    pose_cov: &Mat<3>,
    landmark: &Landmark,
    z: &Observation,
    r: &Mat<2>,
) -> Linearised {
    let (predicted, hv, hf) = observe(pose, landmark.mean);
    let innovation = [
        z.range - predicted.range,
        wrap(z.bearing - predicted.bearing),
    ];
    let s_landmark = add(&sandwich(&hf, &landmark.cov), r);
    let s = add(&sandwich(&hv, pose_cov), &s_landmark);
    Linearised {
        innovation,
        hv,
        hf,
        s_landmark,
        s,
    }
}

/// `A B Aᵀ` for a 2 × N `A`.
pub(crate) fn sandwich<const N: usize>(a: &[[f64; N]; 2], b: &Mat<N>) -> Mat<2> {
    let ab: [[f64; N]; 2] =
        std::array::from_fn(|i| std::array::from_fn(|j| (0..N).map(|k| a[i][k] * b[k][j]).sum()));
    let m: Mat<2> =
        std::array::from_fn(|i| std::array::from_fn(|j| (0..N).map(|k| ab[i][k] * a[j][k]).sum()));
    symmetric(m)
}

fn add<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// `(M + Mᵀ) / 2`: exactly symmetric (the diagonal is unchanged).
fn symmetric<const N: usize>(m: Mat<N>) -> Mat<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (m[i][j] + m[j][i])))
}

/// `(vᵀ S⁻¹ v, ln det S, S⁻¹)` of a 2 × 2 `S`; `None` unless `S` is positive definite.
pub(crate) fn nis(s: &Mat<2>, v: &[f64; 2]) -> Option<(f64, f64, Mat<2>)> {
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    if !(s[0][0] > 0.0 && det > 0.0 && det.is_finite()) {
        return None;
    }
    let inv = [
        [s[1][1] / det, -s[0][1] / det],
        [-s[1][0] / det, s[0][0] / det],
    ];
    let q =
        v[0] * (inv[0][0] * v[0] + inv[0][1] * v[1]) + v[1] * (inv[1][0] * v[0] + inv[1][1] * v[1]);
    Some((q, det.ln(), inv))
}

/// `ln N(v; 0, S)` for two dimensions.
pub(crate) fn log_gaussian(nis: f64, log_det: f64) -> f64 {
    -0.5 * (nis + log_det) - (2.0 * std::f64::consts::PI).ln()
}

impl Particle {
    /// FastSLAM 2.0's proposal refined by one associated observation (the pose's Kalman update
    /// with the landmark's uncertainty as noise), returning the log of its marginal likelihood
    /// `N(v; 0, H_v P_v H_vᵀ + H_f P_f H_fᵀ + R)`. The covariance form needs no `P_v⁻¹`, so it
    /// holds for a pose covariance that is still singular.
    pub fn refine_proposal(&mut self, k: usize, z: &Observation, r: &Mat<2>) -> f64 {
        let lin = linearise(&self.pose, &self.pose_cov, &self.landmarks[k], z, r);
        let Some((q, log_det, s_inv)) = nis(&lin.s, &lin.innovation) else {
            return f64::NEG_INFINITY;
        };
        // K = P_v H_vᵀ S⁻¹ (3 × 2).
        let pht: [[f64; 2]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|a| self.pose_cov[i][a] * lin.hv[j][a]).sum())
        });
        let gain: [[f64; 2]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..2).map(|a| pht[i][a] * s_inv[a][j]).sum())
        });
        let step: [f64; 3] =
            std::array::from_fn(|i| (0..2).map(|a| gain[i][a] * lin.innovation[a]).sum());
        self.pose = Pose {
            x: self.pose.x + step[0],
            y: self.pose.y + step[1],
            phi: wrap(self.pose.phi + step[2]),
        };
        // P_v ← P_v − K (P_v H_vᵀ)ᵀ, symmetrised.
        let cov: Mat<3> = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                self.pose_cov[i][j] - (0..2).map(|a| gain[i][a] * pht[j][a]).sum::<f64>()
            })
        });
        self.pose_cov = symmetric(cov);
        log_gaussian(q, log_det)
    }

    /// The log likelihood of `z` against landmark `k` at this particle's (known) pose.
    pub fn log_likelihood(&self, k: usize, z: &Observation, r: &Mat<2>) -> f64 {
        let lin = linearise(&self.pose, &[[0.0; 3]; 3], &self.landmarks[k], z, r);
        nis(&lin.s_landmark, &lin.innovation)
            .map_or(f64::NEG_INFINITY, |(q, d, _)| log_gaussian(q, d))
    }

    /// The EKF update of landmark `k` by `z` at this particle's pose (Joseph-free: the 2 × 2
    /// downdate `P ← P − K S Kᵀ`, symmetrised).
    pub fn update_landmark(&mut self, k: usize, z: &Observation, r: &Mat<2>) {
        let lin = linearise(&self.pose, &[[0.0; 3]; 3], &self.landmarks[k], z, r);
        let Some((_, _, s_inv)) = nis(&lin.s_landmark, &lin.innovation) else {
            return;
        };
        let lm = self.landmarks.get_mut(k);
        // P Hᵀ (2 × 2), K = P Hᵀ S⁻¹.
        let pht: Mat<2> = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..2).map(|a| lm.cov[i][a] * lin.hf[j][a]).sum())
        });
        let gain: Mat<2> = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..2).map(|a| pht[i][a] * s_inv[a][j]).sum())
        });
        for (i, m) in lm.mean.iter_mut().enumerate() {
            *m += (0..2).map(|a| gain[i][a] * lin.innovation[a]).sum::<f64>();
        }
        let cov: Mat<2> = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                lm.cov[i][j] - (0..2).map(|a| gain[i][a] * pht[j][a]).sum::<f64>()
            })
        });
        lm.cov = symmetric(cov);
    }

    /// Adds the landmark seen at `z` from this particle's pose: `m = g(pose, z)`,
    /// `P = G_z R G_zᵀ`.
    pub fn add_landmark(&mut self, id: u64, z: &Observation, r: &Mat<2>) {
        let (mean, _, gz) = inverse_observe(&self.pose, z);
        self.landmarks.push(Landmark {
            id,
            mean,
            cov: sandwich(&gz, r),
        });
        self.next_id = self.next_id.max(id + 1);
    }
}
