//! Canny on shapes with known answers, bad parameters, and symmetry properties.

use edge_morph::{
    CannyParams, CannyThresholds, Connectivity, Error, FloatImage, Mask, canny,
    canny_smoothed_mask, filter_replicate, gaussian_kernel_2d, regions,
};
use proptest::prelude::*;

fn image(w: usize, h: usize, f: impl Fn(usize, usize) -> f64) -> FloatImage {
    FloatImage::from_vec(w, h, (0..w * h).map(|i| f(i % w, i / w)).collect()).unwrap()
}

fn scalar(t: f64) -> CannyParams {
    CannyParams {
        thresholds: CannyThresholds::Scalar(t),
        ..Default::default()
    }
}

fn edge_columns(edges: &Mask, y: usize) -> Vec<usize> {
    (0..edges.width()).filter(|&x| edges.get(x, y)).collect()
}

#[test]
fn vertical_step_gives_one_line_at_the_step() {
    // The step lies at x = 19.75: the magnitude peaks at column 20 alone.
    let step = image(40, 30, |x, _| match x {
        0..=19 => 0.0,
        20 => 0.75,
        _ => 1.0,
    });
    let edges = canny(&step, &scalar(0.3)).unwrap().edges;
    for y in 1..29 {
        assert_eq!(edge_columns(&edges, y), vec![20], "row {y}");
    }
    assert!(
        !(0..40).any(|x| edges.get(x, 0) || edges.get(x, 29)),
        "border is never an edge"
    );
}

#[test]
fn step_between_pixel_centres_gives_a_two_pixel_line_that_thinning_halves() {
    // Exactly between columns 19 and 20 the two magnitudes tie, and MATLAB's `>=` keeps both:
    // the reason older MATLAB releases thinned after hysteresis.
    let step = image(40, 30, |x, _| if x >= 20 { 1.0 } else { 0.0 });
    let edges = canny(&step, &scalar(0.3)).unwrap().edges;
    for y in 1..29 {
        assert_eq!(edge_columns(&edges, y), vec![19, 20], "row {y}");
    }
    let thinned = canny(
        &step,
        &CannyParams {
            thin: true,
            ..scalar(0.3)
        },
    )
    .unwrap()
    .edges;
    for y in 2..28 {
        assert_eq!(
            edge_columns(&thinned, y).len(),
            1,
            "row {y}: {:?}",
            edge_columns(&thinned, y)
        );
    }
}

#[test]
fn disc_gives_one_closed_ring() {
    let disc = image(64, 64, |x, y| {
        let (dx, dy) = (x as f64 - 31.5, y as f64 - 31.5);
        if dx * dx + dy * dy <= 15.0 * 15.0 {
            1.0
        } else {
            0.0
        }
    });
    let edges = canny(&disc, &scalar(0.3)).unwrap().edges;
    let rings = regions(edges.view(), Connectivity::Eight);
    assert_eq!(rings.len(), 1, "one connected contour");
    // Closed: the inside is a separate background component from the outside.
    let filled = edge_morph::fill_holes(edges.view(), Connectivity::Four);
    assert!(
        filled.count() > edges.count() + 500,
        "the ring encloses the disc"
    );
    let ring = &rings[0];
    let (cx, cy) = ring.centroid();
    assert!(
        (cx - 31.5).abs() < 0.5 && (cy - 31.5).abs() < 0.5,
        "centred: {cx}, {cy}"
    );
}

