//! A symmetric covariance in contiguous row-major storage that grows without reallocating on
//! every landmark: the row stride doubles when the state outgrows it (amortised O(1) growth).

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Covariance {
    dim: usize,
    stride: usize,
    data: Vec<f64>,
}

impl Covariance {
    pub fn zeros(dim: usize) -> Self {
        let stride = dim.max(16);
        Self {
            dim,
            stride,
            data: vec![0.0; stride * stride],
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.stride + j]
    }

    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i * self.stride + j] = v;
    }

    /// Row `i`, the first `dim` entries.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.stride..i * self.stride + self.dim]
    }

    #[inline]
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        let (s, d) = (self.stride, self.dim);
        &mut self.data[i * s..i * s + d]
    }

    /// `P_vm ← G P_vm` for the pose rows 0..3 and, mirrored, the pose columns: each new entry
    /// is `Σ_k g[r][k] · old[k]`, summed for k ascending from 0.0, written to both triangles.
    /// Row slices, so the loop runs without index arithmetic per entry.
    pub fn transform_pose_rows(&mut self, g: &nalgebra::Matrix3<f64>) {
        let (s, d) = (self.stride, self.dim);
        if d <= 3 {
            return;
        }
        let (pose_rows, map_rows) = self.data.split_at_mut(3 * s);
        let (r0, rest) = pose_rows.split_at_mut(s);
        let (r1, r2) = rest.split_at_mut(s);
        let mirrors = map_rows.chunks_mut(s).take(d - 3);
        for (((a, b), c), mirror) in r0[3..d]
            .iter_mut()
            .zip(&mut r1[3..d])
            .zip(&mut r2[3..d])
            .zip(mirrors)
        {
            let old = [*a, *b, *c];
            let new: [f64; 3] = std::array::from_fn(|r| {
                let mut v = 0.0;
                for (k, o) in old.iter().enumerate() {
                    v += g[(r, k)] * o;
                }
                v
            });
            [*a, *b, *c] = new;
            mirror[..3].copy_from_slice(&new);
        }
    }

    /// Grows to `dim + extra` with zero new rows and columns.
    pub fn grow(&mut self, extra: usize) {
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
