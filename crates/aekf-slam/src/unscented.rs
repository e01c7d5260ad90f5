//! The unscented transform as a statistical linearisation ([`crate::Jacobians::Unscented`]).
//!
//! Sigma points are drawn over the few states a model touches (pose and control noise for a
//! prediction, pose and one landmark for an observation, pose and observation noise for a new
//! landmark), never over the whole map: `x̄ ± √(n+κ) lᵢ` with `L Lᵀ` the covariance of those
//! states and `n` their number. The transform's moments are then written as a linear model:
//! `H = D L⁻¹` with `dᵢ = (f(x̄ + √(n+κ) lᵢ) − f(x̄ − √(n+κ) lᵢ)) / (2√(n+κ))` reproduces the
//! transform's cross-covariance (`P_sz = L Dᵀ = P_ss Hᵀ`), and the part of its covariance that
//! `H` does not explain, `P_zz − D Dᵀ`, joins the noise. This is the linear-regression form of
//! the UKF (Lefebvre, Bruyninckx & De Schutter 2002): the map's cross-covariances follow from
//! `H` in O(n), as in the EKF, instead of the O(n³) of sigma points over the whole state, whose
//! spread would also grow with the map (`√n σ`).

use crate::models::{MotionModel, Observation, Pose, inverse_observe, observe, wrap};
use nalgebra::{Matrix3, SVector};

/// κ of the symmetric sigma-point set. With κ ≥ 0 the centre weight is not negative, so the
/// transform's covariance and the regression residual `P_zz − D Dᵀ` are positive semidefinite;
/// κ = 0 puts the points at `±√n σ` with no weight on the centre.
pub(crate) const KAPPA: f64 = 0.0;

/// `L` with `L Lᵀ = a` for a symmetric positive-semidefinite `a`. A pivot at or below a relative
/// tolerance (10⁻¹⁴ of the largest diagonal entry) zeroes its column: that direction has no
/// variance (a pose known exactly at the start), and sigma points or samples along it coincide
/// with the mean.
///
/// ```
/// let l = aekf_slam::psd_cholesky(&[[4.0, 2.0], [2.0, 2.0]]);
/// assert_eq!(l, [[2.0, 0.0], [1.0, 1.0]]);
/// assert_eq!(aekf_slam::psd_cholesky(&[[0.0, 0.0], [0.0, 9.0]]), [[0.0, 0.0], [0.0, 3.0]]);
/// ```
pub fn psd_cholesky<const N: usize>(a: &[[f64; N]; N]) -> [[f64; N]; N] {
    let scale = (0..N).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    let tolerance = 1e-14 * scale;
    let mut l = [[0.0; N]; N];
    for j in 0..N {
        let pivot = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        // Also skips a NaN pivot: that column stays zero.
        if pivot.partial_cmp(&tolerance) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let d = pivot.sqrt();
        l[j][j] = d;
        for i in j + 1..N {
            l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / d;
        }
    }
    l
}

/// Column `j` of `L`, scaled by `√(n+κ)`: the offset of sigma pair `j`.
pub(crate) fn offset<const N: usize>(l: &[[f64; N]; N], j: usize, n: usize) -> [f64; N] {
    let spread = (n as f64 + KAPPA).sqrt();
    std::array::from_fn(|i| spread * l[i][j])
}

/// `a − b`, with component `angle` wrapped to (−π, π].
fn difference<const M: usize>(a: &[f64; M], b: &[f64; M], angle: Option<usize>) -> [f64; M] {
    std::array::from_fn(|i| {
        let d = a[i] - b[i];
        if Some(i) == angle { wrap(d) } else { d }
    })
}

/// The transform's mean and covariance from `centre = f(x̄)` and the images of each sigma pair
/// `(f(x̄ + offset), f(x̄ − offset))`; component `angle` of the output is an angle. The mean's
/// angle is left unwrapped (the caller wraps it).
pub(crate) fn moments<'a, const M: usize>(
    centre: &[f64; M],
    pairs: impl Iterator<Item = &'a ([f64; M], [f64; M])> + Clone,
    angle: Option<usize>,
) -> ([f64; M], [[f64; M]; M]) {
    let n = pairs.clone().count() as f64;
    let (w0, w) = (KAPPA / (n + KAPPA), 0.5 / (n + KAPPA));
    // Two passes over the images, each deviation taken in the same order, with no buffer: the
    // association scores call this for every landmark. Sums start at −0.0, as `Iterator::sum`.
    let deviations = || {
        pairs
            .clone()
            .flat_map(|(plus, minus)| [plus, minus])
            .map(|z| difference(z, centre, angle))
    };
    let mut shift = [-0.0; M];
    for d in deviations() {
        for (s, v) in shift.iter_mut().zip(d) {
            *s += w * v;
        }
    }
    let mean = std::array::from_fn(|i| centre[i] + shift[i]);
    let mut cov = [[-0.0; M]; M];
    for d in deviations() {
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += w * (d[i] - shift[i]) * (d[j] - shift[j]);
            }
        }
    }
    for (i, row) in cov.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            *c += w0 * shift[i] * shift[j];
        }
    }
    (mean, cov)
}

