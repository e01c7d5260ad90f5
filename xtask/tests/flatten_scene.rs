//! Range–bearing flattening on the synthetic forward-looking scene, whose ground truth is
//! known: the fan's apex is found where the scene puts it, the near field's brightening is
//! removed, and the body's parts keep their contrast.

use sim_world::scene::ScenePreset;
use sonar_detect::{FanLayout, flatten_range_bearing};

/// The median of `values`.
fn median(mut values: Vec<u8>) -> f64 {
    values.sort_unstable();
    f64::from(values[values.len() / 2])
}

#[test]
fn the_body_scene_loses_its_range_trend_and_keeps_its_parts() {
    let scene = ScenePreset::Body.config().generate(1).unwrap();
    let image = &scene.image;
    let (w, h) = image.dimensions();
    // The scene draws its fan with the apex at the bottom centre.
    let FanLayout::Fan { apex } = FanLayout::estimate(image) else {
        panic!("the body scene was not taken for a fan");
    };
    assert!(
        (apex.1 - f64::from(w) / 2.0).abs() < 3.0 && (apex.0 - f64::from(h)).abs() < 10.0,
        "apex {apex:?} in a {w} × {h} fan"
    );
    let flat = flatten_range_bearing(image, FanLayout::Fan { apex });
    // The seabed by range, outside every part: the near field's bright band (rows 70–80 % of
    // the way down, 80 grey levels against 42 higher up) and the middle of the fan.
    let labels = &scene.labels;
    let seabed = |img: &image::GrayImage, rows: std::ops::Range<u32>| {
        let values: Vec<u8> = rows
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0[0] > 0 && labels.get_pixel(x, y).0[0] == 0)
            .map(|(x, y)| img.get_pixel(x, y).0[0])
            .collect();
        median(values)
    };
    let (near, middle) = (h * 7 / 10..h * 8 / 10, h * 3 / 10..h * 5 / 10);
    let before = seabed(image, near.clone()) - seabed(image, middle.clone());
    let after = seabed(&flat, near) - seabed(&flat, middle);
    assert!(
        before > 20.0,
        "the scene's near field is brighter: {before}"
    );
    assert!(after.abs() <= 3.0, "flattened: {after}");
    // The parts' pixels stay brighter than the flattened seabed (128): their median, over all
    // five parts, at least 10 levels above it.
    let part_median = |img: &image::GrayImage| {
        let values: Vec<u8> = img
            .enumerate_pixels()
            .filter(|&(x, y, _)| labels.get_pixel(x, y).0[0] > 0)
            .map(|(_, _, p)| p.0[0])
            .collect();
        median(values)
    };
    assert!(part_median(&flat) > 128.0 + 10.0, "{}", part_median(&flat));
}
