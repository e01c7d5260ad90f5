//! An ARIS recording's frames are the sonar's own samples × beams, so the detector flattens
//! them with rows as ranges and columns as beams.

use sonar_detect::{
    Detector, FanLayout, Method, Preset, ReadOptions, Source, flatten_range_bearing,
};

#[test]
fn aris_frames_are_flattened_as_polar_frames() {
    let path = test_fixtures::path("aris/sample.aris");
    let options = ReadOptions {
        frame: Some(1),
        ..ReadOptions::default()
    };
    let detector = Detector::new(Method::MaxEntropy, Preset::Fls).with_flattening(true);
    let mut found = Vec::new();
    detector
        .detect_file::<sonar_detect::Error>(&path, &options, |image| {
            found.push(image);
            Ok(())
        })
        .unwrap();
    let [image] = found.as_slice() else {
        panic!("one frame asked for, {} given", found.len());
    };
    assert_eq!(image.source, Source::Frame(1));
    let flat = flatten_range_bearing(&image.image, FanLayout::Polar);
    let by_hand = Detector::new(Method::MaxEntropy, Preset::Fls)
        .segment(&flat)
        .unwrap();
    assert_eq!(image.segmentation.level, by_hand.level);
    assert_eq!(image.segmentation.regions.regions, by_hand.regions.regions);
    let plain = Detector::new(Method::MaxEntropy, Preset::Fls)
        .segment(&image.image)
        .unwrap();
    assert_ne!(plain.level, by_hand.level, "the frame was flattened");
}
