//! The linear Kalman update on sparse observation blocks, shared by every update mode.
//!
//! A block is two observation rows whose Jacobian is non-zero in five state columns (the pose
//! and one landmark), with its innovation and noise. For `m` stacked rows: `B = P Hᵀ` (n × m,
//! O(n) per row thanks to the sparsity), `S = H B + R` symmetrised, `S = L Lᵀ` (Cholesky),
//! `W₁ = B L⁻ᵀ`, `x ← x + W₁ L⁻¹ v`, `P ← P − W₁ W₁ᵀ` (a rank-m downdate, exactly symmetric
//! because both triangles are computed with the same products in the same order). The Joseph
//! form instead evaluates `P ← P − K Bᵀ − B Kᵀ + K S Kᵀ`, `K = W₁ L⁻¹`, valid for any gain, and
//! symmetrises the result.

use crate::covariance::Covariance;
use crate::slam::CovarianceUpdate;
use nalgebra::{DMatrix, DVector};

/// Two observation rows, non-zero in `cols`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Block {
    pub cols: [usize; 5],
    pub h: [[f64; 5]; 2],
    pub innovation: [f64; 2],
    pub noise: [[f64; 2]; 2],
}

impl Block {
    /// `H x` restricted to the block's columns.
    pub fn apply(&self, x: &[f64]) -> [f64; 2] {
        let mut out = [0.0; 2];
        for (o, h) in out.iter_mut().zip(&self.h) {
            *o = h.iter().zip(&self.cols).map(|(hc, &c)| hc * x[c]).sum();
        }
        out
    }
}

/// Why an update could not be applied (the filter is left unchanged).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotPositiveDefinite {
    /// The first block whose own 2×2 innovation covariance is not positive definite, if one is.
    pub block: Option<usize>,
}

/// Row `i` of `B = P Hᵀ` at column `col`: the same sum, in the same order, wherever it is
/// evaluated, so the dense and the on-demand paths give bit-identical `S`.
#[inline]
fn b_entry(row: &[f64], blocks: &[Block], col: usize) -> f64 {
    let block = &blocks[col / 2];
    block.h[col % 2]
        .iter()
        .zip(&block.cols)
        .map(|(h, &c)| h * row[c])
        .sum()
}

/// `S = H B + R`, symmetrised, with `b(c, col)` the entries of `B = P Hᵀ`.
fn assemble_s(blocks: &[Block], b: impl Fn(usize, usize) -> f64) -> DMatrix<f64> {
    let m = 2 * blocks.len();
    let mut s = DMatrix::zeros(m, m);
    for (ka, block) in blocks.iter().enumerate() {
        for r in 0..2 {
            let a = 2 * ka + r;
            for col in 0..m {
                s[(a, col)] = block.h[r]
                    .iter()
                    .zip(&block.cols)
                    .map(|(h, &c)| h * b(c, col))
                    .sum();
            }
        }
        for r in 0..2 {
            for q in 0..2 {
                s[(2 * ka + r, 2 * ka + q)] += block.noise[r][q];
            }
        }
    }
    (&s + s.transpose()) * 0.5
}

/// `S = H P Hᵀ + R` for `blocks`, symmetrised, and `B = P Hᵀ` (row-major n × m) for the
/// update, O(n·m).
pub(crate) fn innovation_covariance(p: &Covariance, blocks: &[Block]) -> (DMatrix<f64>, Vec<f64>) {
    let (n, m) = (p.dim(), 2 * blocks.len());
    let mut b = vec![0.0; n * m];
    for i in 0..n {
        let row = p.row(i);
        for (col, out) in b[i * m..(i + 1) * m].iter_mut().enumerate() {
            *out = b_entry(row, blocks, col);
        }
    }
    let s = assemble_s(blocks, |c, col| b[c * m + col]);
    (s, b)
}

