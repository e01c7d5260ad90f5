//! Coverage-guided fuzzing of the whole detector on small images: decoding, the 8-bit mapping,
//! every segmentation method and Algorithm 2. The first byte picks the method, the preset and
//! a thread count: the image is segmented on one thread and in that many row bands, which
//! must agree (the bands' borders are where a banded pass can go wrong); one of its bits cuts
//! the image to a forward-looking fan (zero outside a 30° sector whose apex lies below the
//! image), which the default method on `fls` segments in range × bearing cells.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_detect::{Detector, ImprovedOtsuParams, Method, Preset};
use sonar_io::{Gray8Mapping, LoadOptions, decode_raster, raster_to_gray8};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&choice, bytes)) = data.split_first() else {
        return;
    };
    let options = LoadOptions {
        max_pixels: 1 << 16,
    };
    let Ok(raster) = decode_raster(bytes, Path::new("<fuzz>"), &options) else {
        return;
    };
    let Ok(mut grey) = raster_to_gray8(raster, &Gray8Mapping::default()) else {
        return;
    };
    if choice & 0x08 != 0 {
        let apex = 1.5 * f64::from(grey.height());
        test_fixtures::cut_to_fan(&mut grey, apex, apex);
    }
    let method = Method::ALL[usize::from(choice) % Method::ALL.len()];
    let preset = Preset::ALL[usize::from(choice / 16) % Preset::ALL.len()];
    let detector = Detector::new(method, preset);
    let threads = 2 + usize::from(choice >> 6);
    let banded = detector.with_params(ImprovedOtsuParams {
        threads,
        ..*detector.params()
    });
    let one = detector.segment(&grey);
    assert_eq!(one.as_ref().ok(), banded.segment(&grey).as_ref().ok());
    if let Ok(s) = one {
        for r in &s.regions.regions {
            assert!(
                r.area > 0 && r.max_x < grey.width() as usize && r.max_y < grey.height() as usize
            );
        }
        // The contrast scores, when measured, are one finite number per region.
        assert!(s.contrast.is_empty() || s.contrast.len() == s.regions.regions.len());
        assert!(s.contrast.iter().all(|c| c.is_finite()), "{:?}", s.contrast);
        // A merged fragment points at a reported detection (the default merges them).
        for (k, into) in s.merged_into.iter().enumerate() {
            if let Some(j) = *into {
                assert!(j != k && s.is_detection(j));
            }
        }
    }
});
