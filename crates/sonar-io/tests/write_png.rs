//! Grey PNGs round-trip exactly; overlays mark boxes and centroids.

use image::GrayImage;
use sonar_io::{
    Annotation, BOX_COLOUR, CENTROID_COLOUR, Raster, draw_overlay, load_raster, save_gray_png,
    save_rgb_png,
};
use std::path::PathBuf;

fn out(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sonar-io-write");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn grey_png_round_trips() {
    let img = GrayImage::from_fn(31, 17, |x, y| image::Luma([(x * 8 + y) as u8]));
    let p = out("grey.png");
    save_gray_png(&img, &p).unwrap();
    assert_eq!(load_raster(&p).unwrap(), Raster::Gray8(img));
}

#[test]
fn overlay_keeps_the_image_and_marks_regions() {
    let img = GrayImage::from_fn(40, 30, |x, _| image::Luma([x as u8 * 5]));
    let regions = [
        Annotation {
            left: 5,
            top: 4,
            width: 10,
            height: 8,
            centroid: (9.6, 7.4),
        },
        // Partly outside: clipped, not an error.
        Annotation {
            left: 35,
            top: 25,
            width: 20,
            height: 20,
            centroid: (45.0, 35.0),
        },
    ];
    let overlay = draw_overlay(&img, &regions);
    assert_eq!(overlay.dimensions(), (40, 30));
    assert_eq!(overlay.get_pixel(10, 7), &CENTROID_COLOUR);
    assert_eq!(overlay.get_pixel(5, 4), &BOX_COLOUR);
    assert_eq!(overlay.get_pixel(14, 11), &BOX_COLOUR);
    assert_eq!(overlay.get_pixel(35, 29), &BOX_COLOUR);
    // Far from any mark the grey value shows through in all three channels.
    assert_eq!(overlay.get_pixel(25, 20).0, [125, 125, 125]);
    let p = out("overlay.png");
    save_rgb_png(&overlay, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 0);
}

#[test]
fn writing_into_a_missing_folder_names_the_file() {
    let p = out("no-such-dir").join("x.png");
    let err = save_gray_png(&GrayImage::new(2, 2), &p).unwrap_err();
    assert!(err.to_string().contains("no-such-dir"), "{err}");
}