/// `S` alone, from the rows of P that `H` touches: O(m²), independent of the state size. For
/// association, which scores many candidate pairings.
pub(crate) fn innovation_covariance_only(p: &Covariance, blocks: &[Block]) -> DMatrix<f64> {
    assemble_s(blocks, |c, col| b_entry(p.row(c), blocks, col))
}

/// `S` of one block as a 2 × 2 array, for the many single-pairing scores of association: the
/// same sums in the same order as [`innovation_covariance_only`], without heap allocation.
pub(crate) fn block_innovation_covariance(p: &Covariance, block: &Block) -> [[f64; 2]; 2] {
    let blocks = std::slice::from_ref(block);
    // B = P Hᵀ on the block's rows, each entry once (S uses each twice).
    let b: [[f64; 2]; 5] = std::array::from_fn(|k| {
        let row = p.row(block.cols[k]);
        std::array::from_fn(|col| b_entry(row, blocks, col))
    });
    let s: [[f64; 2]; 2] = std::array::from_fn(|r| {
        std::array::from_fn(|col| {
            let hpht: f64 = block.h[r]
                .iter()
                .zip(&b)
                .map(|(h, b_row)| h * b_row[col])
                .sum();
            hpht + block.noise[r][col]
        })
    });
    let off = (s[0][1] + s[1][0]) * 0.5;
    [
        [(s[0][0] + s[0][0]) * 0.5, off],
        [(s[1][0] + s[0][1]) * 0.5, (s[1][1] + s[1][1]) * 0.5],
    ]
}

/// The fallible half of an update: `S`, its Cholesky factor and the gain columns, computed
/// without touching the state.
pub(crate) struct Prepared {
    b: Vec<f64>,
    s: DMatrix<f64>,
    l: DMatrix<f64>,
    /// `W₁ = B L⁻ᵀ`, n × m.
    w1: DMatrix<f64>,
    /// `L⁻¹ v`.
    u: DVector<f64>,
}

/// Computes everything an update needs; fails (changing nothing) when `S` is not positive
/// definite.
pub(crate) fn prepare(p: &Covariance, blocks: &[Block]) -> Result<Prepared, NotPositiveDefinite> {
    let (n, m) = (p.dim(), 2 * blocks.len());
    let (s, b) = innovation_covariance(p, blocks);
    let Some(chol) = s.clone().cholesky() else {
        let block = (0..blocks.len()).find(|&k| {
            s.view((2 * k, 2 * k), (2, 2))
                .into_owned()
                .cholesky()
                .is_none()
        });
        return Err(NotPositiveDefinite { block });
    };
    let l = chol.l();
    // W₁ = B L⁻ᵀ, row by row: L w = bᵀ (forward substitution).
    let mut w1 = DMatrix::zeros(n, m);
    let mut row = vec![0.0; m];
    for i in 0..n {
        for a in 0..m {
            let mut acc = b[i * m + a];
            for c in 0..a {
                acc -= l[(a, c)] * row[c];
            }
            row[a] = acc / l[(a, a)];
            w1[(i, a)] = row[a];
        }
    }
    let v = DVector::from_iterator(m, blocks.iter().flat_map(|k| k.innovation));
    let u = l
        .solve_lower_triangular(&v)
        .expect("L has a positive diagonal");
    Ok(Prepared { b, s, l, w1, u })
}

/// The infallible half: `x ← x + W₁ u`, and the covariance downdate (or Joseph form).
pub(crate) fn apply(
    x: &mut [f64],
    p: &mut Covariance,
    prepared: &Prepared,
    form: CovarianceUpdate,
) {
    let Prepared { b, s, l, w1, u } = prepared;
    let columns = || w1.as_slice().chunks_exact(w1.nrows());
    for (a, wa) in columns().enumerate() {
        for (xi, &wi) in x.iter_mut().zip(wa) {
            *xi += wi * u[a];
        }
    }
    match form {
        CovarianceUpdate::Joseph => joseph_form(p, w1, b, l, s),
        CovarianceUpdate::Downdate => {
            for i in 0..p.dim() {
                let pr = p.row_mut(i);
                for wa in columns() {
                    let wi = wa[i];
                    for (pij, &wj) in pr.iter_mut().zip(wa) {
                        *pij -= wi * wj;
                    }
                }
            }
        }
    }
}

