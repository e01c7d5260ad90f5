//! One image in, regions and landmarks out.

use crate::cells::FanCells;
use crate::contrast::{GreySums, Rejection};
use crate::error::{Error, Result};
use crate::extent::Extent;
use crate::flatten::{FanLayout, flatten_range_bearing};
use crate::fragments::{check_fraction, check_reach, merge_of};
use crate::method::{Method, RuleDecision};
use crate::padding::DataWindow;
use edge_morph::{Algorithm2Output, Algorithm2Params, Region, landmark_centroids};
use image::GrayImage;
use seg_otsu::{ImprovedOtsuParams, Preset};

/// The paper's landmark rule (spec §8): a region left by Algorithm 2 is reported as a landmark
/// when its area is at least four times the area-opening size `x`; beyond the paper, also when
/// its box is at least [`LandmarkRule::min_thickness`] pixels on each side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LandmarkRule {
    /// Regions with at least this many pixels are landmarks.
    pub min_area: u64,
    /// Landmarks' boxes are at least this many pixels wide and high (1, the paper's rule, lets
    /// every region through). Algorithm 2's 3 × 3 dilation leaves every region at least 3 on
    /// each side (2 at the image's edge), so 4 drops the lines one pixel thick (up to two
    /// along the image's edge) and nothing thicker.
    pub min_thickness: usize,
}

impl LandmarkRule {
    /// The paper's landmark size in area openings.
    pub const PAPER_FACTOR: u64 = 4;

    /// The paper's rule for Algorithm 2's area-opening size `x`: `min_area = 4·x`.
    ///
    /// ```
    /// let rule = sonar_detect::LandmarkRule::for_open_area(30);
    /// assert_eq!((rule.min_area, rule.min_thickness), (120, 1));
    /// ```
    pub fn for_open_area(open_area: u64) -> Self {
        Self::in_openings(open_area, Self::PAPER_FACTOR)
    }

    /// Landmarks of at least `factor` openings of `open_area` pixels (saturating), of any
    /// thickness.
    pub fn in_openings(open_area: u64, factor: u64) -> Self {
        Self {
            min_area: open_area.saturating_mul(factor),
            min_thickness: 1,
        }
    }

    /// Whether `region` is a landmark.
    pub fn accepts(&self, region: &Region) -> bool {
        region.area >= self.min_area && region.width().min(region.height()) >= self.min_thickness
    }
}

/// Settings that replace a method's own ([`Detector::with_overrides`]), each `None` to keep
/// it: what the command line's and `xtask evaluate`'s flags set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Algorithm 2's area opening, pixels, or cells on a fan segmented in cells
    /// ([`Detector::with_open_area`]).
    pub open_area: Option<u64>,
    /// Landmarks' size in openings ([`Detector::with_landmark_factor`]).
    pub landmark_factor: Option<u64>,
    /// Landmarks' smallest box side, pixels ([`Detector::with_min_thickness`]).
    pub min_thickness: Option<usize>,
    /// Range–bearing flattening on or off ([`Detector::with_flattening`]).
    pub flatten: Option<bool>,
    /// No-data padding cropped before segmenting, or not ([`Detector::with_padding_cropped`]).
    pub crop_padding: Option<bool>,
    /// Fans segmented in range × bearing cells, or in pixels ([`Detector::with_fan_cells`]).
    pub fan_cells: Option<bool>,
    /// Local-contrast rejection ([`Detector::with_min_contrast`]).
    pub min_contrast: Option<f64>,
    /// Highlight–shadow pairing ([`Detector::with_min_shadow`]).
    pub min_shadow: Option<(crate::ShadowDirection, f64)>,
    /// Landmarks' smallest and largest size on the seabed, m
    /// ([`Detector::with_size_limits_m`]).
    pub size_limits_m: Option<(f64, f64)>,
    /// Fragments of one echo merged at this fraction, or not (`Some(None)`)
    /// ([`Detector::with_fragment_merging`]).
    pub merge_fraction: Option<Option<f64>>,
    /// How far a region reaches when fragments are grouped, pixels
    /// ([`Detector::with_merge_reach`]).
    pub merge_reach: Option<usize>,
}

impl Overrides {
    /// [`Overrides::merge_fraction`] from the two flags that set it: `--no-merge` turns merging
    /// off, `--merge-fraction F` sets it, neither keeps the method's own.
    ///
    /// ```
    /// use sonar_detect::Overrides;
    /// assert_eq!(Overrides::merging(true, None), Some(None));
    /// assert_eq!(Overrides::merging(false, Some(0.4)), Some(Some(0.4)));
    /// assert_eq!(Overrides::merging(false, None), None);
    /// ```
    pub fn merging(no_merge: bool, fraction: Option<f64>) -> Option<Option<f64>> {
        if no_merge {
            Some(None)
        } else {
            fraction.map(Some)
        }
    }
}