/// Column `dⱼ = (f(x̄ + offset) − f(x̄ − offset)) / (2√(n+κ))` of `D` for one sigma pair.
pub(crate) fn d_column<const M: usize>(
    pair: &([f64; M], [f64; M]),
    n: usize,
    angle: Option<usize>,
) -> [f64; M] {
    let scale = 0.5 / (n as f64 + KAPPA).sqrt();
    difference(&pair.0, &pair.1, angle).map(|v| v * scale)
}

/// `H = D L⁻¹` (M × N) from `D`'s columns `d[j]`, by back substitution on `Lᵀ`. A zeroed
/// column of `L` (no variance) gets a zero coefficient: any value there gives the same
/// `P Hᵀ`, because the state has no covariance along it.
pub(crate) fn regression<const N: usize, const M: usize>(
    l: &[[f64; N]; N],
    d: &[[f64; M]; N],
) -> [[f64; N]; M] {
    let mut h = [[0.0; N]; M];
    for (r, row) in h.iter_mut().enumerate() {
        for j in (0..N).rev() {
            if l[j][j] == 0.0 {
                continue;
            }
            let known: f64 = (j + 1..N).map(|k| l[k][j] * row[k]).sum();
            row[j] = (d[j][r] - known) / l[j][j];
        }
    }
    h
}

/// `P_zz − D Dᵀ` over the columns of `d`: the transform's covariance that the regression does
/// not explain.
pub(crate) fn residual<const M: usize>(cov: &[[f64; M]; M], d: &[[f64; M]]) -> [[f64; M]; M] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| cov[i][j] - d.iter().map(|c| c[i] * c[j]).sum::<f64>())
    })
}

/// The sigma-point images of `f` over `mean` with lower factor `l` (offsets `±√(n+κ) lⱼ`, `n`
/// the dimension of the joint transform this block belongs to).
fn pairs_over<const N: usize, const M: usize>(
    mean: &[f64; N],
    l: &[[f64; N]; N],
    n: usize,
    f: impl Fn(&[f64; N]) -> [f64; M],
) -> [([f64; M], [f64; M]); N] {
    std::array::from_fn(|j| {
        let o = offset(l, j, n);
        (
            f(&std::array::from_fn(|i| mean[i] + o[i])),
            f(&std::array::from_fn(|i| mean[i] - o[i])),
        )
    })
}

fn pose_from(v: &[f64]) -> Pose {
    Pose {
        x: v[0],
        y: v[1],
        phi: v[2],
    }
}

/// A prediction by the unscented transform over the pose (covariance `pvv`) and the control
/// noise: the new pose, `G_v` (the regression on the pose) and the new pose covariance.
pub(crate) fn motion<M: MotionModel<C>, const C: usize>(
    model: &M,
    pose: &Pose,
    pvv: &[[f64; 3]; 3],
    control: &M::Control,
    dt: f64,
) -> (Pose, Matrix3<f64>, [[f64; 3]; 3]) {
    let n = 3 + C;
    let u = M::components(control);
    let q = model.noise(control);
    let lq = psd_cholesky::<C>(&std::array::from_fn(|i| std::array::from_fn(|j| q[(i, j)])));
    let step = |pose: &Pose, control: &M::Control| {
        let p = model.step(pose, control, dt).pose;
        [p.x, p.y, p.phi]
    };
    let mean_v = [pose.x, pose.y, pose.phi];
    let lv = psd_cholesky(pvv);
    let pose_pairs = pairs_over(&mean_v, &lv, n, |v| step(&pose_from(v), control));
    let u0: [f64; C] = std::array::from_fn(|i| u[i]);
    let control_pairs = pairs_over(&u0, &lq, n, |c| {
        step(pose, &M::from_components(&SVector::from(*c)))
    });
    let all = pose_pairs.iter().chain(&control_pairs);
    let (mean, cov) = moments(&step(pose, control), all, Some(2));
    let d: [[f64; 3]; 3] = std::array::from_fn(|j| d_column(&pose_pairs[j], n, Some(2)));
    let gv = regression(&lv, &d);
    let new_pose = Pose {
        x: mean[0],
        y: mean[1],
        phi: wrap(mean[2]),
    };
    (new_pose, Matrix3::from_fn(|i, j| gv[i][j]), cov)
}