/// Applies the update for `blocks` to `x` and `p`; on failure nothing changes.
pub(crate) fn update(
    x: &mut [f64],
    p: &mut Covariance,
    blocks: &[Block],
    form: CovarianceUpdate,
) -> Result<(), NotPositiveDefinite> {
    if blocks.is_empty() {
        return Ok(());
    }
    let prepared = prepare(p, blocks)?;
    apply(x, p, &prepared, form);
    Ok(())
}

/// `P ← P − K Bᵀ − B Kᵀ + K S Kᵀ` with `K = W₁ L⁻¹`, then symmetrised; `b` is `B = P Hᵀ`
/// row-major (n × m).
fn joseph_form(
    p: &mut Covariance,
    w1: &DMatrix<f64>,
    b: &[f64],
    l: &DMatrix<f64>,
    s: &DMatrix<f64>,
) {
    let (n, m) = (p.dim(), w1.ncols());
    // K = W₁ L⁻¹: row i of K solves kᵀ L = w₁ᵢᵀ, i.e. Lᵀ k = w₁ᵢ (back substitution).
    let mut k = DMatrix::zeros(n, m);
    let mut ki = vec![0.0; m];
    for i in 0..n {
        for a in (0..m).rev() {
            let mut acc = w1[(i, a)];
            for c in a + 1..m {
                acc -= l[(c, a)] * ki[c];
            }
            ki[a] = acc / l[(a, a)];
            k[(i, a)] = ki[a];
        }
    }
    // C = K S, column by column in the same order of sums as the downdate's.
    let mut c = DMatrix::<f64>::zeros(n, m);
    for (a, mut ca) in c.column_iter_mut().enumerate() {
        for (q, kq) in k.column_iter().enumerate() {
            let sqa = s[(q, a)];
            for (ci, &kqi) in ca.iter_mut().zip(kq.iter()) {
                *ci += kqi * sqa;
            }
        }
    }
    for i in 0..n {
        let pr = p.row_mut(i);
        for a in 0..m {
            let (kia, bia, cia) = (k[(i, a)], b[i * m + a], c[(i, a)]);
            for (j, pij) in pr.iter_mut().enumerate() {
                *pij += -kia * b[j * m + a] - bia * k[(j, a)] + cia * k[(j, a)];
            }
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let v = 0.5 * (p.get(i, j) + p.get(j, i));
            p.set(i, j, v);
            p.set(j, i, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prior(diag: &[f64]) -> (Vec<f64>, Covariance) {
        let mut p = Covariance::zeros(diag.len());
        for (i, &d) in diag.iter().enumerate() {
            p.set(i, i, d);
        }
        (vec![0.0; diag.len()], p)
    }

    /// Observes the landmark coordinates (columns 3, 4) directly: z = m + noise.
    fn direct(z: [f64; 2], x: &[f64], noise: f64) -> Block {
        let h = [[0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]];
        Block {
            cols: [0, 1, 2, 3, 4],
            h,
            innovation: [z[0] - x[3], z[1] - x[4]],
            noise: [[noise, 0.0], [0.0, noise]],
        }
    }

    #[test]
    fn linear_gaussian_posterior_is_the_closed_form() {
        // Prior m ~ N(0, 4 I), z = m + N(0, 1): mean = 4/5 z, variance 4/5.
        let (mut x, mut p) = prior(&[0.0, 0.0, 0.0, 4.0, 4.0]);
        let z = [2.5, -1.0];
        let block = direct(z, &x, 1.0);
        update(&mut x, &mut p, &[block], CovarianceUpdate::Downdate).unwrap();
        assert!((x[3] - 2.0).abs() < 1e-15 && (x[4] + 0.8).abs() < 1e-15);
        assert!((p.get(3, 3) - 0.8).abs() < 1e-15 && (p.get(4, 4) - 0.8).abs() < 1e-15);
        assert_eq!(p.get(3, 4), 0.0);
        // Joseph form gives the same answer.
        let (mut xj, mut pj) = prior(&[0.0, 0.0, 0.0, 4.0, 4.0]);
        let joseph_block = direct(z, &xj, 1.0);
        update(&mut xj, &mut pj, &[joseph_block], CovarianceUpdate::Joseph).unwrap();
        assert!((xj[3] - x[3]).abs() < 1e-15 && (pj.get(3, 3) - 0.8).abs() < 1e-14);
    }

    #[test]
    fn sequential_equals_batch_on_a_linear_model() {
        // Two landmarks correlated with the pose; three linear observations of mixed columns.
        let n = 7;
        let mut p = Covariance::zeros(n);
        let a: Vec<f64> = (0..n * n)
            .map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.5)
            .collect();
        for i in 0..n {
            for j in 0..n {
                let v: f64 = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>()
                    + if i == j { 0.5 } else { 0.0 };
                p.set(i, j, v);
            }
        }
        let x0: Vec<f64> = (0..n).map(|i| i as f64 * 0.3).collect();
        let rows = [
            (
                [0, 1, 2, 3, 4],
                [[0.5, -0.2, 1.0, 0.3, 0.1], [0.1, 0.9, -0.4, 0.0, 0.7]],
            ),
            (
                [0, 1, 2, 5, 6],
                [[-0.3, 0.2, 0.8, 1.1, -0.5], [0.6, -0.1, 0.2, 0.4, 0.9]],
            ),
            (
                [0, 1, 2, 3, 4],
                [[0.2, 0.2, 0.2, -0.9, 0.4], [0.0, 0.3, -0.7, 0.5, 0.5]],
            ),
        ];
        let z = [[1.0, -0.5], [0.25, 2.0], [-1.5, 0.75]];
        let block = |(cols, h): &([usize; 5], [[f64; 5]; 2]), z: &[f64; 2], x: &[f64]| {
            let b = Block {
                cols: *cols,
                h: *h,
                innovation: [0.0; 2],
                noise: [[0.2, 0.05], [0.05, 0.3]],
            };
            let hx = b.apply(x);
            Block {
                innovation: [z[0] - hx[0], z[1] - hx[1]],
                ..b
            }
        };
        let (mut xb, mut pb) = (x0.clone(), p.clone());
        let blocks: Vec<Block> = rows.iter().zip(&z).map(|(r, z)| block(r, z, &x0)).collect();
        update(&mut xb, &mut pb, &blocks, CovarianceUpdate::Downdate).unwrap();
        let (mut xs, mut ps) = (x0.clone(), p.clone());
        for (r, z) in rows.iter().zip(&z) {
            let b = block(r, z, &xs); // re-linearised: for a linear model, the same model
            update(&mut xs, &mut ps, &[b], CovarianceUpdate::Downdate).unwrap();
        }
        for i in 0..n {
            assert!(
                (xb[i] - xs[i]).abs() < 1e-9,
                "x[{i}]: {} vs {}",
                xb[i],
                xs[i]
            );
            for j in 0..n {
                assert!((pb.get(i, j) - ps.get(i, j)).abs() < 1e-9, "P[{i}][{j}]");
                assert_eq!(pb.get(i, j), pb.get(j, i), "batch P exactly symmetric");
            }
        }
    }

    #[test]
    fn covariance_grows_in_place_and_keeps_values() {
        let mut p = Covariance::zeros(3);
        p.set(1, 2, 5.0);
        for _ in 0..20 {
            p.grow(2);
        }
        assert_eq!((p.dim(), p.get(1, 2), p.get(42, 42)), (43, 5.0, 0.0));
    }
}