/// A configured detector: a [`Method`], the preset's constants, Algorithm 2's area opening and
/// landmark rule, and the steps beyond the paper (flattening, rejection).
///
/// ```
/// use sonar_detect::{Detector, Method, Preset};
/// // A dark seabed with one bright 20×20 object.
/// let image = image::GrayImage::from_fn(64, 64, |x, y| {
///     image::Luma([if (20..40).contains(&x) && (20..40).contains(&y) { 200 } else { 20 }])
/// });
/// let detector = Detector::new(Method::ImprovedOtsu, Preset::HighResSss);
/// let s = detector.segment(&image)?;
/// assert_eq!(s.regions.regions.len(), 1);
/// assert!(s.is_landmark(&s.regions.regions[0]));
/// assert_eq!(s.regions.centroids(), vec![(29.5, 29.5)]);
/// # Ok::<(), sonar_detect::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detector {
    method: Method,
    preset: Preset,
    params: ImprovedOtsuParams,
    /// Algorithm 2's area opening when it is not the improved Otsu's `small_contour_size`.
    open_area: Option<u64>,
    /// Landmarks are regions of at least this many times the area opening.
    landmark_factor: u64,
    /// Landmarks' boxes are at least this many pixels on each side.
    min_thickness: usize,
    /// The optional false-alarm rejection steps.
    rejection: Rejection,
    /// Whether the image is flattened in range and bearing before it is thresholded.
    flatten: bool,
    /// Whether only the window of the image's non-zero pixels is segmented.
    crop_padding: bool,
    /// Whether a Cartesian fan is segmented in range × bearing cells.
    fan_cells: bool,
    /// Landmarks' largest extent on the seabed, m, when it is known: (smallest, largest).
    size_limits_m: Option<(f64, f64)>,
    /// Detections that one echo joins are merged at this fraction ([`crate::merge_fragments`]).
    merge_fraction: Option<f64>,
    /// How far each region reaches into the seabed when they are grouped, pixels.
    merge_reach: usize,
}

impl Detector {
    /// `method` with `preset`'s constants, and the opening, landmark rule, flattening and
    /// rejection of the method's [`Method::recipe`] for the preset: for every method but
    /// [`Method::Recommended`], the paper's (the preset's `x`, landmarks of at least 4·x,
    /// nothing more).
    pub fn new(method: Method, preset: Preset) -> Self {
        let recipe = method.recipe(preset);
        Self {
            method,
            preset,
            params: ImprovedOtsuParams::preset(preset),
            open_area: recipe.open_area,
            landmark_factor: recipe.landmark_factor,
            min_thickness: recipe.min_thickness,
            rejection: Rejection {
                min_contrast: recipe.min_contrast,
                ..Rejection::default()
            },
            flatten: recipe.flatten,
            crop_padding: recipe.crop_padding,
            fan_cells: recipe.fan_cells,
            size_limits_m: None,
            merge_fraction: recipe.merge_fraction,
            merge_reach: recipe.merge_reach,
        }
    }

