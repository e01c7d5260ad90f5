//! Labelling and region statistics against a flood-fill oracle on random masks, and the
//! symmetries every component operation must have.

use edge_morph::{
    Algorithm2Params, Connectivity, Mask, area_open, bridge, dilate_square, fill_holes, label,
    landmark_centroids,
};
use proptest::prelude::*;
use std::collections::VecDeque;

/// Flood-fill labelling in raster order of first pixel: the obviously-correct oracle.
fn oracle_labels(m: &Mask, conn: Connectivity) -> Vec<u32> {
    let (w, h) = (m.width(), m.height());
    let mut labels = vec![0u32; w * h];
    let mut next = 0;
    let offsets: &[(i64, i64)] = match conn {
        Connectivity::Four => &[(1, 0), (-1, 0), (0, 1), (0, -1)],
        Connectivity::Eight => &[
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ],
    };
    for start in 0..w * h {
        if !m.get(start % w, start / w) || labels[start] != 0 {
            continue;
        }
        next += 1;
        labels[start] = next;
        let mut queue = VecDeque::from([start]);
        while let Some(p) = queue.pop_front() {
            let (x, y) = ((p % w) as i64, (p / w) as i64);
            for &(dx, dy) in offsets {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    continue;
                }
                let q = ny as usize * w + nx as usize;
                if m.get(nx as usize, ny as usize) && labels[q] == 0 {
                    labels[q] = next;
                    queue.push_back(q);
                }
            }
        }
    }
    labels
}

fn masks() -> impl Strategy<Value = Mask> {
    (1usize..40, 1usize..40, 0.1f64..0.9).prop_flat_map(|(w, h, density)| {
        prop::collection::vec(prop::bool::weighted(density), w * h)
            .prop_map(move |bits| Mask::from_fn(w, h, |x, y| bits[y * w + x]))
    })
}

fn connectivities() -> impl Strategy<Value = Connectivity> {
    prop_oneof![Just(Connectivity::Four), Just(Connectivity::Eight)]
}

fn flip_h(m: &Mask) -> Mask {
    Mask::from_fn(m.width(), m.height(), |x, y| m.get(m.width() - 1 - x, y))
}

fn flip_v(m: &Mask) -> Mask {
    Mask::from_fn(m.width(), m.height(), |x, y| m.get(x, m.height() - 1 - y))
}

fn rotate90(m: &Mask) -> Mask {
    // (x, y) of the rotated image comes from (y, h − 1 − x) of the original.
    Mask::from_fn(m.height(), m.width(), |x, y| m.get(y, m.height() - 1 - x))
}

/// Sorted component areas: a labelling invariant under any symmetry of the grid.
fn areas(m: &Mask, conn: Connectivity) -> Vec<u64> {
    let mut a: Vec<u64> = label(m.view(), conn)
        .regions
        .iter()
        .map(|r| r.area)
        .collect();
    a.sort_unstable();
    a
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Algorithm 2 with its labelling in row bands gives every intermediate and region of
    /// the one-band run, for any number of threads.
    #[test]
    fn algorithm2_in_bands_is_algorithm2(m in masks(), threads in 2usize..6) {
        let one = Algorithm2Params::with_min_area(3);
        let banded = Algorithm2Params { threads, ..one };
        prop_assert_eq!(
            landmark_centroids(m.view(), &banded).unwrap(),
            landmark_centroids(m.view(), &one).unwrap()
        );
    }

    #[test]
    fn labels_equal_the_flood_fill_oracle(m in masks(), conn in connectivities()) {
        let ours = label(m.view(), conn);
        prop_assert_eq!(&ours.labels, &oracle_labels(&m, conn));
    }

    #[test]
    fn region_statistics_equal_the_oracle(m in masks(), conn in connectivities()) {
        let ours = label(m.view(), conn);
        let oracle = oracle_labels(&m, conn);
        let w = m.width();
        for (k, r) in ours.regions.iter().enumerate() {
            let pixels: Vec<(usize, usize)> = oracle.iter().enumerate()
                .filter(|&(_, &l)| l == k as u32 + 1)
                .map(|(i, _)| (i % w, i / w))
                .collect();
            prop_assert_eq!(r.area, pixels.len() as u64);
            prop_assert_eq!(r.sum_x, pixels.iter().map(|p| p.0 as u64).sum::<u64>());
            prop_assert_eq!(r.sum_y, pixels.iter().map(|p| p.1 as u64).sum::<u64>());
            prop_assert_eq!(r.min_x, pixels.iter().map(|p| p.0).min().unwrap());
            prop_assert_eq!(r.max_x, pixels.iter().map(|p| p.0).max().unwrap());
            prop_assert_eq!(r.min_y, pixels.iter().map(|p| p.1).min().unwrap());
            prop_assert_eq!(r.max_y, pixels.iter().map(|p| p.1).max().unwrap());
            prop_assert_eq!(r.first_pixel_column_major, *pixels.iter().min().unwrap());
        }
    }

    #[test]
    fn labelling_is_invariant_under_flips_and_rotation(m in masks(), conn in connectivities()) {
        let a = areas(&m, conn);
        prop_assert_eq!(&areas(&flip_h(&m), conn), &a);
        prop_assert_eq!(&areas(&flip_v(&m), conn), &a);
        prop_assert_eq!(&areas(&rotate90(&m), conn), &a);
    }

    #[test]
    fn morphology_commutes_with_flips_and_rotation(m in masks(), conn in connectivities(), min_area in 1u64..12) {
        type Op = Box<dyn Fn(&Mask) -> Mask>;
        let ops: Vec<(&str, Op)> = vec![
            ("area_open", Box::new(move |x: &Mask| area_open(x.view(), min_area, conn))),
            ("bridge", Box::new(|x: &Mask| bridge(x.view()))),
            ("dilate", Box::new(|x: &Mask| dilate_square(x.view(), 3).unwrap())),
            ("fill_holes", Box::new(move |x: &Mask| fill_holes(x.view(), conn))),
        ];
        for (name, op) in &ops {
            let out = op(&m);
            prop_assert_eq!(&op(&flip_h(&m)), &flip_h(&out), "{} / flip_h", name);
            prop_assert_eq!(&op(&flip_v(&m)), &flip_v(&out), "{} / flip_v", name);
            prop_assert_eq!(&op(&rotate90(&m)), &rotate90(&out), "{} / rotate90", name);
        }
    }

    #[test]
    fn dilation_by_5_is_two_dilations_by_3_and_a_neighbourhood_max(m in masks()) {
        let d5 = dilate_square(m.view(), 5).unwrap();
        let (w, h) = (m.width(), m.height());
        let expected = Mask::from_fn(w, h, |x, y| {
            (x.saturating_sub(2)..(x + 3).min(w)).any(|sx| (y.saturating_sub(2)..(y + 3).min(h)).any(|sy| m.get(sx, sy)))
        });
        prop_assert_eq!(d5, expected);
    }
}

#[test]
fn empty_and_degenerate_masks_are_fine() {
    for (w, h) in [(0, 0), (0, 5), (5, 0), (1, 1)] {
        let m = Mask::new(w, h);
        assert!(label(m.view(), Connectivity::Eight).regions.is_empty());
        assert_eq!(fill_holes(m.view(), Connectivity::Four).count(), 0);
        assert_eq!(dilate_square(m.view(), 3).unwrap().count(), 0);
        assert_eq!(bridge(m.view()).count(), 0);
    }
    let one = Mask::from_fn(1, 1, |_, _| true);
    assert_eq!(label(one.view(), Connectivity::Four).regions.len(), 1);
    assert!(dilate_square(one.view(), 4).is_err());
}
