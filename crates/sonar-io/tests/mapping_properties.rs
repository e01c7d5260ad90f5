//! Properties of the 8-bit mapping over arbitrary data, and decoder robustness on arbitrary bytes.

use proptest::prelude::*;
use sonar_io::{Error, Gray8Mapping, LoadOptions, WideImage, decode_raster};
use std::path::Path;

fn mappings() -> impl Strategy<Value = Gray8Mapping> {
    prop_oneof![
        (0.1f64..=100.0).prop_map(|percentile| Gray8Mapping::PercentileClip { percentile }),
        Just(Gray8Mapping::MinMax),
        (-1e6f64..1e6, 1e-3f64..1e6)
            .prop_map(|(lo, span)| Gray8Mapping::Window { lo, hi: lo + span }),
    ]
}

/// Output is non-decreasing in the input: sort the samples and check the mapped sequence.
fn assert_monotone<T: Copy + PartialOrd>(
    samples: &[T],
    mapped: &[u8],
) -> Result<(), TestCaseError> {
    let mut order: Vec<usize> = (0..samples.len()).collect();
    order.sort_by(|&a, &b| samples[a].partial_cmp(&samples[b]).unwrap());
    for pair in order.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if samples[a] < samples[b] {
            prop_assert!(mapped[a] <= mapped[b], "not monotone at {a}, {b}");
        } else {
            prop_assert_eq!(mapped[a], mapped[b], "equal samples map differently");
        }
    }
    Ok(())
}

proptest! {
    #[test]
    fn u16_mapping_is_monotone(
        samples in prop::collection::vec(any::<u16>(), 1..400),
        mapping in mappings(),
    ) {
        let n = samples.len() as u32;
        let img = WideImage::from_vec(n, 1, samples.clone()).unwrap();
        match img.to_gray8(&mapping) {
            Ok(grey) => assert_monotone(&samples, grey.as_raw())?,
            // Allowed only when the data leaves no window (e.g. constant samples).
            Err(Error::DegenerateWindow { lo, hi, .. }) => prop_assert!(hi <= lo),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        }
    }

    #[test]
    fn f32_mapping_is_monotone(
        samples in prop::collection::vec(-1e30f32..1e30, 1..400),
        mapping in mappings(),
    ) {
        let n = samples.len() as u32;
        let img = WideImage::from_vec(1, n, samples.clone()).unwrap();
        match img.to_gray8(&mapping) {
            Ok(grey) => assert_monotone(&samples, grey.as_raw())?,
            Err(Error::DegenerateWindow { lo, hi, .. }) => prop_assert!(hi <= lo),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        }
    }

    #[test]
    fn nan_or_infinity_anywhere_is_rejected(
        mut samples in prop::collection::vec(-1e3f32..1e3, 1..100),
        at in any::<prop::sample::Index>(),
        bad in prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(f32::NEG_INFINITY)],
        mapping in mappings(),
    ) {
        let i = at.index(samples.len());
        samples[i] = bad;
        let n = samples.len() as u32;
        let img = WideImage::from_vec(n, 1, samples).unwrap();
        let err = img.to_gray8(&mapping).unwrap_err();
        prop_assert!(matches!(err, Error::NonFiniteSample { index, .. } if index == i), "{:?}", err);
    }

    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..2048)) {
        let _ = decode_raster(&data, Path::new("<fuzz>"), &LoadOptions { max_pixels: 1 << 20 });
    }

    #[test]
    fn arbitrary_bytes_after_a_signature_never_panic(
        signature in prop_oneof![
            Just(&b"\x89PNG\r\n\x1a\n"[..]), Just(&b"II*\0"[..]), Just(&b"MM\0*"[..]),
            Just(&b"\xFF\xD8\xFF"[..]), Just(&b"P5\n"[..]), Just(&b"P6 "[..]),
        ],
        tail in prop::collection::vec(any::<u8>(), 0..2048),
    ) {
        let mut data = signature.to_vec();
        data.extend(tail);
        let _ = decode_raster(&data, Path::new("<fuzz>"), &LoadOptions { max_pixels: 1 << 20 });
    }
}

#[test]
fn percentile_clip_matches_the_spec_formula() {
    // numpy 2.4: repr(numpy.percentile(numpy.arange(0, 1001, 100), 99.5)) == 994.9999999999999
    // (the lerp is evaluated as b − (b − a)·(1 − γ) for γ ≥ 0.5, not as 995 exactly).
    let samples: Vec<u16> = (0..=10).map(|i| i * 100).collect();
    let img = WideImage::from_vec(11, 1, samples.clone()).unwrap();
    let window = img.window(&Gray8Mapping::default()).unwrap();
    assert_eq!((window.lo(), window.hi()), (0.0, 994.999_999_999_999_9));
    let grey = img.to_gray8(&Gray8Mapping::default()).unwrap();
    for (&v, &g) in samples.iter().zip(grey.as_raw()) {
        let expected = (f64::from(v) * 255.0 / window.hi() + 0.5)
            .floor()
            .min(255.0) as u8;
        assert_eq!(g, expected);
    }
    assert_eq!(grey.as_raw()[10], 255);
}

#[test]
fn constant_image_is_a_degenerate_window_not_garbage() {
    let img = WideImage::from_vec(3, 3, vec![500u16; 9]).unwrap();
    assert!(matches!(
        img.to_gray8(&Gray8Mapping::MinMax),
        Err(Error::DegenerateWindow { .. })
    ));
    // Percentile clip on a positive constant has a window [0, 500]: all map to 255.
    let grey = img.to_gray8(&Gray8Mapping::default()).unwrap();
    assert!(grey.as_raw().iter().all(|&v| v == 255));
}

#[test]
fn bad_windows_and_percentiles_are_errors() {
    let img = WideImage::from_vec(2, 1, vec![1.0f32, 2.0]).unwrap();
    let bad_window = Gray8Mapping::Window { lo: 5.0, hi: 5.0 };
    assert!(matches!(
        img.to_gray8(&bad_window),
        Err(Error::InvalidWindow { .. })
    ));
    let nan_window = Gray8Mapping::Window {
        lo: f64::NAN,
        hi: 5.0,
    };
    assert!(matches!(
        img.to_gray8(&nan_window),
        Err(Error::InvalidWindow { .. })
    ));
    for percentile in [0.0, -1.0, 100.5, f64::NAN] {
        let m = Gray8Mapping::PercentileClip { percentile };
        assert!(matches!(img.to_gray8(&m), Err(Error::InvalidPercentile(_))));
    }
}

#[test]
fn buffer_of_the_wrong_length_is_an_error() {
    let err = WideImage::from_vec(4, 4, vec![0u16; 15]).unwrap_err();
    assert!(matches!(
        err,
        Error::BufferSize {
            expected: 16,
            len: 15,
            ..
        }
    ));
}
