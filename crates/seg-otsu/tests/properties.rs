//! Properties of the levels: range, two-valued images, permutation invariance, binarisation,
//! degenerate and bad input.

use image::GrayImage;
use proptest::prelude::*;
use seg_otsu::{
    Error, GlobalThreshold, Histogram, ImprovedOtsuParams, Otsu, TieRule, improved_otsu, otsu,
};

fn images() -> impl Strategy<Value = GrayImage> {
    (1u32..40, 1u32..40).prop_flat_map(|(w, h)| {
        prop::collection::vec(any::<u8>(), (w * h) as usize)
            .prop_map(move |px| GrayImage::from_raw(w, h, px).unwrap())
    })
}

proptest! {
    #[test]
    fn levels_lie_in_zero_one(img in images(), first in any::<bool>()) {
        let ties = if first { TieRule::First } else { TieRule::Mean };
        let r = otsu(&Histogram::of(&img), ties).unwrap();
        prop_assert!((0.0..=1.0).contains(&r.level.value()));
        prop_assert!((0.0..=1.0).contains(&r.effectiveness));
    }

    #[test]
    fn two_values_give_a_level_in_between(a in 0u8..255, gap in 1u8..=255, n_a in 1usize..200, n_b in 1usize..200) {
        let b = a.saturating_add(gap);
        prop_assume!(b > a);
        let mut px = vec![a; n_a];
        px.extend(std::iter::repeat_n(b, n_b));
        let img = GrayImage::from_raw(px.len() as u32, 1, px).unwrap();
        for ties in [TieRule::Mean, TieRule::First] {
            let t = otsu(&Histogram::of(&img), ties).unwrap().level;
            prop_assert!(f64::from(a) <= t.grey() && t.grey() < f64::from(b), "{:?} {}", ties, t.grey());
            let bw = t.binarize(&img);
            prop_assert_eq!(bw.count(), n_b);
        }
    }

    #[test]
    fn level_is_invariant_under_pixel_permutation(img in images(), seed in any::<u64>()) {
        let mut px = img.as_raw().clone();
        // Fisher–Yates with a splitmix stream.
        let mut s = seed;
        for i in (1..px.len()).rev() {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let j = ((s ^ (s >> 31)).wrapping_mul(0xBF58_476D_1CE4_E5B9) % (i as u64 + 1)) as usize;
            px.swap(i, j);
        }
        let shuffled = GrayImage::from_raw(img.width(), img.height(), px).unwrap();
        prop_assert_eq!(Otsu::default().level_of(&img).unwrap(), Otsu::default().level_of(&shuffled).unwrap());
    }

    #[test]
    fn histogram_counts_every_pixel_once(img in images()) {
        let h = Histogram::of(&img);
        prop_assert_eq!(h.total(), u64::from(img.width() * img.height()));
        for v in 0..=255u8 {
            prop_assert_eq!(h.count(v), img.as_raw().iter().filter(|&&p| p == v).count() as u64);
        }
    }

    #[test]
    fn binarize_mapped_is_the_map_then_the_strict_comparison(
        img in images(),
        grey in 0.0f64..=255.0,
        map in prop::collection::vec(any::<u8>(), 256),
        sorted in any::<bool>(),
    ) {
        // Sorted maps take the one-comparison path, the others the table; both must be
        // `map[v] > grey` per pixel.
        let mut map: [u8; 256] = map.try_into().unwrap();
        if sorted {
            map.sort_unstable();
        }
        let level = seg_otsu::Level::from_grey(grey);
        let bw = level.binarize_mapped(&img, &map);
        let expected: Vec<u8> = img.as_raw().iter().map(|&v| u8::from(f64::from(map[usize::from(v)]) > grey)).collect();
        prop_assert_eq!(bw.as_bytes(), &expected[..]);
    }

    #[test]
    fn improved_otsu_never_lowers_the_threshold(img in images()) {
        let r = improved_otsu(&img, &ImprovedOtsuParams { limit: 0, ..Default::default() }).unwrap();
        prop_assert!(r.refined_on_original >= r.otsu.level.value() - 1e-12);
        prop_assert!(r.binary.count() <= r.otsu.level.binarize(&img).count());
    }

    /// Threads (the histogram's parts, Canny's and N_x's row bands) change nothing in the
    /// report, more threads than pixels included.
    #[test]
    fn improved_otsu_on_threads_is_the_one_thread_report(img in images(), threads in 2usize..8) {
        let params = ImprovedOtsuParams { limit: 0, ..Default::default() };
        let one = improved_otsu(&img, &params).unwrap();
        prop_assert_eq!(improved_otsu(&img, &ImprovedOtsuParams { threads, ..params }).unwrap(), one);
    }
}

