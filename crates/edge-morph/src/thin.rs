//! One pass of morphological thinning: `bwmorph(BW, 'thin', 1)`.
//!
//! The two-subiteration algorithm of Lam, Lee & Suen (1992), as scikit-image's
//! `thin(max_num_iter=1)` states it. Neighbours `x1..x8` run counter-clockwise from east
//! (bit 0 = E, 1 = NE, 2 = N, 3 = NW, 4 = W, 5 = SW, 6 = S, 7 = SE); a pixel is deleted in
//! subiteration 1 when G1 ∧ G2 ∧ G3 hold, in subiteration 2 when G1 ∧ G2 ∧ G3′ hold; each
//! subiteration decides for all pixels at once. Outside the image is background.

use crate::mask::{Mask, MaskView};

const NEIGHBOURS: [(i32, i32); 8] = [
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

fn deletable(n: usize, second: bool) -> bool {
    let b = |i: usize| n >> (i % 8) & 1 == 1;
    // G1: exactly one 4-neighbour "crossing" around the ring.
    let crossings = [0, 2, 4, 6]
        .iter()
        .filter(|&&i| !b(i) && (b(i + 1) || b(i + 2)))
        .count();
    // G2: 2 ≤ min(n1, n2) ≤ 3.
    let n1 = [1, 3, 5, 7].iter().filter(|&&k| b(k) || b(k - 1)).count();
    let n2 = [1, 3, 5, 7].iter().filter(|&&k| b(k) || b(k + 1)).count();
    let g3 = if second {
        !((b(5) || b(6) || !b(3)) && b(4))
    } else {
        !((b(1) || b(2) || !b(7)) && b(0))
    };
    crossings == 1 && (2..=3).contains(&n1.min(n2)) && g3
}

/// One thinning iteration (both subiterations).
///
/// ```
/// use edge_morph::{Mask, thin_once};
/// let bar = Mask::from_fn(7, 5, |x, y| (1..6).contains(&x) && (1..4).contains(&y));
/// let thin = thin_once(bar.view());
/// assert!(thin.count() < bar.count());
/// ```
pub fn thin_once(mask: MaskView<'_>) -> Mask {
    let luts: [[bool; 256]; 2] = [0, 1].map(|s| std::array::from_fn(|n| deletable(n, s == 1)));
    let mut skel = mask.to_mask();
    let (w, h) = (skel.width(), skel.height());
    for lut in &luts {
        let before = skel.clone();
        for y in 0..h {
            for x in 0..w {
                if !before.get(x, y) {
                    continue;
                }
                let mut n = 0usize;
                for (bit, &(dx, dy)) in NEIGHBOURS.iter().enumerate() {
                    let (nx, ny) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                    if nx >= 0 && ny >= 0 && before.get(nx as usize, ny as usize) {
                        n |= 1 << bit;
                    }
                }
                if lut[n] {
                    skel.set(x, y, false);
                }
            }
        }
    }
    skel
}
