//! Every supported input kind, decoded from fixtures written by independent encoders
//! (Pillow, tifffile: see fixtures/synthetic/make_fixtures.py), checked pixel for pixel.

use sonar_io::{Gray8Mapping, Raster, load_gray8, load_raster};
use test_fixtures::path;

const W: u32 = 37;
const H: u32 = 23;

fn expected_u16(x: u32, y: u32) -> u16 {
    ((x * 257 + y * 4099) % 65536) as u16
}

fn expected_u8(x: u32, y: u32) -> u8 {
    ((x * 7 + y * 11) % 256) as u8
}

fn expected_rgb(x: u32, y: u32) -> [u32; 3] {
    [x * 6, y * 11, (x + y) * 3]
}

fn assert_gray16(raster: Raster) {
    let Raster::Gray16(img) = raster else {
        panic!("expected 16-bit grey, got {}", raster.sample_type())
    };
    assert_eq!((img.width(), img.height()), (W, H));
    for y in 0..H {
        for x in 0..W {
            assert_eq!(img.get(x, y), Some(expected_u16(x, y)), "pixel ({x}, {y})");
        }
    }
}

fn assert_gray8(raster: Raster, expected: impl Fn(u32, u32) -> u8) {
    let Raster::Gray8(img) = raster else {
        panic!("expected 8-bit grey, got {}", raster.sample_type())
    };
    assert_eq!(img.dimensions(), (W, H));
    for (x, y, p) in img.enumerate_pixels() {
        assert_eq!(p.0[0], expected(x, y), "pixel ({x}, {y})");
    }
}

#[test]
fn png_16_bit_grey_is_exact() {
    assert_gray16(load_raster(path("synthetic/gray16.png")).unwrap());
}

#[test]
fn tiff_16_bit_grey_is_exact() {
    assert_gray16(load_raster(path("synthetic/gray16.tif")).unwrap());
}

#[test]
fn pgm_16_bit_grey_is_exact() {
    assert_gray16(load_raster(path("synthetic/gray16.pgm")).unwrap());
}

#[test]
fn pgm_and_tiff_8_bit_grey_are_exact() {
    assert_gray8(
        load_raster(path("synthetic/gray8.pgm")).unwrap(),
        expected_u8,
    );
    assert_gray8(
        load_raster(path("synthetic/gray8.tif")).unwrap(),
        expected_u8,
    );
}

#[test]
fn tiff_32_bit_float_is_exact() {
    let raster = load_raster(path("synthetic/float32.tif")).unwrap();
    let Raster::Float32(img) = raster else {
        panic!("expected f32, got {}", raster.sample_type())
    };
    assert_eq!((img.width(), img.height()), (W, H));
    for y in 0..H {
        for x in 0..W {
            let expected = x as f32 * 0.5 - y as f32 * 1024.0 + 0.25;
            assert_eq!(img.get(x, y), Some(expected), "pixel ({x}, {y})");
        }
    }
}

#[test]
fn rgb_with_distinct_channels_is_bt601_luma_rounded() {
    let luma = |x, y| {
        let [r, g, b] = expected_rgb(x, y);
        ((299 * r + 587 * g + 114 * b + 500) / 1000) as u8
    };
    assert_gray8(load_raster(path("synthetic/rgb.png")).unwrap(), luma);
    assert_gray8(load_raster(path("synthetic/rgb.tif")).unwrap(), luma);
}

#[test]
fn rgb_tile_with_equal_channels_decodes_to_exactly_red() {
    // SDVDS side-scan tile stored as RGB with R = G = B; the reference took channel R.
    let grey = load_gray8(path("sdvds/tile.png"), &Gray8Mapping::default()).unwrap();
    let reference = load_raster(path("sdvds/tile_gray.png")).unwrap();
    let Raster::Gray8(reference) = reference else {
        panic!("reference is 8-bit")
    };
    assert_eq!(grey.dimensions(), (256, 256));
    assert_eq!(grey.as_raw(), reference.as_raw());
}

#[test]
fn rgba_mask_thresholds_to_the_reference_mask() {
    let mask = load_gray8(path("sdvds/mask.png"), &Gray8Mapping::default()).unwrap();
    let Raster::Gray8(reference) = load_raster(path("sdvds/mask_gray.png")).unwrap() else {
        panic!("reference is 8-bit")
    };
    let binary: Vec<u8> = mask
        .as_raw()
        .iter()
        .map(|&v| if v > 127 { 255 } else { 0 })
        .collect();
    assert_eq!(&binary, reference.as_raw());
    assert!(binary.contains(&255), "the mask marks the target");
}

#[test]
fn jpeg_decodes_close_to_libjpeg() {
    // JPEG decoders may differ in the last bit of the inverse DCT; the reference PNG is
    // Pillow's (libjpeg) decode of the same file.
    let grey = load_gray8(path("nksid/cylinder_183.jpg"), &Gray8Mapping::default()).unwrap();
    let Raster::Gray8(reference) = load_raster(path("nksid/cylinder_183_pillow.png")).unwrap()
    else {
        panic!("reference is 8-bit")
    };
    assert_eq!(grey.dimensions(), reference.dimensions());
    let diffs: Vec<i32> = grey
        .as_raw()
        .iter()
        .zip(reference.as_raw())
        .map(|(&a, &b)| (i32::from(a) - i32::from(b)).abs())
        .collect();
    let max = diffs.iter().copied().max().unwrap();
    let differing = diffs.iter().filter(|&&d| d > 0).count();
    assert!(max <= JPEG_MAX_DIFF, "max difference {max}");
    assert!(
        differing * 100 <= diffs.len() * JPEG_MAX_DIFFERING_PERCENT,
        "{differing} of {} pixels differ",
        diffs.len()
    );
}

// Measured with image 0.25.9 (zune-jpeg): 117 of 11 648 pixels (1.0 %) differ, each by 1.
const JPEG_MAX_DIFF: i32 = 1;
const JPEG_MAX_DIFFERING_PERCENT: usize = 2;

#[test]
fn wide_images_map_to_gray8_through_the_mapping() {
    let grey = load_gray8(path("synthetic/gray16.png"), &Gray8Mapping::MinMax).unwrap();
    let max = (0..H)
        .flat_map(|y| (0..W).map(move |x| expected_u16(x, y)))
        .max()
        .unwrap();
    for (x, y, p) in grey.enumerate_pixels() {
        let v = f64::from(expected_u16(x, y));
        let expected = (v * 255.0 / f64::from(max) + 0.5).floor() as u8;
        assert_eq!(p.0[0], expected, "pixel ({x}, {y})");
    }
}
