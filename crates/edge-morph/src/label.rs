//! Connected-component labelling and region properties (`bwlabel`, `regionprops`).

use crate::components::{Components, Connectivity};
use crate::mask::MaskView;

/// Properties of one connected region, in 0-based pixel coordinates (`x` = column, `y` = row).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Number of pixels (`regionprops` Area).
    pub area: u64,
    /// Sum of the pixels' columns (exact, for centroids without rounding drift).
    pub sum_x: u64,
    /// Sum of the pixels' rows.
    pub sum_y: u64,
    /// Leftmost column.
    pub min_x: usize,
    /// Top row.
    pub min_y: usize,
    /// Rightmost column.
    pub max_x: usize,
    /// Bottom row.
    pub max_y: usize,
    /// The first pixel in a column-major scan, `(x, y)`: MATLAB's region order.
    pub first_pixel_column_major: (usize, usize),
}

impl Region {
    /// Centroid `(mean x, mean y)`, 0-based: each exact integer sum divided once by the area.
    pub fn centroid(&self) -> (f64, f64) {
        let a = self.area as f64;
        (self.sum_x as f64 / a, self.sum_y as f64 / a)
    }

    /// MATLAB's 1-based `Centroid` as `mean(PixelList)`: the 1-based integer sums divided
    /// once (adding 1 after dividing could differ in the last bit).
    pub fn matlab_centroid(&self) -> (f64, f64) {
        let a = self.area as f64;
        (
            (self.sum_x + self.area) as f64 / a,
            (self.sum_y + self.area) as f64 / a,
        )
    }

    /// The same region `dx` columns right and `dy` rows down: a region found in a part of an
    /// image (a window, a band of rows), in the whole image's pixels. Its sums, box and first
    /// pixel move; raster and column-major order between regions moved alike are kept.
    ///
    /// ```
    /// use edge_morph::{Connectivity, Mask, regions};
    /// let mask = Mask::from_fn(4, 3, |x, y| x >= 1 && y == 1);
    /// let mut r = regions(mask.view(), Connectivity::Eight)[0];
    /// r.translate(10, 5);
    /// assert_eq!(r.centroid(), (12.0, 6.0));
    /// assert_eq!((r.min_x, r.max_x, r.min_y, r.first_pixel_column_major), (11, 13, 6, (11, 6)));
    /// ```
    pub fn translate(&mut self, dx: usize, dy: usize) {
        self.sum_x += self.area * dx as u64;
        self.sum_y += self.area * dy as u64;
        self.min_x += dx;
        self.max_x += dx;
        self.min_y += dy;
        self.max_y += dy;
        let (x, y) = self.first_pixel_column_major;
        self.first_pixel_column_major = (x + dx, y + dy);
    }

    /// Bounding box width in pixels.
    pub fn width(&self) -> usize {
        self.max_x - self.min_x + 1
    }

    /// Bounding box height in pixels.
    pub fn height(&self) -> usize {
        self.max_y - self.min_y + 1
    }

    /// MATLAB's `BoundingBox` `[x, y, w, h]`: 1-based with half-pixel corners, i.e. the
    /// 0-based `min_x + 0.5`, `min_y + 0.5`.
    pub fn matlab_bounding_box(&self) -> [f64; 4] {
        [
            self.min_x as f64 + 0.5,
            self.min_y as f64 + 0.5,
            self.width() as f64,
            self.height() as f64,
        ]
    }

    /// A region of no pixel yet, to grow with [`Region::add_run`] (its centroid is NaN and its
    /// box inverted until then).
    ///
    /// ```
    /// let mut r = edge_morph::Region::empty();
    /// r.add_run(2, 5, 1);
    /// r.add_run(3, 4, 2);
    /// assert_eq!((r.area, r.centroid(), r.width(), r.height()), (4, (3.0, 1.25), 3, 2));
    /// assert_eq!(r.first_pixel_column_major, (2, 1));
    /// ```
    pub fn empty() -> Self {
        Region {
            area: 0,
            sum_x: 0,
            sum_y: 0,
            min_x: usize::MAX,
            min_y: usize::MAX,
            max_x: 0,
            max_y: 0,
            first_pixel_column_major: (usize::MAX, usize::MAX),
        }
    }

    /// The region grown by the pixels `x0..x1` (not empty) of row `y`.
    pub fn add_run(&mut self, x0: usize, x1: usize, y: usize) {
        let len = (x1 - x0) as u64;
        self.area += len;
        // Σ x for x in [x0, x1) = (x0 + x1 − 1) · len / 2, exact in integers.
        self.sum_x += (x0 as u64 + x1 as u64 - 1) * len / 2;
        self.sum_y += y as u64 * len;
        self.min_x = self.min_x.min(x0);
        self.max_x = self.max_x.max(x1 - 1);
        self.min_y = self.min_y.min(y);
        self.max_y = self.max_y.max(y);
        self.first_pixel_column_major = self.first_pixel_column_major.min((x0, y));
    }
}