#[test]
fn binarize_mapped_where_every_level_or_none_passes() {
    let img = GrayImage::from_raw(3, 2, vec![0, 1, 2, 128, 254, 255]).unwrap();
    let level = seg_otsu::Level::from_grey(0.0);
    assert_eq!(level.binarize_mapped(&img, &[1; 256]).count(), 6);
    assert_eq!(level.binarize_mapped(&img, &[0; 256]).count(), 0);
    assert_eq!(
        seg_otsu::Level::from_grey(254.5).binarize(&img).as_bytes(),
        &[0, 0, 0, 0, 0, 1]
    );
}

#[test]
fn constant_and_empty_inputs() {
    let flat = GrayImage::from_pixel(8, 8, image::Luma([77]));
    let r = otsu(&Histogram::of(&flat), TieRule::Mean).unwrap();
    assert!(r.level.is_degenerate());
    assert_eq!((r.level.grey(), r.effectiveness), (0.0, 0.0));
    let report = improved_otsu(&flat, &ImprovedOtsuParams::default()).unwrap();
    assert_eq!((report.small_contours, report.fired), (0, false));
    assert_eq!(
        otsu(&Histogram::from_counts([0; 256]), TieRule::Mean),
        Err(Error::EmptyHistogram)
    );
    let empty = GrayImage::new(0, 0);
    assert!(matches!(
        improved_otsu(&empty, &ImprovedOtsuParams::default()),
        Err(Error::EmptyHistogram)
    ));
    let one = GrayImage::from_pixel(1, 1, image::Luma([200]));
    assert!(improved_otsu(&one, &ImprovedOtsuParams::default()).is_ok());
}

#[test]
fn bad_parameters_are_errors() {
    let img = GrayImage::from_pixel(4, 4, image::Luma([1]));
    for gamma in [0.0, -1.0, f64::NAN] {
        let p = ImprovedOtsuParams {
            gamma,
            ..Default::default()
        };
        assert!(matches!(
            improved_otsu(&img, &p),
            Err(Error::InvalidParameter { name: "gamma", .. })
        ));
    }
    for canny_high in [0.0, 1.5, f64::NAN] {
        let p = ImprovedOtsuParams {
            canny_high,
            ..Default::default()
        };
        assert!(matches!(
            improved_otsu(&img, &p),
            Err(Error::InvalidParameter {
                name: "canny_high",
                ..
            })
        ));
    }
}

#[test]
fn masked_histogram_counts_only_the_mask() {
    let img = GrayImage::from_raw(4, 1, vec![1, 2, 3, 4]).unwrap();
    let mask = edge_morph::Mask::from_bytes(4, 1, vec![0, 1, 0, 1]).unwrap();
    let h = Histogram::of_masked(&img, mask.view()).unwrap();
    assert_eq!(
        (h.total(), h.count(2), h.count(4), h.count(1)),
        (2, 1, 1, 0)
    );
    let wrong = edge_morph::Mask::new(3, 1);
    assert!(matches!(
        Histogram::of_masked(&img, wrong.view()),
        Err(Error::MaskSize { .. })
    ));
}