    /// The same detector with every setting that `overrides` gives replaced, each checked as
    /// its own `with_…` checks it.
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Overrides, Preset};
    /// let paper = Detector::new(Method::MaxEntropy, Preset::Fls);
    /// let d = paper.with_overrides(&Overrides { open_area: Some(60), ..Overrides::default() })?;
    /// assert_eq!((d.open_area(), d.landmark_rule().min_area), (60, 240));
    /// assert!(paper.with_overrides(&Overrides { landmark_factor: Some(0), ..Default::default() }).is_err());
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn with_overrides(mut self, overrides: &Overrides) -> Result<Self> {
        if let Some(x) = overrides.open_area {
            self = self.with_open_area(x)?;
        }
        if let Some(factor) = overrides.landmark_factor {
            self = self.with_landmark_factor(factor)?;
        }
        if let Some(thickness) = overrides.min_thickness {
            self = self.with_min_thickness(thickness)?;
        }
        if let Some(flatten) = overrides.flatten {
            self = self.with_flattening(flatten);
        }
        if let Some(crop) = overrides.crop_padding {
            self = self.with_padding_cropped(crop);
        }
        if let Some(cells) = overrides.fan_cells {
            self = self.with_fan_cells(cells);
        }
        if let Some(min) = overrides.min_contrast {
            self = self.with_min_contrast(min)?;
        }
        if let Some((direction, min)) = overrides.min_shadow {
            self = self.with_min_shadow(direction, min)?;
        }
        if let Some((min, max)) = overrides.size_limits_m {
            self = self.with_size_limits_m(min, max)?;
        }
        if let Some(fraction) = overrides.merge_fraction {
            self = self.with_fragment_merging(fraction)?;
        }
        if let Some(reach) = overrides.merge_reach {
            self = self.with_merge_reach(reach)?;
        }
        Ok(self)
    }

    /// The same detector reporting one landmark per echo: detections that the pixels above
    /// `seabed + fraction · (level − seabed)` join are fragments of one object, and only the
    /// one with the most echo above the seabed is reported ([`crate::merge_fragments`];
    /// `None` turns it off). Beyond the paper; the default method merges at
    /// [`RECOMMENDED_MERGE_FRACTION`](crate::RECOMMENDED_MERGE_FRACTION).
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset};
    /// let d = Detector::new(Method::MaxEntropy, Preset::Fls);
    /// assert_eq!(d.merge_fraction(), None);
    /// assert_eq!(d.with_fragment_merging(Some(0.5))?.merge_fraction(), Some(0.5));
    /// assert!(d.with_fragment_merging(Some(2.0)).is_err());
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn with_fragment_merging(mut self, fraction: Option<f64>) -> Result<Self> {
        self.merge_fraction = fraction.map(check_fraction).transpose()?;
        Ok(self)
    }

    /// The fraction at which fragments of one echo are merged, if they are.
    pub fn merge_fraction(&self) -> Option<f64> {
        self.merge_fraction
    }

    /// The same detector grouping fragments with each region reaching `reach` pixels into the
    /// seabed around it, so that fragments up to `2 · reach` pixels apart join whatever lies
    /// between them ([`crate::merge_fragments`]); the method's own unless set
    /// ([`DEFAULT_MERGE_REACH`](crate::DEFAULT_MERGE_REACH), or the default method's
    /// [`RECOMMENDED_FLS_MERGE_REACH`](crate::RECOMMENDED_FLS_MERGE_REACH) on `fls` and
    /// [`RECOMMENDED_SSS_MERGE_REACH`](crate::RECOMMENDED_SSS_MERGE_REACH) on side-scan), at
    /// most [`MAX_REACH`](crate::MAX_REACH). It matters only when fragments are merged.
    ///
    /// ```
    /// use sonar_detect::{RECOMMENDED_FLS_MERGE_REACH, RECOMMENDED_SSS_MERGE_REACH, Detector, Method, Preset};
    /// let d = Detector::new(Method::Recommended, Preset::Fls);
    /// assert_eq!(d.merge_reach(), RECOMMENDED_FLS_MERGE_REACH);
    /// let sss = Detector::new(Method::Recommended, Preset::LowResSss);
    /// assert_eq!(sss.merge_reach(), RECOMMENDED_SSS_MERGE_REACH);
    /// assert_eq!(d.with_merge_reach(0)?.merge_reach(), 0);
    /// assert!(d.with_merge_reach(100).is_err());
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn with_merge_reach(mut self, reach: usize) -> Result<Self> {
        self.merge_reach = check_reach(reach)?;
        Ok(self)
    }

    /// How far each region reaches when fragments are grouped, pixels.
    pub fn merge_reach(&self) -> usize {
        self.merge_reach
    }

    /// The same detector with range–bearing flattening on or off: the image is thresholded
    /// after [`flatten_range_bearing`], in the layout [`FanLayout::estimate`] finds for a still
    /// image (a recording's own images, ARIS samples × beams and XTF pings × samples, are
    /// flattened by rows and columns), while Algorithm 2's regions
    /// are measured, and any rejection step scores them, on the image itself.
    pub fn with_flattening(mut self, flatten: bool) -> Self {
        self.flatten = flatten;
        self
    }

    /// The same detector segmenting only the [`DataWindow`] of an image, the rectangle of its
    /// non-zero pixels, when there is padding around it (whole rows or columns of 0 at the
    /// edges, as a tiler leaves past the end of a survey line), or the whole image (`false`).
    /// The regions and masks are the whole image's either way. Beyond the paper; the default
    /// method crops on side-scan.
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset};
    /// // A 256 × 256 tile holding 16 rows of seabed, a bright object in them, and padding.
    /// let tile = image::GrayImage::from_fn(256, 256, |x, y| {
    ///     let object = (100..120).contains(&x) && (4..12).contains(&y);
    ///     image::Luma([if y >= 16 { 0 } else if object { 200 } else { 40 + ((x * 7 + y * 13) % 11) as u8 }])
    /// });
    /// let d = Detector::new(Method::Otsu, Preset::LowResSss);
    /// // On the whole tile the padding is the background and all 16 rows are one region.
    /// let whole = d.with_padding_cropped(false).segment(&tile)?;
    /// assert_eq!(whole.regions.regions.len(), 1);
    /// assert!(whole.regions.regions[0].area >= 256 * 16);
    /// // On the data's window the object is found, placed back in the tile's pixels.
    /// let cropped = d.with_padding_cropped(true).segment(&tile)?;
    /// assert_eq!(cropped.regions.regions.len(), 1);
    /// let (x, y) = cropped.regions.centroids()[0];
    /// assert!((x - 109.5).abs() < 1.0 && (y - 7.5).abs() < 1.0, "{x}, {y}");
    /// assert_eq!(cropped.regions.filled.height(), 256);
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    ///
    /// [`DataWindow`]: crate::DataWindow
    pub fn with_padding_cropped(mut self, crop: bool) -> Self {
        self.crop_padding = crop;
        self
    }

    /// Whether only the window of an image's data is segmented
    /// ([`Detector::with_padding_cropped`]).
    pub fn crops_padding(&self) -> bool {
        self.crop_padding
    }

    /// The same detector segmenting a Cartesian fan (an image that [`FanLayout::estimate`]
    /// takes for one) in range × bearing cells (true), the sonar's own layout, or in its
    /// pixels (false; any other image is segmented in its pixels either way). The cells are
    /// one per pixel of range and as many bearings as make them as many as the fan's pixels;
    /// each takes the fan's nearest pixel. Everything up to the merging of fragments runs on
    /// the cells (flattened by rows and columns when [`Detector::flattens`]: a row is one
    /// range), so the area opening counts cells, which are the same size for a speckle grain
    /// at every range, where a fan's pixels are not; then every mask and region is drawn back
    /// onto the fan, each pixel taking its cell's, and the landmark rule is judged in its
    /// pixels. The default method does this on `fls` (docs/DETECTION.md, "Segmenting fans in
    /// range × bearing cells").
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset};
    /// // A 30° fan, its apex below a 320 × 240 image, with one bright object on it.
    /// let fan = image::GrayImage::from_fn(320, 240, |x, y| {
    ///     let (dx, dy) = (x as f64 - 160.0, 400.0 - y as f64);
    ///     let inside = dx.abs() < dy * 0.268 && dx.hypot(dy) < 395.0;
    ///     let object = (150..170).contains(&x) && (100..120).contains(&y);
    ///     image::Luma([if !inside { 0 } else if object { 220 } else { 40 + (x * 7 + y * 13) as u8 % 3 }])
    /// });
    /// let detector = Detector::new(Method::MaxEntropy, Preset::Fls).with_fan_cells(true);
    /// let s = detector.segment(&fan)?;
    /// assert_eq!(s.regions.filled.width(), 320, "drawn back onto the fan");
    /// let (x, y) = s.regions.regions[0].centroid();
    /// assert!((x - 159.5).abs() < 2.0 && (y - 109.5).abs() < 2.0, "({x}, {y})");
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn with_fan_cells(mut self, cells: bool) -> Self {
        self.fan_cells = cells;
        self
    }

    /// Whether a fan is segmented in range × bearing cells ([`Detector::with_fan_cells`]).
    pub fn segments_fans_in_cells(&self) -> bool {
        self.fan_cells
    }

    /// The same detector with landmarks of at least `factor` times the area opening, instead
    /// of the method's own (the paper's 4; 1 makes every region left a landmark).
    pub fn with_landmark_factor(mut self, factor: u64) -> Result<Self> {
        self.landmark_factor = at_least_one(
            "landmark factor",
            factor,
            "must be at least 1 (landmarks are at least as large as the opening)",
        )?;
        Ok(self)
    }

    /// The same detector with landmarks whose boxes are at least `pixels` wide and high,
    /// instead of the method's own (the paper's 1, any region; the default method's
    /// [`DEFAULT_MIN_THICKNESS`](crate::DEFAULT_MIN_THICKNESS)): a line one pixel thick, which
    /// Algorithm 2's dilation widens to 3, is an artifact (a waterfall's nadir line, a ping of
    /// interference, a bright range line), not an object. Beyond the paper.
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset};
    /// // A seabed of 20 with one bright column of pixels: a line, not an object.
    /// let image = image::GrayImage::from_fn(64, 64, |x, _| image::Luma([if x == 30 { 200 } else { 20 }]));
    /// let paper = Detector::new(Method::Otsu, Preset::LowResSss);
    /// let s = paper.segment(&image)?;
    /// assert!(s.is_detection(0));
    /// let s = paper.with_min_thickness(4)?.segment(&image)?;
    /// assert_eq!((s.regions.regions[0].width(), s.is_detection(0)), (3, false));
    /// assert!(paper.with_min_thickness(0).is_err());
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn with_min_thickness(mut self, pixels: usize) -> Result<Self> {
        self.min_thickness = at_least_one(
            "minimum thickness",
            pixels,
            "must be at least 1 pixel (1 lets every region through)",
        )?;
        Ok(self)
    }

    /// The same detector reporting only regions whose largest extent on the seabed
    /// ([`Extent::largest_m`]) lies within `min_m..=max_m` metres, where the pixel size is
    /// known (XTF and ARIS detections; a still image's regions and a region whose extent is
    /// unknown are kept): size in metres as a false-alarm rejection, beyond the paper. Off by
    /// default. `max_m` may be infinite.
    pub fn with_size_limits_m(mut self, min_m: f64, max_m: f64) -> Result<Self> {
        let min = finite("smallest landmark size", min_m)?;
        if min < 0.0 || max_m.is_nan() || max_m < min {
            return Err(Error::InvalidParameter {
                name: "largest landmark size",
                value: max_m,
                why: "must be at least the smallest size, which must be at least 0",
            });
        }
        self.size_limits_m = Some((min, max_m));
        Ok(self)
    }

    /// Whether a region of `extent` passes the size limits ([`Detector::with_size_limits_m`]):
    /// always when there are none or the extent is unknown.
    pub fn fits_size(&self, extent: Option<Extent>) -> bool {
        match (self.size_limits_m, extent) {
            (Some((min, max)), Some(e)) => (min..=max).contains(&e.largest_m()),
            _ => true,
        }
    }

    /// The same detector with the improved Otsu's constants replaced (the CLI's `--limit`,
    /// `--canny-high`, `--gamma`); the area opening follows their `small_contour_size` unless
    /// [`Detector::with_open_area`] sets it. Checked when an image is segmented.
    pub fn with_params(mut self, params: ImprovedOtsuParams) -> Self {
        self.params = params;
        self
    }

    /// The same detector with Algorithm 2's area-opening size set to `open_area` pixels
    /// (components smaller than it are removed, and landmarks have at least the landmark
    /// factor, the paper's 4, times it).
    /// The improved Otsu's small-contour size stays the preset's `x`.
    pub fn with_open_area(mut self, open_area: u64) -> Result<Self> {
        let open_area = at_least_one("area-opening size", open_area, "must be at least 1 pixel")?;
        self.open_area = Some(open_area);
        Ok(self)
    }

    /// The same detector reporting only regions whose [`local_contrast`] (against a ring of
    /// [`RING`] pixels of seabed, in units of its spread) is at least `min_contrast`:
    /// sonar-aware false-alarm rejection beyond the paper. Off for every method but
    /// [`Method::Recommended`], whose recipe sets it per preset.
    ///
    /// [`local_contrast`]: crate::local_contrast
    /// [`RING`]: crate::contrast::RING
    pub fn with_min_contrast(mut self, min_contrast: f64) -> Result<Self> {
        self.rejection.min_contrast = Some(finite("minimum contrast", min_contrast)?);
        Ok(self)
    }

    /// The same detector reporting only regions followed, in `direction` (away from the sonar),
    /// by a strip of [`SHADOW_LENGTH`] pixels at least `min_shadow` spreads darker than the
    /// seabed around them ([`crate::shadow_contrast`]): an object standing on the seabed casts
    /// an acoustic shadow. Off by default.
    ///
    /// [`SHADOW_LENGTH`]: crate::contrast::SHADOW_LENGTH
    pub fn with_min_shadow(
        mut self,
        direction: crate::ShadowDirection,
        min_shadow: f64,
    ) -> Result<Self> {
        let min = finite("minimum shadow contrast", min_shadow)?;
        self.rejection.min_shadow = Some((direction, min));
        Ok(self)
    }

    /// An upper bound on the peak memory of detecting in an 8-bit image, in bytes per pixel
    /// (the image included), for budgeting concurrent inputs. Measured on 8 Mpx speckle and
    /// ship-mosaic images (docs/PERFORMANCE.md, `cargo run -p xtask --release --
    /// bench-memory`): 9.4–10.9 for global methods, the improved Otsu and the default
    /// (rejection included: it needs no label image), 28 for the local ones (their summed-area
    /// tables and level surface). Rounded up here. Flattening needs at most 5 bytes per pixel
    /// beside the image while it runs (a fan's output and each pixel's bin; a polar frame's
    /// output alone) and keeps 1 (its output) while the image is thresholded, all
    /// freed before Algorithm 2's planes exist, so it stays within this. Cropping the padding
    /// ([`Detector::with_padding_cropped`]) copies the data's window while it is segmented:
    /// one byte per pixel more. A fan segmented in cells ([`Detector::with_fan_cells`]; about
    /// one cell per pixel of the fan) peaked at 9.7 bytes per pixel on 8 Mpx and 8.2 on 40 Mpx.
    pub fn peak_bytes_per_pixel(&self) -> u64 {
        let segmenting = if self.method.recipe(self.preset).threshold.is_local() {
            30
        } else {
            12
        };
        segmenting + u64::from(self.crop_padding)
    }

    /// The segmentation method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The preset whose constants are used.
    pub fn preset(&self) -> Preset {
        self.preset
    }

    /// The improved Otsu's constants.
    pub fn params(&self) -> &ImprovedOtsuParams {
        &self.params
    }

    /// Whether the image is flattened before it is thresholded ([`Detector::with_flattening`]).
    pub fn flattens(&self) -> bool {
        self.flatten
    }

    /// Algorithm 2's area-opening size, pixels (the paper's `x` unless overridden).
    pub fn open_area(&self) -> u64 {
        self.open_area.unwrap_or(self.params.small_contour_size)
    }

    /// The landmark rule: regions of at least the landmark factor (the paper's 4) times the
    /// area opening, with boxes at least the minimum thickness on each side.
    pub fn landmark_rule(&self) -> LandmarkRule {
        LandmarkRule {
            min_thickness: self.min_thickness,
            ..LandmarkRule::in_openings(self.open_area(), self.landmark_factor)
        }
    }

    /// Thresholds `image` with the method (flattened first when [`Detector::flattens`], in the
    /// layout [`FanLayout::estimate`] finds), then runs Algorithm 2 on the binary.
    pub fn segment(&self, image: &GrayImage) -> Result<Segmentation> {
        self.segment_laid_out(image, None)
    }

    /// [`Detector::segment`], flattening in `layout` when it is given.
    pub(crate) fn segment_laid_out(
        &self,
        image: &GrayImage,
        layout: Option<FanLayout>,
    ) -> Result<Segmentation> {
        if self.crop_padding
            && let Some(window) = DataWindow::of(image).filter(|w| !w.covers(image))
        {
            let within = {
                let data = window.crop(image);
                self.segment_whole(&data, layout.map(|l| window.layout_within(l)))?
            };
            return Ok(window.place(within, image.dimensions()));
        }
        self.segment_whole(image, layout)
    }

    /// [`Detector::segment_laid_out`] on every pixel of `image`.
    fn segment_whole(&self, image: &GrayImage, layout: Option<FanLayout>) -> Result<Segmentation> {
        // The layout, estimated once, when a step needs it.
        let layout = (self.fan_cells || self.flatten)
            .then(|| layout.unwrap_or_else(|| FanLayout::estimate(image)));
        if self.fan_cells
            && let Some(FanLayout::Fan { apex }) = layout
            && let Some(cells) = FanCells::of(image, apex)
        {
            let in_cells = Self {
                fan_cells: false,
                ..*self
            };
            let within = in_cells.segment_whole(&cells.unwarp(image)?, Some(FanLayout::Polar))?;
            return Ok(cells.place(within, image));
        }
        let flat = layout
            .filter(|_| self.flatten)
            .map(|layout| flatten_range_bearing(image, layout));
        let thresholded_image = flat.as_ref().unwrap_or(image);
        let thresholded = self
            .method
            .threshold(thresholded_image, self.preset, &self.params)?;
        let algorithm2 = Algorithm2Params {
            threads: self.params.threads,
            ..Algorithm2Params::with_min_area(self.open_area())
        };
        let mut segmentation = Segmentation {
            level: thresholded.level,
            rule: thresholded.rule,
            regions: landmark_centroids(thresholded.binary.view(), &algorithm2)?,
            landmark_rule: self.landmark_rule(),
            clutter: Vec::new(),
            contrast: Vec::new(),
            merged_into: Vec::new(),
        };
        let (filled, regions) = (&segmentation.regions.filled, &segmentation.regions.regions);
        // The region sums on each image, labelled at most once for both steps.
        let on_image = GreySums::new(image, filled, regions);
        let on_flat = flat
            .as_ref()
            .map(|flat| GreySums::new(flat, filled, regions));
        let judged = self.rejection.judge(&on_image)?;
        (segmentation.clutter, segmentation.contrast) = (judged.clutter, judged.contrast);
        if let Some(fraction) = self.merge_fraction {
            // The detections so far, grouped on the image that was thresholded, whose scale
            // the level is on.
            let s = &segmentation;
            segmentation.merged_into = merge_of(
                on_flat.as_ref().unwrap_or(&on_image),
                s.level,
                fraction,
                self.merge_reach,
                |k| s.is_detection(k),
            )?;
        }
        Ok(segmentation)
    }
}

