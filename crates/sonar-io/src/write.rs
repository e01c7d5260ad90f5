//! Output for people: grey PNGs, and colour overlays of detected regions.

use crate::error::{Error, Result};
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::{draw_cross_mut, draw_hollow_rect_mut};
use imageproc::rect::Rect;
use std::path::Path;

/// Colour of region boxes in overlays (amber).
pub const BOX_COLOUR: Rgb<u8> = Rgb([255, 191, 0]);
/// Colour of centroid markers in overlays (red).
pub const CENTROID_COLOUR: Rgb<u8> = Rgb([255, 32, 32]);

/// One detected region to draw: its bounding box and centroid, in 0-based pixel coordinates
/// (`x` = column, `y` = row).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Annotation {
    /// Leftmost column inside the box.
    pub left: u32,
    /// Top row inside the box.
    pub top: u32,
    /// Box width in pixels (≥ 1).
    pub width: u32,
    /// Box height in pixels (≥ 1).
    pub height: u32,
    /// Centroid `(x, y)`; drawn as a cross at the nearest pixel.
    pub centroid: (f64, f64),
}

/// The grey image in colour, with each annotation's box outlined and its centroid crossed.
/// Boxes or markers partly outside the image are clipped, never an error.
///
/// ```
/// let grey = image::GrayImage::new(8, 8);
/// let boxes = [sonar_io::Annotation { left: 1, top: 2, width: 3, height: 3, centroid: (2.0, 3.0) }];
/// let overlay = sonar_io::draw_overlay(&grey, &boxes);
/// assert_eq!(overlay.get_pixel(2, 3), &sonar_io::CENTROID_COLOUR);
/// assert_eq!(overlay.get_pixel(1, 2), &sonar_io::BOX_COLOUR);
/// ```
pub fn draw_overlay(image: &GrayImage, annotations: &[Annotation]) -> RgbImage {
    let mut canvas = RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let v = image.get_pixel(x, y).0[0];
        Rgb([v, v, v])
    });
    for a in annotations {
        if a.width > 0 && a.height > 0 {
            let left = i32::try_from(a.left).unwrap_or(i32::MAX);
            let top = i32::try_from(a.top).unwrap_or(i32::MAX);
            let rect = Rect::at(left, top).of_size(a.width, a.height);
            draw_hollow_rect_mut(&mut canvas, rect, BOX_COLOUR);
        }
        let (cx, cy) = a.centroid;
        if cx.is_finite() && cy.is_finite() {
            // `as` saturates: far-off centroids are clipped by the drawing routine.
            draw_cross_mut(
                &mut canvas,
                CENTROID_COLOUR,
                cx.round() as i32,
                cy.round() as i32,
            );
        }
    }
    canvas
}

/// Writes an 8-bit grey PNG.
pub fn save_gray_png(image: &GrayImage, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    image
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| encode_error(path, e))
}

/// Writes an 8-bit RGB PNG (for overlays).
pub fn save_rgb_png(image: &RgbImage, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    image
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| encode_error(path, e))
}

fn encode_error(path: &Path, e: image::ImageError) -> Error {
    match e {
        image::ImageError::IoError(source) => Error::Io {
            path: path.into(),
            source,
        },
        other => Error::Encode {
            path: path.into(),
            detail: other.to_string(),
        },
    }
}
