//! Properties: every level in [0, 1] and finite; local masks commute with a 180° rotation
//! (both border modes are symmetric); degenerate and empty input.

use image::GrayImage;
use proptest::prelude::*;
use seg_baselines::{
    Border, BradleyRoth, Error, Intermeans, Isodata, Iterative, Li, LocalThreshold, MaxEntropy,
    Mean, Moments, Niblack, Sauvola, Triangle, Yen, multi_otsu,
};
use seg_otsu::{GlobalThreshold, Histogram};

fn globals() -> Vec<Box<dyn GlobalThreshold>> {
    vec![
        Box::new(MaxEntropy),
        Box::new(Iterative),
        Box::new(Isodata),
        Box::new(Li),
        Box::new(Yen),
        Box::new(Triangle),
        Box::new(Mean),
        Box::new(Moments),
        Box::new(Intermeans),
    ]
}

fn images() -> impl Strategy<Value = GrayImage> {
    (1u32..30, 1u32..30, 1u8..=255, any::<u8>()).prop_flat_map(|(w, h, spread, base)| {
        prop::collection::vec(0..=spread, (w * h) as usize).prop_map(move |px| {
            GrayImage::from_raw(
                w,
                h,
                px.into_iter().map(|v| v.saturating_add(base)).collect(),
            )
            .unwrap()
        })
    })
}

fn rotate180(img: &GrayImage) -> GrayImage {
    let (w, h) = img.dimensions();
    GrayImage::from_fn(w, h, |x, y| *img.get_pixel(w - 1 - x, h - 1 - y))
}

fn locals() -> Vec<Box<dyn LocalThreshold>> {
    vec![
        Box::new(BradleyRoth::default()),
        Box::new(BradleyRoth {
            window: Some(7),
            t: 0.1,
        }),
        Box::new(Sauvola {
            window: 5,
            ..Default::default()
        }),
        Box::new(Sauvola {
            window: 9,
            border: Border::Clip,
            ..Default::default()
        }),
        Box::new(Niblack {
            window: 11,
            ..Default::default()
        }),
        Box::new(Niblack {
            window: 3,
            border: Border::Clip,
            ..Default::default()
        }),
    ]
}

proptest! {
    #[test]
    fn every_global_level_is_finite_and_in_range(img in images()) {
        let h = Histogram::of(&img);
        for method in globals() {
            let level = method.level(&h).unwrap();
            prop_assert!(level.value().is_finite() && (0.0..=1.0).contains(&level.value()), "{}: {:?}", method.name(), level);
        }
        for classes in 2..=4 {
            for level in multi_otsu(&h, classes).unwrap() {
                prop_assert!((0.0..=1.0).contains(&level.value()));
            }
        }
    }

    #[test]
    fn local_masks_commute_with_a_half_turn(img in images()) {
        let turned = rotate180(&img);
        for method in locals() {
            let a = method.mask(&img).unwrap();
            let b = method.mask(&turned).unwrap();
            let (w, h) = (a.width(), a.height());
            for y in 0..h {
                for x in 0..w {
                    prop_assert_eq!(a.get(x, y), b.get(w - 1 - x, h - 1 - y), "{} at ({}, {})", method.name(), x, y);
                }
            }
            let surface = method.surface(&img).unwrap();
            prop_assert!(surface.values().iter().all(|t| t.is_finite()));
            prop_assert!((0.0..=1.0).contains(&surface.mean_level()));
        }
    }
}

#[test]
fn constant_images_are_degenerate_not_nan() {
    let flat = GrayImage::from_pixel(9, 7, image::Luma([77]));
    let h = Histogram::of(&flat);
    for method in globals() {
        let level = method.level(&h).unwrap();
        assert!(level.is_degenerate(), "{}", method.name());
        assert!(level.value().is_finite(), "{}", method.name());
    }
    // On a constant c the window std is 0: Bradley's T = 0.85 c and Sauvola's T = 0.8 c lie
    // below c (all foreground), Niblack's T = c does not (all background).
    for method in locals() {
        let expected = if method.name() == "niblack" { 0 } else { 63 };
        assert_eq!(
            method.mask(&flat).unwrap().count(),
            expected,
            "{}",
            method.name()
        );
    }
}

#[test]
fn empty_input_is_an_error() {
    let empty = Histogram::from_counts([0; 256]);
    for method in globals() {
        assert_eq!(
            method.level(&empty),
            Err(seg_otsu::Error::EmptyHistogram),
            "{}",
            method.name()
        );
    }
    for method in locals() {
        assert_eq!(
            method.surface(&GrayImage::new(0, 3)).unwrap_err(),
            Error::EmptyImage
        );
    }
    let even = Sauvola {
        window: 4,
        ..Default::default()
    };
    assert_eq!(
        even.surface(&GrayImage::new(3, 3)).unwrap_err(),
        Error::EvenWindow(4)
    );
    let bad_t = BradleyRoth {
        window: None,
        t: 1.0,
    };
    assert!(matches!(
        bad_t.surface(&GrayImage::new(3, 3)),
        Err(Error::InvalidParameter { .. })
    ));
}
