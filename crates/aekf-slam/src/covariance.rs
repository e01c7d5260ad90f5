//! A symmetric covariance in contiguous row-major storage that grows without reallocating on
//! every landmark: the row stride doubles when the state outgrows it (amortised O(1) growth).

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Covariance {
    dim: usize,
    stride: usize,
    data: Vec<f64>,
    /// The map rows' first three entries (the pose columns) lag behind the pose rows: each
    /// prediction updates the three contiguous pose rows only, and they are mirrored once,
    /// when something else needs them ([`Covariance::mirror_pose_rows`]). Mirroring at every
    /// prediction wrote one entry into every map row eight times between observations.
    stale_pose_columns: bool,
}

impl Covariance {
    pub fn zeros(dim: usize) -> Self {
        let stride = dim.max(16);
        Self {
            dim,
            stride,
            data: vec![0.0; stride * stride],
            stale_pose_columns: false,
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Entry `(i, j)`, current whether or not the pose columns are mirrored yet.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if self.stale_pose_columns && j < 3 && i >= 3 {
            self.data[j * self.stride + i]
        } else {
            self.data[i * self.stride + j]
        }
    }

    /// Sets entry `(i, j)` alone (the caller keeps the matrix symmetric).
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        if i >= 3 && j < 3 {
            self.mirror_pose_rows();
        }
        self.data[i * self.stride + j] = v;
    }

    /// Row `i`, the first `dim` entries. A map row needs its pose columns mirrored first
    /// ([`Covariance::mirror_pose_rows`]; the filter's update and augmentation do it).
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        debug_assert!(
            i < 3 || !self.stale_pose_columns,
            "map row {i} read before its pose columns were mirrored"
        );
        &self.data[i * self.stride..i * self.stride + self.dim]
    }

    #[inline]
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        if i >= 3 {
            self.mirror_pose_rows();
        }
        let (s, d) = (self.stride, self.dim);
        &mut self.data[i * s..i * s + d]
    }

    /// Copies the pose rows into the map rows' pose columns if a prediction left them behind
    /// ([`Covariance::transform_pose_rows`]): the same values, written later.
    pub fn mirror_pose_rows(&mut self) {
        if !std::mem::take(&mut self.stale_pose_columns) {
            return;
        }
        let s = self.stride;
        let (pose_rows, map_rows) = self.data.split_at_mut(3 * s);
        for (i, row) in (3..self.dim).zip(map_rows.chunks_mut(s)) {
            for (k, entry) in row[..3].iter_mut().enumerate() {
                *entry = pose_rows[k * s + i];
            }
        }
    }

    /// `P_vm ← G P_vm` for the pose rows 0..3; the pose columns follow when next needed
    /// ([`Covariance::mirror_pose_rows`]). Each new entry is `Σ_k g[r][k] · old[k]`, summed
    /// for k ascending from 0.0. Row slices, so the loop runs without index arithmetic per
    /// entry.
    pub fn transform_pose_rows(&mut self, g: &nalgebra::Matrix3<f64>) {
        let (s, d) = (self.stride, self.dim);
        if d <= 3 {
            return;
        }
        self.stale_pose_columns = true;
        let (r0, rest) = self.data[..3 * s].split_at_mut(s);
        let (r1, r2) = rest.split_at_mut(s);
        for ((a, b), c) in r0[3..d].iter_mut().zip(&mut r1[3..d]).zip(&mut r2[3..d]) {
            let old = [*a, *b, *c];
            let new: [f64; 3] = std::array::from_fn(|r| {
                let mut v = 0.0;
                for (k, o) in old.iter().enumerate() {
                    v += g[(r, k)] * o;
                }
                v
            });
            [*a, *b, *c] = new;
        }
    }

    /// Grows to `dim + extra` with zero new rows and columns.
    pub fn grow(&mut self, extra: usize) {
        self.mirror_pose_rows();
        let new_dim = self.dim + extra;
        if new_dim > self.stride {
            let stride = (2 * self.stride).max(new_dim);
            let mut data = vec![0.0; stride * stride];
            for i in 0..self.dim {
                data[i * stride..i * stride + self.dim].copy_from_slice(self.row(i));
            }
            self.stride = stride;
            self.data = data;
        }
        for i in 0..new_dim {
            let start = if i < self.dim { self.dim } else { 0 };
            let s = self.stride;
            self.data[i * s + start..i * s + new_dim].fill(0.0);
        }
        self.dim = new_dim;
    }

    /// The dense `dim × dim` matrix (for tests and inspection).
    pub fn to_matrix(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(self.dim, self.dim, |i, j| self.get(i, j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric 7 × 7 matrix with distinct entries.
    fn filled() -> Covariance {
        let mut p = Covariance::zeros(7);
        for i in 0..7 {
            for j in 0..7 {
                p.set(
                    i,
                    j,
                    1.0 / (1.0 + (i + j) as f64) + if i == j { 2.0 } else { 0.0 },
                );
            }
        }
        p
    }

    #[test]
    fn lazy_pose_columns_read_as_eagerly_mirrored_ones() {
        let g = nalgebra::Matrix3::new(1.0, 0.0, -0.3, 0.0, 1.0, 0.7, 0.0, 0.0, 1.0);
        let mut p = filled();
        let before = p.to_matrix();
        p.transform_pose_rows(&g);
        p.transform_pose_rows(&g);
        let lazy = p.to_matrix();
        assert_eq!(
            lazy,
            lazy.transpose(),
            "reads stay symmetric before mirroring"
        );
        p.mirror_pose_rows();
        assert_eq!(p.to_matrix(), lazy, "mirroring changes no value");
        for i in 3..7 {
            for k in 0..3 {
                assert_eq!(p.row(i)[k], lazy[(i, k)], "row {i}, pose column {k}");
            }
        }
        // Against nalgebra's G (G P_vm) (other summation order: to rounding).
        let expected = g * g * before.view((0, 3), (3, 4));
        assert!((lazy.view((0, 3), (3, 4)) - expected).amax() < 1e-14);
        // A map row's pose column written while stale survives the mirroring.
        p.transform_pose_rows(&g);
        p.set(5, 1, 42.0);
        p.set(1, 5, 42.0);
        p.mirror_pose_rows();
        assert_eq!((p.get(5, 1), p.get(1, 5)), (42.0, 42.0));
    }
}
