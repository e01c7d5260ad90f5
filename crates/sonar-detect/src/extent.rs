//! A detection's size on the seabed, in metres, where the image's pixel size is known (beyond
//! the paper, whose sizes are pixels): XTF waterfalls (the slant range or the ground-range
//! spacing across track, the pings' navigation along it) and forward-looking frames, ARIS
//! and Oculus (the sample spacing along range, the beam spacing across the beams). Still
//! images carry no pixel size.

use edge_morph::Region;

/// How large a detection is on the seabed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// Along the range direction, m: across track for side-scan (ground distance, flat
    /// seafloor), along the beams for forward-looking sonar.
    pub range_m: f64,
    /// Across the range direction, m: along track for side-scan (from the first to the last
    /// ping's fix; unknown when a ping has none, or the region spans one ping), across the
    /// beams at the region's range for forward-looking sonar.
    pub cross_range_m: Option<f64>,
}

impl Extent {
    /// The larger of the two extents that are known, m.
    ///
    /// ```
    /// let e = sonar_detect::Extent { range_m: 1.5, cross_range_m: Some(4.0) };
    /// assert_eq!(e.largest_m(), 4.0);
    /// let e = sonar_detect::Extent { range_m: 1.5, cross_range_m: None };
    /// assert_eq!(e.largest_m(), 1.5);
    /// ```
    pub fn largest_m(&self) -> f64 {
        self.cross_range_m
            .map_or(self.range_m, |c| c.max(self.range_m))
    }

    /// `Some` when both extents that are known are finite and not negative.
    pub(crate) fn checked(self) -> Option<Self> {
        let valid = |m: f64| m.is_finite() && m >= 0.0;
        (valid(self.range_m) && self.cross_range_m.is_none_or(valid)).then_some(self)
    }
}

/// The extent of `region` in a forward-looking frame whose rows are range samples, `first_m`
/// out and `step_m` apart, and whose columns are beams `beam_step_rad` apart: its rows times
/// the sample spacing, and its columns times the beam spacing at the range of its centroid.
pub(crate) fn of_fan_frame(
    region: &Region,
    first_m: f64,
    step_m: f64,
    beam_step_rad: f64,
) -> Option<Extent> {
    let rows = (region.max_y - region.min_y + 1) as f64;
    let columns = (region.max_x - region.min_x + 1) as f64;
    let range = first_m + step_m * region.centroid().1;
    Extent {
        range_m: rows * step_m,
        cross_range_m: Some(columns * beam_step_rad * range),
    }
    .checked()
}