/// The segmentation of one image: its level, Algorithm 2's regions, and the landmark rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmentation {
    /// Threshold level used, in [0, 1].
    pub level: f64,
    /// The improved Otsu's decision ([`Method::ImprovedOtsu`] and [`Method::SizeFreeOtsu`]).
    pub rule: Option<RuleDecision>,
    /// Every intermediate of Algorithm 2 and its regions.
    pub regions: Algorithm2Output,
    /// Which regions are landmarks.
    pub landmark_rule: LandmarkRule,
    /// Per region, whether an optional rejection step ([`Detector::with_min_contrast`],
    /// [`Detector::with_min_shadow`]) took it for clutter; empty when none is on.
    pub clutter: Vec<bool>,
    /// Per region, its [`local_contrast`](crate::local_contrast) against the seabed around it
    /// ([`RING`](crate::contrast::RING) pixels), when the local-contrast step is on
    /// ([`Detector::with_min_contrast`]; the default method has it on every preset): a score
    /// to rank detections by. Empty when it is off.
    pub contrast: Vec<f64>,
    /// Per region, the detection it is a fragment of ([`Detector::with_fragment_merging`]):
    /// such a region is not reported, its echo's strongest fragment is. Empty when merging is
    /// off.
    pub merged_into: Vec<Option<usize>>,
}