#[test]
fn constant_image_has_no_edges_and_no_nan() {
    // Without the rounding guard these give 324 edge pixels: the derivative of a constant
    // is ~1e-17 of noise that normalisation scales to 1.
    for value in [0.0, 0.3, 0.5, 0.7, 1.0, 77.0 / 255.0] {
        let flat = image(20, 20, |_, _| value);
        for thresholds in [CannyThresholds::Automatic, CannyThresholds::Scalar(0.1)] {
            let out = canny(
                &flat,
                &CannyParams {
                    thresholds,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(out.edges.count(), 0, "value {value}");
            assert!(out.low.is_finite() && out.high.is_finite());
        }
    }
}

#[test]
fn tiny_and_empty_images_have_no_edges() {
    for (w, h) in [(0, 0), (1, 1), (2, 5), (5, 2), (0, 7)] {
        let img = image(w, h, |x, y| ((x + y) % 2) as f64);
        let out = canny(&img, &CannyParams::default()).unwrap();
        assert_eq!(
            (out.edges.width(), out.edges.height(), out.edges.count()),
            (w, h, 0)
        );
    }
}

#[test]
fn invalid_parameters_are_errors() {
    let img = image(8, 8, |x, _| x as f64);
    for t in [0.0, 1.0, -0.2, f64::NAN] {
        assert!(
            matches!(
                canny(&img, &scalar(t)),
                Err(Error::InvalidThresholds { .. })
            ),
            "t = {t}"
        );
    }
    let pair = CannyParams {
        thresholds: CannyThresholds::Pair {
            low: 0.5,
            high: 0.4,
        },
        ..Default::default()
    };
    assert!(matches!(
        canny(&img, &pair),
        Err(Error::InvalidThresholds { .. })
    ));
    for sigma in [0.0, -1.0, f64::INFINITY] {
        let p = CannyParams {
            sigma,
            ..Default::default()
        };
        assert!(matches!(canny(&img, &p), Err(Error::InvalidSigma(_))));
    }
    assert!(matches!(
        FloatImage::from_vec(2, 1, vec![0.0, f64::NAN]),
        Err(Error::NonFinite { index: 1, .. })
    ));
}

#[test]
fn thinning_only_removes_pixels() {
    let blob = image(30, 30, |x, y| {
        if (10..20).contains(&x) && (8..22).contains(&y) {
            1.0
        } else {
            0.0
        }
    });
    let plain = canny(&blob, &scalar(0.2)).unwrap().edges;
    let thin = canny(
        &blob,
        &CannyParams {
            thin: true,
            ..scalar(0.2)
        },
    )
    .unwrap()
    .edges;
    assert!(thin.count() <= plain.count());
    for y in 0..30 {
        for x in 0..30 {
            assert!(!thin.get(x, y) || plain.get(x, y));
        }
    }
}

fn flip_h(img: &FloatImage) -> FloatImage {
    let w = img.width();
    image(w, img.height(), |x, y| img.get(w - 1 - x, y).unwrap())
}

fn flip_v(img: &FloatImage) -> FloatImage {
    let h = img.height();
    image(img.width(), h, |x, y| img.get(x, h - 1 - y).unwrap())
}

fn transpose(img: &FloatImage) -> FloatImage {
    image(img.height(), img.width(), |x, y| img.get(y, x).unwrap())
}

fn mask_map(m: &Mask, w: usize, h: usize, f: impl Fn(usize, usize) -> (usize, usize)) -> Mask {
    Mask::from_fn(w, h, |x, y| {
        let (sx, sy) = f(x, y);
        m.get(sx, sy)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn canny_commutes_with_flips_and_transposition(
        (w, h, pixels) in (3usize..24, 3usize..24).prop_flat_map(|(w, h)| {
            (Just(w), Just(h), prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0f64..1.0], w * h))
        }),
        t in 0.05f64..0.6,
    ) {
        let img = FloatImage::from_vec(w, h, pixels).unwrap();
        let p = scalar(t);
        let e = canny(&img, &p).unwrap().edges;
        let eh = canny(&flip_h(&img), &p).unwrap().edges;
        prop_assert_eq!(&eh, &mask_map(&e, w, h, |x, y| (w - 1 - x, y)));
        let ev = canny(&flip_v(&img), &p).unwrap().edges;
        prop_assert_eq!(&ev, &mask_map(&e, w, h, |x, y| (x, h - 1 - y)));
        let et = canny(&transpose(&img), &p).unwrap().edges;
        prop_assert_eq!(&et, &mask_map(&e, h, w, |x, y| (y, x)));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The streamed mask path is the whole-image chain, bit for bit, at every size (1-pixel
    /// and empty ones included), for both kernels the project uses and each threshold kind.
    #[test]
    fn canny_of_a_smoothed_mask_is_canny_of_the_filtered_mask(
        (w, h, bits) in (0usize..40, 0usize..40).prop_flat_map(|(w, h)| {
            (Just(w), Just(h), prop::collection::vec(prop::bool::weighted(0.3), w * h))
        }),
        side in prop_oneof![Just(3usize), Just(5usize)],
        automatic in any::<bool>(),
        thin in any::<bool>(),
    ) {
        let mask = Mask::from_fn(w, h, |x, y| bits[y * w + x]);
        let kernel = gaussian_kernel_2d(side, 0.5).unwrap();
        let params = CannyParams {
            thresholds: if automatic { CannyThresholds::Automatic } else { CannyThresholds::Scalar(0.2) },
            thin,
            ..Default::default()
        };
        let whole = canny(&filter_replicate(&FloatImage::from_mask(&mask), &kernel).unwrap(), &params).unwrap();
        let streamed = canny_smoothed_mask(mask.view(), &kernel, &params).unwrap();
        prop_assert_eq!(streamed, whole);
    }
}

#[test]
fn the_mask_path_checks_its_kernel_like_filter_replicate() {
    let mask = Mask::from_fn(8, 8, |x, _| x > 3);
    for bad in [vec![], vec![0.25; 4], vec![0.1; 10]] {
        assert!(matches!(
            canny_smoothed_mask(mask.view(), &bad, &CannyParams::default()),
            Err(Error::InvalidFilterSize(_))
        ));
    }
}
