//! Otsu against GNU Octave's `graythresh` and scikit-image/OpenCV, and the improved-Otsu rule
//! against `reference/canny/<name>/nx.csv`, on every reference input.

use image::GrayImage;
use seg_otsu::{Histogram, ImprovedOtsuParams, Preset, TieRule, improved_otsu, otsu};
use test_fixtures::{csv_value, path, reference_input as input, reference_inputs};

/// `column` of the row whose first field is `key`, as f64.
fn value(relative: &str, key: &str, column: &str) -> f64 {
    csv_value(relative, key, column).parse().unwrap()
}

#[test]
fn tie_mean_otsu_equals_octave_graythresh_on_every_input() {
    let names = reference_inputs();
    assert_eq!(names.len(), 59);
    for name in names {
        let csv = format!("reference/octave/{name}/thresholds.csv");
        let result = otsu(&Histogram::of(&input(&name)), TieRule::Mean).unwrap();
        assert_eq!(
            result.level.grey(),
            value(&csv, "otsu", "level_x255"),
            "{name}: index"
        );
        let em = value(&csv, "otsu_em", "level");
        assert!(
            (result.effectiveness - em).abs() <= 1e-12,
            "{name}: EM {} vs {em}",
            result.effectiveness
        );
    }
}

#[test]
fn first_maximum_otsu_equals_scikit_image_and_opencv() {
    for name in reference_inputs() {
        let csv = format!("reference/python/{name}/thresholds.csv");
        let result = otsu(&Histogram::of(&input(&name)), TieRule::First).unwrap();
        let opencv = value(&csv, "opencv_otsu", "level_x255");
        assert_eq!(result.level.grey(), opencv, "{name}: OpenCV");
        if name == "syn_const" {
            // scikit-image returns the constant itself (77), a special case of its own; we
            // follow Octave and OpenCV: level 0, flagged degenerate.
            assert_eq!(value(&csv, "skimage_otsu", "level_x255"), 77.0);
            assert!(result.level.is_degenerate());
            assert_eq!(result.level.grey(), 0.0);
        } else {
            assert_eq!(
                result.level.grey(),
                value(&csv, "skimage_otsu", "level_x255"),
                "{name}: skimage"
            );
        }
    }
}

#[test]
fn the_tie_rules_differ_on_the_plateau_of_syn_gap() {
    let h = Histogram::of(&input("syn_gap"));
    let mean = otsu(&h, TieRule::Mean).unwrap();
    let first = otsu(&h, TieRule::First).unwrap();
    assert_eq!((mean.level.grey(), first.level.grey()), (109.0, 79.0));
    assert_eq!(mean.maxima, (79, 139));
    // Same mask: no pixel lies on the plateau.
    let img = input("syn_gap");
    assert_eq!(mean.level.binarize(&img), first.level.binarize(&img));
}

#[test]
fn improved_otsu_rule_equals_the_reference_on_every_input_and_preset() {
    let mut fired = 0;
    for name in reference_inputs()
        .into_iter()
        .filter(|n| !n.ends_with("_mask"))
    {
        let image = input(&name);
        let csv = format!("reference/canny/{name}/nx.csv");
        for preset in Preset::ALL {
            let report = improved_otsu(&image, &ImprovedOtsuParams::preset(preset)).unwrap();
            // The reference tables spell presets in snake case.
            let column = preset.name().replace('-', "_");
            let at = format!("{name}/{column}");
            assert_eq!(
                report.otsu.level.value(),
                value(
                    &format!("reference/canny/{name}/otsu.csv"),
                    &report_key(&name),
                    "level"
                ),
                "{at}: T"
            );
            assert_eq!(
                report.small_contours as f64,
                value(&csv, &column, "n_x"),
                "{at}: N_x"
            );
            assert_eq!(
                f64::from(u8::from(report.fired)),
                value(&csv, &column, "fires"),
                "{at}: fires"
            );
            fired += usize::from(report.fired);
        }
    }
    assert!(fired > 0);
}

/// otsu.csv has a single data row; its first field is the level itself.
fn report_key(name: &str) -> String {
    let mut reader =
        csv::Reader::from_path(path(&format!("reference/canny/{name}/otsu.csv"))).unwrap();
    reader.records().next().unwrap().unwrap()[0].to_string()
}

#[test]
fn no_overflow_above_2_pow_24_pixels_in_one_bin() {
    // 4200 x 4200 = 17.64 M pixels: 17.5 M at grey 10 and 140 000 at grey 200.
    let (w, h) = (4200u32, 4200u32);
    let bright = 140_000u64;
    let img = GrayImage::from_fn(w, h, |x, y| {
        let i = u64::from(y) * u64::from(w) + u64::from(x);
        image::Luma([if i < bright { 200 } else { 10 }])
    });
    let hist = Histogram::of(&img);
    assert!(hist.count(10) > 1 << 24);
    assert_eq!(hist.total(), u64::from(w) * u64::from(h));
    let result = otsu(&hist, TieRule::Mean).unwrap();
    // Two values: every k in 10..=199 ties, the mean is 104.5, effectiveness 1.
    assert_eq!(result.level.grey(), 104.5);
    assert!((result.effectiveness - 1.0).abs() < 1e-12);
}