impl Segmentation {
    /// Whether `region` passes the landmark rule.
    pub fn is_landmark(&self, region: &Region) -> bool {
        self.landmark_rule.accepts(region)
    }

    /// Whether region `k` is reported as a detection: it passes the landmark rule, no
    /// rejection step took it for clutter, and it is not merged into another fragment of its
    /// echo.
    pub fn is_detection(&self, k: usize) -> bool {
        let passes = self
            .regions
            .regions
            .get(k)
            .is_some_and(|r| self.is_landmark(r));
        passes && !self.clutter.get(k).copied().unwrap_or(false) && self.stands_alone(k)
    }

    /// Whether region `k` is a centroid of its own: every region but the fragments merged
    /// into another ([`Segmentation::merged_into`]), which are part of that one's detection.
    /// The counting rule of `xtask evaluate` counts these.
    pub fn stands_alone(&self, k: usize) -> bool {
        self.merged_into.get(k).copied().flatten().is_none()
    }
}

/// `value`, or [`Error::InvalidParameter`] naming `name` and saying `why` when it is 0.
fn at_least_one<T: Copy + Default + PartialEq>(
    name: &'static str,
    value: T,
    why: &'static str,
) -> Result<T> {
    if value == T::default() {
        Err(Error::InvalidParameter {
            name,
            value: 0.0,
            why,
        })
    } else {
        Ok(value)
    }
}

