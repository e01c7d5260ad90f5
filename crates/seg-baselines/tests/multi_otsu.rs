//! Multi-level Otsu against scikit-image 0.26 (fixture from
//! `fixtures/reference/multiotsu/make_multiotsu_fixtures.py`) and against our own Otsu.

use seg_baselines::multi_otsu;
use seg_otsu::{Histogram, TieRule, otsu};
use test_fixtures::{path, reference_input as input, reference_inputs};

#[test]
fn two_classes_is_first_maximum_otsu_on_every_input() {
    for name in reference_inputs() {
        let h = Histogram::of(&input(&name));
        let ours = multi_otsu(&h, 2).unwrap();
        let otsu = otsu(&h, TieRule::First).unwrap().level;
        if otsu.is_degenerate() {
            assert!(ours[0].is_degenerate(), "{name}");
        } else {
            assert_eq!(ours[0].grey(), otsu.grey(), "{name}");
        }
    }
}

/// scikit-image's multi-Otsu kernel accumulates in float32, so where two splits nearly tie its
/// choice can move by one grey level (2 classes on `scotsman_port`: 83, where its own
/// `threshold_otsu` and ours give 82). We require agreement within one level, and count the
/// exact matches so a regression shows.
#[test]
fn agrees_with_scikit_image_within_one_grey_level() {
    let table = std::fs::read_to_string(path("reference/multiotsu/multiotsu.csv")).unwrap();
    let (mut exact, mut total) = (0, 0);
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let classes: usize = f[1].parse().unwrap();
        let theirs: Vec<f64> = f[2].split(' ').map(|v| v.parse().unwrap()).collect();
        let ours: Vec<f64> = multi_otsu(&Histogram::of(&input(f[0])), classes)
            .unwrap()
            .iter()
            .map(|l| l.grey())
            .collect();
        assert_eq!(ours.len(), theirs.len());
        for (a, b) in ours.iter().zip(&theirs) {
            assert!(
                (a - b).abs() <= 1.0,
                "{} / {classes} classes: ours {ours:?}, skimage {theirs:?}",
                f[0]
            );
        }
        exact += usize::from(ours == theirs);
        total += 1;
    }
    eprintln!("multi-Otsu: {exact} of {total} threshold sets equal scikit-image exactly");
    assert!(exact * 10 >= total * 8, "{exact} of {total} exact");
}

#[test]
fn bad_class_counts_and_tiny_histograms() {
    let img = image::GrayImage::from_raw(2, 1, vec![10, 20]).unwrap();
    let h = Histogram::of(&img);
    assert!(multi_otsu(&h, 1).is_err());
    assert!(multi_otsu(&h, 5).is_err());
    // Two occupied levels cannot make three classes.
    let t = multi_otsu(&h, 3).unwrap();
    assert!(t.iter().all(|l| l.is_degenerate()));
}