/// Landmark `m` seen from `pose` by the unscented transform over both (joint covariance `p`,
/// pose first): the predicted range and bearing, `H` (2 × 5, pose then landmark) and the
/// residual covariance that joins the noise.
pub(crate) fn observation(
    pose: &Pose,
    m: [f64; 2],
    p: &[[f64; 5]; 5],
) -> ([f64; 2], [[f64; 5]; 2], [[f64; 2]; 2]) {
    let f = |s: &[f64; 5]| {
        let z = observe(&pose_from(s), [s[3], s[4]]).0;
        [z.range, z.bearing]
    };
    let mean = [pose.x, pose.y, pose.phi, m[0], m[1]];
    let l = psd_cholesky(p);
    let pairs = pairs_over(&mean, &l, 5, f);
    let (z, cov) = moments(&f(&mean), pairs.iter(), Some(1));
    let d: [[f64; 2]; 5] = std::array::from_fn(|j| d_column(&pairs[j], 5, Some(1)));
    ([z[0], wrap(z[1])], regression(&l, &d), residual(&cov, &d))
}

/// A new landmark from `z` by the unscented transform over the pose (covariance `pvv`) and the
/// observation noise `r`: its position, `G_v` (2 × 3) and its covariance.
pub(crate) fn new_landmark(
    pose: &Pose,
    pvv: &[[f64; 3]; 3],
    z: &Observation,
    r: &[[f64; 2]; 2],
) -> ([f64; 2], [[f64; 3]; 2], [[f64; 2]; 2]) {
    let n = 5;
    let seen_from = |pose: &Pose, z: &Observation| inverse_observe(pose, z).0;
    let mean_v = [pose.x, pose.y, pose.phi];
    let lv = psd_cholesky(pvv);
    let pose_pairs = pairs_over(&mean_v, &lv, n, |v| seen_from(&pose_from(v), z));
    let noise_pairs = pairs_over(&[z.range, z.bearing], &psd_cholesky(r), n, |o| {
        seen_from(
            pose,
            &Observation {
                range: o[0],
                bearing: o[1],
            },
        )
    });
    let all = pose_pairs.iter().chain(&noise_pairs);
    let (m, cov) = moments(&seen_from(pose, z), all, None);
    let d: [[f64; 2]; 3] = std::array::from_fn(|j| d_column(&pose_pairs[j], n, None));
    (m, regression(&lv, &d), cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear map's transform is exact: mean `A x̄`, covariance `A P Aᵀ`, regression `A`,
    /// no residual.
    #[test]
    fn a_linear_map_is_recovered_exactly() {
        let p = [[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]];
        let a = [[1.0, -2.0, 0.5], [0.25, 3.0, -1.0]];
        let mean = [1.0, -1.0, 2.0];
        let f = |x: &[f64; 3]| -> [f64; 2] {
            std::array::from_fn(|r| (0..3).map(|c| a[r][c] * x[c]).sum())
        };
        let l = psd_cholesky(&p);
        let pairs: Vec<_> = (0..3)
            .map(|j| {
                let o = offset(&l, j, 3);
                (
                    f(&std::array::from_fn(|i| mean[i] + o[i])),
                    f(&std::array::from_fn(|i| mean[i] - o[i])),
                )
            })
            .collect();
        let (m, cov) = moments(&f(&mean), pairs.iter(), None);
        let d: [[f64; 2]; 3] = std::array::from_fn(|j| d_column(&pairs[j], 3, None));
        let h = regression(&l, &d);
        for r in 0..2 {
            assert!((m[r] - f(&mean)[r]).abs() < 1e-12);
            for c in 0..3 {
                assert!((h[r][c] - a[r][c]).abs() < 1e-12, "{h:?}");
            }
            for s in 0..2 {
                let apa: f64 = (0..3)
                    .flat_map(|i| (0..3).map(move |j| (i, j)))
                    .map(|(i, j)| a[r][i] * p[i][j] * a[s][j])
                    .sum();
                assert!((cov[r][s] - apa).abs() < 1e-12);
                assert!(residual(&cov, &d)[r][s].abs() < 1e-12);
            }
        }
    }

    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        (a - b).abs() <= tolerance * (1.0 + b.abs())
    }

    fn diagonal<const N: usize>(d: [f64; N]) -> [[f64; N]; N] {
        std::array::from_fn(|i| std::array::from_fn(|j| if i == j { d[i] } else { 0.0 }))
    }

    /// With tiny covariances the transform is the first-order model: its regression is the
    /// analytic Jacobian and nothing is left over.
    #[test]
    fn small_covariances_give_the_analytic_jacobians() {
        let pose = Pose {
            x: 1.0,
            y: 2.0,
            phi: 3.1,
        };
        let eps = 1e-12;
        let (z, h, res) = observation(
            &pose,
            [-15.0, 9.0],
            &diagonal([eps, 2.0 * eps, eps, eps, 3.0 * eps]),
        );
        let (z0, hp, hm) = observe(&pose, [-15.0, 9.0]);
        assert!(close(z[0], z0.range, 1e-9) && close(z[1], z0.bearing, 1e-9));
        for r in 0..2 {
            for c in 0..5 {
                let analytic = if c < 3 { hp[r][c] } else { hm[r][c - 3] };
                assert!(
                    close(h[r][c], analytic, 1e-5),
                    "{r} {c}: {} {analytic}",
                    h[r][c]
                );
            }
        }
        assert!(res.iter().flatten().all(|v| v.abs() < 1e-15), "{res:?}");

        let model = crate::FrontSteered::default();
        let control = crate::SpeedSteer {
            speed: 3.0,
            steer: 0.2,
        };
        let small = crate::FrontSteered {
            sigma_speed: 1e-6,
            sigma_steer: 1e-6,
            ..model
        };
        let (moved, gv, _) = motion(&small, &pose, &diagonal([eps; 3]), &control, 0.025);
        let exact = small.step(&pose, &control, 0.025);
        assert!(close(moved.x, exact.pose.x, 1e-9) && close(moved.phi, exact.pose.phi, 1e-9));
        for (i, j) in (0..3).flat_map(|i| (0..3).map(move |j| (i, j))) {
            assert!(close(gv[(i, j)], exact.wrt_pose[(i, j)], 1e-5), "{gv}");
        }

        let seen = Observation {
            range: 12.0,
            bearing: -0.4,
        };
        let (m, g, _) = new_landmark(&pose, &diagonal([eps; 3]), &seen, &diagonal([eps; 2]));
        let (m0, g0, _) = inverse_observe(&pose, &seen);
        assert!(close(m[0], m0[0], 1e-9) && close(m[1], m0[1], 1e-9));
        for (i, j) in (0..2).flat_map(|i| (0..3).map(move |j| (i, j))) {
            assert!(close(g[i][j], g0[i][j], 1e-5), "{g:?}");
        }
    }

    /// The transform's range mean carries the curvature that the second-order filter adds
    /// by hand: with a wide landmark, the mean range exceeds the range of the mean.
    #[test]
    fn a_wide_landmark_lengthens_the_predicted_range() {
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
        };
        let (z, _, res) = observation(&pose, [5.0, 0.0], &diagonal([0.0, 0.0, 0.0, 0.01, 4.0]));
        let (bias, _) = crate::slam::second_order_terms([5.0, 0.0], [[0.01, 0.0], [0.0, 4.0]]);
        assert!(z[0] > 5.0);
        assert!(
            close(z[0] - 5.0, bias[0], 0.25),
            "{} against {}",
            z[0] - 5.0,
            bias[0]
        );
        assert!(res[0][0] > 0.0 && res[1][1] > 0.0);
    }

    #[test]
    fn a_semidefinite_covariance_zeroes_its_null_directions() {
        let p = [[0.0, 0.0, 0.0], [0.0, 4.0, 2.0], [0.0, 2.0, 2.0]];
        let l = psd_cholesky(&p);
        assert_eq!(l[0], [0.0; 3]);
        assert_eq!((l[1][1], l[2][1], l[2][2]), (2.0, 1.0, 1.0));
        // D has zero columns where L does; the solve leaves those coefficients at zero.
        let h = regression(&l, &[[0.0], [2.0], [1.0]]);
        assert_eq!(h, [[0.0, 0.5, 1.0]]);
    }
}