/// `value`, or [`Error::InvalidParameter`] naming `name` when it is not finite.
fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            why: "must be finite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_area_overrides_algorithm2_but_not_the_contour_rule() {
        let d = Detector::new(Method::Otsu, Preset::Fls)
            .with_open_area(7)
            .unwrap();
        assert_eq!((d.open_area(), d.params().small_contour_size), (7, 40));
        assert_eq!(d.landmark_rule().min_area, 28);
        assert!(
            Detector::new(Method::Otsu, Preset::Fls)
                .with_open_area(0)
                .is_err()
        );
    }

    #[test]
    fn fragments_of_one_echo_give_one_detection() {
        // A seabed of 40 and 60 in a checkerboard with a bright object (200) cut in two by a
        // dip (110), and a second object apart: Otsu cuts above the dip, three regions.
        let image = GrayImage::from_fn(120, 60, |x, y| {
            let v = match (x, y) {
                (10..=29, 20..=39) | (38..=57, 20..=39) | (85..=104, 20..=39) => 200,
                (30..=37, 20..=39) => 110,
                _ if (x + y) % 2 == 0 => 40,
                _ => 60,
            };
            image::Luma([v])
        });
        let plain = Detector::new(Method::Otsu, Preset::LowResSss);
        let s = plain.segment(&image).unwrap();
        assert_eq!(s.regions.regions.len(), 3, "level {}", s.level * 255.0);
        assert!((0..3).all(|k| s.is_detection(k)) && s.merged_into.is_empty());
        let merging = plain.with_fragment_merging(Some(0.5)).unwrap();
        let s = merging.segment(&image).unwrap();
        let reported: Vec<usize> = (0..3).filter(|&k| s.is_detection(k)).collect();
        assert_eq!(reported.len(), 2, "{:?}", s.merged_into);
        // Every merged region points at a reported detection, never at itself.
        for (k, into) in s.merged_into.iter().enumerate() {
            if let Some(j) = *into {
                assert!(j != k && s.is_detection(j) && !s.stands_alone(k));
            }
        }
        // The recommended method merges on its own.
        let recommended = Detector::new(Method::Recommended, Preset::LowResSss);
        assert_eq!(
            recommended.merge_fraction(),
            Some(crate::RECOMMENDED_MERGE_FRACTION)
        );
    }

    #[test]
    fn the_contrast_scores_are_what_the_rejection_judged() {
        let image = brightening_frame();
        let paper = Detector::new(Method::Otsu, Preset::Fls)
            .with_open_area(20)
            .unwrap();
        assert!(paper.segment(&image).unwrap().contrast.is_empty());
        // The far seabed, a band across the frame's bright end with less seabed around it
        // than a quarter of its area, scores 0 and is clutter; the object (2.8) is not.
        let s = paper
            .with_min_contrast(2.0)
            .unwrap()
            .segment(&image)
            .unwrap();
        let n = s.regions.regions.len();
        assert!(n > 1 && s.contrast.len() == n, "{n} regions");
        for k in 0..n {
            assert_eq!(
                s.clutter[k],
                s.contrast[k] < 2.0,
                "region {k}: {}",
                s.contrast[k]
            );
        }
        assert!(s.clutter.contains(&true) && s.clutter.contains(&false));
        let (filled, regions) = (&s.regions.filled, &s.regions.regions);
        let measured = crate::local_contrast(&image, filled, regions, crate::contrast::RING);
        assert_eq!(measured.unwrap(), s.contrast);
    }

    #[test]
    fn the_memory_bound_counts_local_surfaces() {
        let global = Detector::new(Method::ImprovedOtsu, Preset::Fls);
        let local = Detector::new(Method::Sauvola, Preset::Fls);
        assert!(local.peak_bytes_per_pixel() > global.peak_bytes_per_pixel());
        let default = Detector::new(Method::default(), Preset::Fls);
        assert_eq!(
            default.peak_bytes_per_pixel(),
            global.peak_bytes_per_pixel()
        );
        // On side-scan it copies the data's window.
        let cropping = Detector::new(Method::default(), Preset::LowResSss);
        assert!(cropping.crops_padding());
        assert_eq!(
            cropping.peak_bytes_per_pixel(),
            global.peak_bytes_per_pixel() + 1
        );
    }

    /// A sonar's own frame (rows are ranges) whose seabed brightens from 20 to 160 with range,
    /// with a hashed speckle, and one object 40 levels above its seabed in the near field,
    /// darker than the far seabed.
    fn brightening_frame() -> GrayImage {
        GrayImage::from_fn(64, 128, |x, y| {
            let speckle = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) >> 7;
            let object = (20..34).contains(&x) && (20..34).contains(&y);
            image::Luma([(20 + y + speckle % 17 + if object { 40 } else { 0 }) as u8])
        })
    }

    #[test]
    fn flattening_keeps_the_object_and_drops_the_far_seabed() {
        let detector = Detector::new(Method::MaxEntropy, Preset::Fls)
            .with_open_area(20)
            .unwrap()
            .with_landmark_factor(1)
            .unwrap();
        let landmarks = |d: &Detector| {
            let s = d.segment(&brightening_frame()).unwrap();
            (0..s.regions.regions.len())
                .filter(|&k| s.is_detection(k))
                .map(|k| s.regions.regions[k])
                .collect::<Vec<_>>()
        };
        let plain = landmarks(&detector);
        assert!(
            plain
                .iter()
                .any(|r| r.area > 1000 && r.max_x - r.min_x == 63),
            "the far seabed is cut out too: {plain:?}"
        );
        let flat = landmarks(&detector.with_flattening(true));
        assert_eq!(flat.len(), 1, "{flat:?}");
        let (cx, cy) = flat[0].centroid();
        assert!(
            (cx - 26.5).abs() < 1.0 && (cy - 26.5).abs() < 1.0,
            "{flat:?}"
        );
    }

    #[test]
    fn the_recipe_sets_the_default_on_fls() {
        let d = Detector::new(Method::Recommended, Preset::Fls);
        assert!(d.flattens() && d.segments_fans_in_cells());
        assert_eq!(d.open_area(), crate::RECOMMENDED_FLS_OPEN_AREA);
        assert_eq!(d.landmark_rule().min_area, d.open_area());
        let paper = Detector::new(Method::ImprovedOtsu, Preset::Fls);
        assert!(!paper.flattens() && !paper.segments_fans_in_cells());
        assert_eq!(paper.landmark_rule().min_area, 4 * 40);
        assert!(paper.with_landmark_factor(0).is_err());
    }

    #[test]
    fn size_limits_keep_unknown_sizes_and_refuse_nonsense() {
        let d = Detector::new(Method::Otsu, Preset::Fls);
        let extent = |range_m, cross_range_m| {
            Some(Extent {
                range_m,
                cross_range_m,
            })
        };
        assert!(d.fits_size(extent(100.0, None)), "no limits");
        let d = d.with_size_limits_m(0.5, 3.0).unwrap();
        assert!(d.fits_size(extent(1.0, Some(2.9))));
        assert!(
            !d.fits_size(extent(1.0, Some(3.1))),
            "the larger extent counts"
        );
        assert!(!d.fits_size(extent(0.4, None)));
        assert!(d.fits_size(None), "a still image's region is kept");
        assert!(d.with_size_limits_m(1.0, f64::INFINITY).is_ok());
        for (min, max) in [(-1.0, 2.0), (3.0, 2.0), (f64::NAN, 2.0), (0.0, f64::NAN)] {
            assert!(d.with_size_limits_m(min, max).is_err(), "{min} {max}");
        }
    }

    #[test]
    fn the_landmark_rule_never_overflows() {
        assert_eq!(LandmarkRule::for_open_area(u64::MAX).min_area, u64::MAX);
    }
}