/// A label image (0 = background, regions numbered 1.. in raster order of their first pixel)
/// and the regions' properties (`regions[k]` is label `k + 1`).
#[derive(Clone, Debug, PartialEq)]
pub struct Labels {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major labels.
    pub labels: Vec<u32>,
    /// One entry per label.
    pub regions: Vec<Region>,
}

/// Labels the foreground of `mask` (`bwlabel`) and measures every region in the same pass.
///
/// Regions are numbered in raster (row-major) order of their first pixel; MATLAB numbers them
/// in column-major order, which [`Region::first_pixel_column_major`] recovers.
/// O(pixels) time; one `u32` per pixel plus O(runs) memory.
///
/// ```
/// use edge_morph::{Connectivity, Mask, label};
/// let mask = Mask::from_fn(4, 3, |x, y| (x == 0 && y == 0) || (x == 1 && y == 1) || x == 3);
/// assert_eq!(label(mask.view(), Connectivity::Eight).regions.len(), 2);
/// assert_eq!(label(mask.view(), Connectivity::Four).regions.len(), 3);
/// ```
pub fn label(mask: MaskView<'_>, connectivity: Connectivity) -> Labels {
    let components = Components::of(mask, true, connectivity);
    let mut labels = vec![0u32; mask.width() * mask.height()];
    for (run, c) in components.iter() {
        let start = run.y as usize * mask.width();
        labels[start + run.x0 as usize..start + run.x1 as usize].fill(c as u32 + 1);
    }
    Labels {
        width: mask.width(),
        height: mask.height(),
        labels,
        regions: region_stats(&components),
    }
}

/// Region properties of the foreground (`regionprops` Area, Centroid, BoundingBox), in raster
/// order of first pixel, without building a label image.
///
/// ```
/// use edge_morph::{Connectivity, Mask, regions};
/// let mask = Mask::from_fn(5, 5, |x, y| (1..4).contains(&x) && (1..3).contains(&y));
/// let r = regions(mask.view(), Connectivity::Eight);
/// assert_eq!(r[0].area, 6);
/// assert_eq!(r[0].centroid(), (2.0, 1.5));
/// assert_eq!(r[0].matlab_bounding_box(), [1.5, 1.5, 3.0, 2.0]);
/// ```
pub fn regions(mask: MaskView<'_>, connectivity: Connectivity) -> Vec<Region> {
    regions_in(mask, connectivity, 1)
}

/// [`regions`] labelling in `bands` row bands ([`Components::in_bands`]).
pub(crate) fn regions_in(
    mask: MaskView<'_>,
    connectivity: Connectivity,
    bands: usize,
) -> Vec<Region> {
    region_stats(&Components::in_bands(mask, true, connectivity, bands))
}

/// The sum of `values` (row-major, one per pixel) over each region of the foreground, in the
/// order of [`regions`], without a label image: O(runs) memory.
///
/// ```
/// use edge_morph::{Connectivity, Mask, region_sums};
/// let mask = Mask::from_fn(4, 2, |x, _| x != 2);
/// let values: Vec<u8> = (0..8).collect();
/// // Region 1: columns 0–1 (0 + 1 + 4 + 5); region 2: column 3 (3 + 7).
/// assert_eq!(region_sums(mask.view(), Connectivity::Eight, &values)?, vec![10, 10]);
/// # Ok::<(), edge_morph::Error>(())
/// ```
pub fn region_sums(
    mask: MaskView<'_>,
    connectivity: Connectivity,
    values: &[u8],
) -> crate::Result<Vec<u64>> {
    crate::mask::check_len(mask.width(), mask.height(), values.len())?;
    let components = Components::of(mask, true, connectivity);
    let mut sums = vec![0u64; components.count];
    let w = mask.width();
    for (run, c) in components.iter() {
        let start = run.y as usize * w;
        sums[c] += values[start + run.x0 as usize..start + run.x1 as usize]
            .iter()
            .map(|&v| u64::from(v))
            .sum::<u64>();
    }
    Ok(sums)
}

fn region_stats(components: &Components) -> Vec<Region> {
    let mut regions = vec![Region::empty(); components.count];
    for (run, c) in components.iter() {
        regions[c].add_run(run.x0 as usize, run.x1 as usize, run.y as usize);
    }
    regions
}

/// The region's box and centroid, for `sonar_io::draw_overlay`: the boundary where
/// `edge-morph`'s `usize` pixel coordinates meet the `image` crate's `u32` (a region always lies
/// in an image, whose sides fit `u32`).
impl From<&Region> for sonar_io::Annotation {
    fn from(r: &Region) -> Self {
        let side = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        sonar_io::Annotation {
            left: side(r.min_x),
            top: side(r.min_y),
            width: side(r.width()),
            height: side(r.height()),
            centroid: r.centroid(),
        }
    }
}
