//! No-data padding: whole rows and columns of 0 at an image's edges, where a tiler filled a
//! tile past the end of a survey line (three of the ten SDVDs tiles: one holds 12 rows of data
//! and 244 of padding). A global threshold counts the padding as the darkest seabed, and a
//! tile that is mostly padding is thresholded at 0, every pixel of data foreground; the local
//! contrast would count the padding as seabed. The detector segments the data's window
//! instead and places the result back in the whole image ([`Detector::with_padding_cropped`]).
//!
//! [`Detector::with_padding_cropped`]: crate::Detector::with_padding_cropped

use crate::detector::Segmentation;
use crate::flatten::FanLayout;
use edge_morph::Mask;
use image::GrayImage;

/// The smallest rectangle holding every non-zero pixel of an image: where its data lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataWindow {
    /// Leftmost column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl DataWindow {
    /// The window of `image`'s non-zero pixels; `None` when every pixel is 0.
    ///
    /// ```
    /// use sonar_detect::DataWindow;
    /// // 12 rows of data above 244 rows of padding.
    /// let tile = image::GrayImage::from_fn(256, 256, |x, y| image::Luma([if y < 12 { 1 + (x % 7) as u8 } else { 0 }]));
    /// let window = DataWindow::of(&tile).unwrap();
    /// assert_eq!((window.x, window.y, window.width, window.height), (0, 0, 256, 12));
    /// assert!(!window.covers(&tile));
    /// assert_eq!(DataWindow::of(&image::GrayImage::new(8, 8)), None);
    /// ```
    pub fn of(image: &GrayImage) -> Option<Self> {
        let width = image.width() as usize;
        let (mut x0, mut x1) = (usize::MAX, 0);
        let mut rows = None;
        for (y, row) in image.as_raw().chunks_exact(width.max(1)).enumerate() {
            let Some(first) = row.iter().position(|&v| v != 0) else {
                continue;
            };
            let last = row.iter().rposition(|&v| v != 0).unwrap_or(first);
            x0 = x0.min(first);
            x1 = x1.max(last);
            rows = Some(rows.map_or((y, y), |(top, _)| (top, y)));
        }
        let (y0, y1) = rows?;
        // Every coordinate is below the image's u32 sizes.
        let fit = |v: usize| v as u32;
        Some(Self {
            x: fit(x0),
            y: fit(y0),
            width: fit(x1 - x0 + 1),
            height: fit(y1 - y0 + 1),
        })
    }

    /// Whether the window is the whole of `image`: it has no padding.
    pub fn covers(&self, image: &GrayImage) -> bool {
        (self.width, self.height) == image.dimensions()
    }

    /// The window's pixels of `image`, whose window it is ([`DataWindow::of`]), copied a row
    /// at a time (`imageops::crop_imm` copies pixel by pixel: 97 against 35 ms for a 40 Mpx
    /// window).
    pub(crate) fn crop(&self, image: &GrayImage) -> GrayImage {
        let (x, w) = (self.x as usize, self.width as usize);
        let mut pixels = Vec::with_capacity(w * self.height as usize);
        for row in image
            .as_raw()
            .chunks_exact((image.width() as usize).max(1))
            .skip(self.y as usize)
            .take(self.height as usize)
        {
            pixels.extend_from_slice(&row[x..x + w]);
        }
        GrayImage::from_raw(self.width, self.height, pixels)
            .expect("a window of the image has its rows")
    }

    /// `layout`, in the window's pixels instead of the image's.
    pub(crate) fn layout_within(&self, layout: FanLayout) -> FanLayout {
        match layout {
            FanLayout::Polar => FanLayout::Polar,
            FanLayout::Fan {
                apex: (row, column),
            } => FanLayout::Fan {
                apex: (row - f64::from(self.y), column - f64::from(self.x)),
            },
        }
    }

    /// `within`, a segmentation of the window, as one of the whole `width` × `height` image
    /// whose window this is: its masks padded with background, its regions moved by the
    /// window's offset ([`Region::translate`](edge_morph::Region::translate), which keeps their
    /// order, so the per-region steps' results keep theirs).
    pub(crate) fn place(
        &self,
        mut within: Segmentation,
        (width, height): (u32, u32),
    ) -> Segmentation {
        let out = &mut within.regions;
        for mask in [
            &mut out.opened,
            &mut out.bridged,
            &mut out.dilated,
            &mut out.filled,
        ] {
            *mask = self.place_mask(mask, width as usize, height as usize);
        }
        for region in &mut out.regions {
            region.translate(self.x as usize, self.y as usize);
        }
        within
    }

    /// `mask`, the window's, as the whole `width` × `height` image's.
    fn place_mask(&self, mask: &Mask, width: usize, height: usize) -> Mask {
        let (x, y, w) = (self.x as usize, self.y as usize, mask.width());
        let mut bytes = vec![0; width * height];
        for (r, row) in mask.as_bytes().chunks_exact(w.max(1)).enumerate() {
            let start = (y + r) * width + x;
            bytes[start..start + w].copy_from_slice(row);
        }
        Mask::from_bytes(width, height, bytes).expect("width × height bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Detector, Method, Preset};
    use image::Luma;
    use proptest::prelude::*;

    /// `data` (no zero pixel) inside a `width` × `height` image of 0 at `(x, y)`.
    fn padded(data: &GrayImage, (x, y): (u32, u32), (width, height): (u32, u32)) -> GrayImage {
        let mut image = GrayImage::new(width, height);
        image::imageops::replace(&mut image, data, i64::from(x), i64::from(y));
        image
    }

    #[test]
    fn the_window_is_the_box_of_the_non_zero_pixels() {
        let mut image = GrayImage::new(9, 7);
        image.put_pixel(2, 5, Luma([3]));
        image.put_pixel(6, 1, Luma([1]));
        let window = DataWindow::of(&image).unwrap();
        assert_eq!(
            (window.x, window.y, window.width, window.height),
            (2, 1, 5, 5)
        );
        assert!(DataWindow::of(&GrayImage::new(0, 0)).is_none());
        let full = GrayImage::from_pixel(3, 2, Luma([9]));
        assert!(DataWindow::of(&full).unwrap().covers(&full));
    }

    #[test]
    fn a_fan_apex_moves_with_the_window() {
        let mut image = GrayImage::new(20, 20);
        image.put_pixel(4, 3, Luma([1]));
        image.put_pixel(10, 12, Luma([1]));
        let window = DataWindow::of(&image).unwrap();
        let apex = FanLayout::Fan { apex: (30.0, 7.5) };
        assert_eq!(
            window.layout_within(apex),
            FanLayout::Fan { apex: (27.0, 3.5) }
        );
        assert_eq!(window.layout_within(FanLayout::Polar), FanLayout::Polar);
    }

    #[test]
    fn a_sliver_of_data_is_segmented_without_a_panic() {
        // One pixel, one row and one column of data in padding: every method segments them,
        // and every region lies on the data, where the window's offset puts it back.
        let slivers: [&dyn Fn(u32, u32) -> bool; 3] =
            [&|x, y| (x, y) == (7, 5), &|_, y| y == 3, &|x, _| x == 0];
        for data in slivers {
            let image = GrayImage::from_fn(16, 12, |x, y| Luma([if data(x, y) { 90 } else { 0 }]));
            for method in Method::ALL {
                for preset in [Preset::LowResSss, Preset::HighResSss, Preset::Fls] {
                    let d = Detector::new(method, preset).with_padding_cropped(true);
                    let s = d.segment(&image).unwrap();
                    let found = &s.regions;
                    assert_eq!(found.filled.width(), 16, "{method} {preset}");
                    assert!(
                        found
                            .regions
                            .iter()
                            .all(|r| data(r.min_x as u32, r.min_y as u32)
                                && data(r.max_x as u32, r.max_y as u32)),
                        "{method} {preset}"
                    );
                }
            }
        }
    }

    proptest! {
        /// Padding changes nothing but where the regions lie: the default on a padded image
        /// finds the regions, clutter and merges it finds on the data alone, moved by the
        /// padding, with its masks the padded image's size.
        #[test]
        fn padding_only_moves_the_segmentation(
            pixels in prop::collection::vec(1u8..=255, 24 * 20),
            blobs in prop::collection::vec((0u32..20, 0u32..16, 200u8..=255), 0..5),
            (x, y, right, below) in (0u32..9, 0u32..9, 0u32..9, 0u32..9),
        ) {
            let mut data = GrayImage::from_raw(24, 20, pixels).unwrap();
            for (bx, by, level) in blobs {
                for (px, py) in (bx..bx + 5).flat_map(|px| (by..by + 4).map(move |py| (px, py))) {
                    data.put_pixel(px, py, Luma([level]));
                }
            }
            let image = padded(&data, (x, y), (24 + x + right, 20 + y + below));
            let detector = Detector::new(Method::Recommended, Preset::LowResSss).with_open_area(2).unwrap();
            let alone = detector.segment(&data).unwrap();
            let there = detector.segment(&image).unwrap();
            prop_assert_eq!(there.level, alone.level);
            prop_assert_eq!(&there.clutter, &alone.clutter);
            prop_assert_eq!(&there.contrast, &alone.contrast);
            prop_assert_eq!(&there.merged_into, &alone.merged_into);
            let moved: Vec<(f64, f64)> = alone
                .regions
                .centroids()
                .iter()
                .map(|&(cx, cy)| (cx + f64::from(x), cy + f64::from(y)))
                .collect();
            let found = there.regions.centroids();
            prop_assert_eq!(found.len(), moved.len());
            for (a, b) in found.iter().zip(&moved) {
                prop_assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9, "{:?} vs {:?}", a, b);
            }
            prop_assert_eq!(there.regions.filled.count(), alone.regions.filled.count());
            prop_assert_eq!(
                (there.regions.filled.width(), there.regions.filled.height()),
                (image.width() as usize, image.height() as usize)
            );
            prop_assert_eq!(there.regions.filled.get(x as usize, y as usize), alone.regions.filled.get(0, 0));
        }
    }
}
