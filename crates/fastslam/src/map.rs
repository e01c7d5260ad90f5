//! A particle's landmarks in shared chunks: resampling copies a particle by cloning one pointer
//! per chunk, and an update copies only the chunk it changes (copy on write).
//!
//! Resampling duplicates the particles it keeps, and copying whole maps made an update
//! O(particles × landmarks): 15 ms at 10 000 landmarks and 100 particles, against 1.2 ms at
//! 1 000 (docs/PERFORMANCE.md). Chunks are a two-level version of Montemerlo's balanced tree
//! of landmarks: a copy costs `n / CHUNK` pointers, a changed landmark `CHUNK` landmarks.

use crate::particle::Landmark;
use std::sync::Arc;

/// Landmarks per shared chunk.
const CHUNK: usize = 64;

/// A growable sequence of landmarks whose chunks particles share until one of them writes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Map {
    chunks: Vec<Arc<Vec<Landmark>>>,
    len: usize,
}

impl Map {
    pub fn len(&self) -> usize {
        self.len
    }

    /// Landmark `k` for writing: its chunk is copied first if another particle shares it.
    pub fn get_mut(&mut self, k: usize) -> &mut Landmark {
        assert!(k < self.len, "landmark {k} of {}", self.len);
        &mut Arc::make_mut(&mut self.chunks[k / CHUNK])[k % CHUNK]
    }

    pub fn push(&mut self, landmark: Landmark) {
        if self.len % CHUNK == 0 {
            self.chunks.push(Arc::new(Vec::with_capacity(CHUNK)));
        }
        let last = self.chunks.last_mut().expect("a chunk with room");
        Arc::make_mut(last).push(landmark);
        self.len += 1;
    }

    pub fn iter(&self) -> impl Iterator<Item = &Landmark> {
        self.chunks.iter().flat_map(|c| c.iter())
    }
}

impl std::ops::Index<usize> for Map {
    type Output = Landmark;

    fn index(&self, k: usize) -> &Landmark {
        &self.chunks[k / CHUNK][k % CHUNK]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn landmark(id: u64) -> Landmark {
        Landmark {
            id,
            mean: [id as f64, 0.0],
            cov: [[1.0, 0.0], [0.0, 1.0]],
        }
    }

    #[test]
    fn a_copy_shares_chunks_until_it_writes() {
        let mut a = Map::default();
        for id in 0..200 {
            a.push(landmark(id));
        }
        let mut b = a.clone();
        assert!(Arc::ptr_eq(&a.chunks[1], &b.chunks[1]));
        b.get_mut(70).mean[1] = 5.0;
        assert!(!Arc::ptr_eq(&a.chunks[1], &b.chunks[1]));
        assert!(Arc::ptr_eq(&a.chunks[0], &b.chunks[0]));
        assert_eq!((a[70].mean[1], b[70].mean[1]), (0.0, 5.0));
        assert_eq!(b.len(), 200);
        assert_eq!(
            b.iter().map(|l| l.id).collect::<Vec<_>>(),
            (0..200).collect::<Vec<_>>()
        );
        b.push(landmark(200));
        assert_eq!((a.len(), b.len(), b[200].id), (200, 201, 200));
    }
}
