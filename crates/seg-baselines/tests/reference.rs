//! Agreement with scikit-image, ImageJ (numpy port), DIPUM, Bradley–Roth and Octave on every
//! reference input (`fixtures/reference/{python,octave}/<name>/`).

use image::GrayImage;
use seg_baselines::{
    BradleyRoth, Intermeans, Isodata, Iterative, Li, LocalThreshold, MaxEntropy, Moments, Niblack,
    Sauvola, Triangle, Yen,
};
use seg_otsu::{GlobalThreshold, Histogram};
use test_fixtures::{
    MaskDigest, csv_value, fnv1a64, mask_digests, reference_input as input, reference_inputs,
};

fn value(relative: &str, key: &str, column: &str) -> f64 {
    csv_value(relative, key, column).parse().unwrap()
}

fn python(name: &str, method: &str) -> f64 {
    value(
        &format!("reference/python/{name}/thresholds.csv"),
        method,
        "level_x255",
    )
}

fn octave(name: &str, method: &str) -> f64 {
    value(
        &format!("reference/octave/{name}/thresholds.csv"),
        method,
        "level_x255",
    )
}

fn level(method: &dyn GlobalThreshold, image: &GrayImage) -> seg_otsu::Level {
    method.level(&Histogram::of(image)).unwrap()
}

#[test]
fn scikit_image_methods_agree_on_every_input() {
    for name in reference_inputs() {
        let img = input(&name);
        for (method, key) in [
            (&Isodata as &dyn GlobalThreshold, "skimage_isodata"),
            (&Yen, "skimage_yen"),
            (&Triangle, "skimage_triangle"),
        ] {
            assert_eq!(
                level(method, &img).grey(),
                python(&name, key),
                "{name}: {key}"
            );
        }
        let li = level(&Li, &img).grey();
        assert!(
            (li - python(&name, "skimage_li")).abs() <= 1e-6,
            "{name}: li {li}"
        );
    }
}

#[test]
fn max_entropy_agrees_with_imagej_octave_and_imageproc() {
    let mut imageproc_checked = 0;
    for name in reference_inputs() {
        let img = input(&name);
        let ours = level(&MaxEntropy, &img);
        let imagej = python(&name, "maxentropy_kapur");
        if imagej < 0.0 {
            // ImageJ finds no candidate (constant and two-valued images): we flag degenerate.
            assert!(ours.is_degenerate(), "{name}");
            continue;
        }
        assert_eq!(ours.grey(), imagej, "{name}: ImageJ port");
        // Octave agrees with ImageJ everywhere ImageJ finds a level (reference README, note 5).
        assert_eq!(ours.grey(), octave(&name, "maxentropy"), "{name}: Octave");
        // imageproc's closed form (eq. 18 of Kapur et al.) is an independent oracle.
        let theirs = imageproc::contrast::kapur_level(&img);
        assert_eq!(
            ours.grey(),
            f64::from(theirs),
            "{name}: imageproc kapur_level"
        );
        imageproc_checked += 1;
    }
    assert!(imageproc_checked >= 45, "{imageproc_checked}");
}

#[test]
fn dipum_iterative_agrees_to_1e_12() {
    for name in reference_inputs() {
        let ours = level(&Iterative, &input(&name)).grey();
        let theirs = python(&name, "dipum_iterative");
        assert!((ours - theirs).abs() <= 1e-12, "{name}: {ours} vs {theirs}");
    }
}

#[test]
fn octave_intermeans_and_moments_agree() {
    for name in reference_inputs() {
        let img = input(&name);
        let moments = octave(&name, "moments");
        assert_eq!(level(&Moments, &img).grey(), moments, "{name}: moments");
        let intermeans = octave(&name, "intermeans");
        let ours = level(&Intermeans, &img);
        if intermeans.is_nan() {
            // Octave errors on the constant image; we return a degenerate level.
            assert!(ours.is_degenerate(), "{name}");
        } else {
            assert_eq!(ours.grey(), intermeans, "{name}: intermeans");
        }
    }
}

fn digest(mask: &edge_morph::Mask) -> MaskDigest {
    MaskDigest {
        rows: mask.height(),
        cols: mask.width(),
        count: mask.count(),
        fnv1a64: fnv1a64(mask.as_bytes()),
    }
}

#[test]
fn local_methods_agree_bit_for_bit() {
    let golden = mask_digests("python");
    for name in reference_inputs() {
        let img = input(&name);
        let bradley = BradleyRoth::default().surface(&img).unwrap();
        let level = bradley.mean_level();
        let theirs = python(&name, "bradley_mean_level") / 255.0;
        assert!(
            (level - theirs).abs() <= 1e-12 * theirs.max(1e-300),
            "{name}: {level} vs {theirs}"
        );
        let window = value(
            &format!("reference/python/{name}/details.csv"),
            "bradley_window",
            "value",
        );
        assert_eq!(
            BradleyRoth::default().window_for(img.width() as usize) as f64,
            window,
            "{name}: window"
        );
        assert_eq!(
            digest(&bradley.mask(&img)),
            golden[&(name.clone(), "bradley_mask".into())],
            "{name}: bradley"
        );
        let sauvola = Sauvola {
            window: 25,
            ..Default::default()
        }
        .mask(&img)
        .unwrap();
        assert_eq!(
            digest(&sauvola),
            golden[&(name.clone(), "sauvola_w25".into())],
            "{name}: sauvola"
        );
        let niblack = Niblack {
            window: 25,
            ..Default::default()
        }
        .mask(&img)
        .unwrap();
        assert_eq!(
            digest(&niblack),
            golden[&(name.clone(), "niblack_w25".into())],
            "{name}: niblack"
        );
    }
}
