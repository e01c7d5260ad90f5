//! From a waterfall pixel to a ping, an across-track distance and a position on the Earth.
//!
//! Flat-seafloor approximation: ground range `√(r² − h²)` from the ping's altitude, across the
//! heading (port to the left), after the towfish layback astern of the recorded position;
//! positions on a sphere of the mean Earth radius. Good to metres near nadir-to-mid-range on a flat bottom, not a survey-grade solution.

use crate::extent::Extent;
use edge_morph::Region;
use sonar_io::xtf::PingHeader;

/// Mean Earth radius (IUGG), m.
pub(crate) const EARTH_RADIUS: f64 = 6_371_008.8;

/// Where a detection lies, from its ping's navigation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Georef {
    /// Ping number of the centroid's row.
    pub ping: u32,
    /// Across-track ground distance from nadir, m; port negative.
    pub across_track_m: f64,
    /// `(latitude, longitude)` in degrees, when the file's navigation is geographic and the
    /// ping has a fix.
    pub position: Option<(f64, f64)>,
}

/// How a waterfall's columns map to across-track distance.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Slant-range columns in stored order (port: far range first, nadir last), with the slant
    /// range of every row, m.
    Slant {
        /// Whether the channel is port.
        port: bool,
        /// Slant range of each row, m.
        ranges: Vec<f32>,
    },
    /// Ground-range columns, nadir at column 0, with the metres per column of every row.
    Ground {
        /// Whether the channel is port.
        port: bool,
        /// Metres per column of each row.
        spacing: Vec<f32>,
    },
}

impl Geometry {
    fn is_port(&self) -> bool {
        match self {
            Geometry::Slant { port, .. } | Geometry::Ground { port, .. } => *port,
        }
    }

    /// Georeferences the waterfall pixel `(x, y)` of an image `width` columns wide: ping `y`
    /// (rounded, clamped to the pings), distance from nadir along the row, and a position when
    /// `geographic`. `None` when there are no pings.
    pub fn locate(
        &self,
        (x, y): (f64, f64),
        width: u32,
        pings: &[PingHeader],
        geographic: bool,
    ) -> Option<Georef> {
        let row = (y.round().max(0.0) as usize).min(pings.len().checked_sub(1)?);
        let ping = &pings[row];
        let across = match self {
            Geometry::Slant { port, ranges } => {
                let n = f64::from(width);
                let from_nadir = if *port { n - 1.0 - x } else { x };
                let r = from_nadir * f64::from(*ranges.get(row)?) / n;
                let h = f64::from(ping.altitude);
                (r * r - h * h).max(0.0).sqrt()
            }
            Geometry::Ground { spacing, .. } => x * f64::from(*spacing.get(row)?),
        };
        let signed = if self.is_port() { -across } else { across };
        Some(Georef {
            ping: ping.ping_number,
            across_track_m: signed,
            position: (geographic && has_fix(ping)).then(|| offset_position(ping, signed)),
        })
    }

    /// The extent of `region` in a waterfall `width` columns wide whose rows are `pings`:
    /// across track, the ground distance between its box's outer column edges on its
    /// centroid's ping; along track, the distance between its first and last pings' fixes
    /// (`track_distance`), stretched by rows / (rows − 1) from ping centres to the box's
    /// edges. `None` when there are no pings.
    pub fn extent(
        &self,
        region: &Region,
        width: u32,
        pings: &[PingHeader],
        geographic: bool,
    ) -> Option<Extent> {
        let (_, y) = region.centroid();
        let across = |x: f64| {
            self.locate((x, y), width, pings, false)
                .map(|g| g.across_track_m)
        };
        let range_m =
            (across(region.max_x as f64 + 0.5)? - across(region.min_x as f64 - 0.5)?).abs();
        let rows = region.max_y - region.min_y + 1;
        let cross_range_m = match (pings.get(region.min_y), pings.get(region.max_y)) {
            (Some(first), Some(last)) if rows > 1 => {
                track_distance(first, last, geographic).map(|d| d * rows as f64 / (rows - 1) as f64)
            }
            _ => None,
        };
        Extent {
            range_m,
            cross_range_m,
        }
        .checked()
    }
}

/// Whether a ping has a navigation fix: both coordinates finite and not 0 (recorders write
/// zeros before the first fix).
pub(crate) fn has_fix(ping: &PingHeader) -> bool {
    ping.sensor_x != 0.0
        && ping.sensor_y != 0.0
        && ping.sensor_x.is_finite()
        && ping.sensor_y.is_finite()
}

/// The distance between two pings' fixes, m, `None` when either has none ([`has_fix`]):
/// in `geographic` navigation (longitude, latitude in degrees) on a plane tangent at the
/// first (metres apart, the plane's error is far below the fixes' own), else the plane distance
/// in the navigation's metres.
pub(crate) fn track_distance(a: &PingHeader, b: &PingHeader, geographic: bool) -> Option<f64> {
    if !(has_fix(a) && has_fix(b)) {
        return None;
    }
    Some(if geographic {
        let north = (b.sensor_y - a.sensor_y).to_radians() * EARTH_RADIUS;
        let east =
            (b.sensor_x - a.sensor_x).to_radians() * EARTH_RADIUS * a.sensor_y.to_radians().cos();
        north.hypot(east)
    } else {
        (b.sensor_x - a.sensor_x).hypot(b.sensor_y - a.sensor_y)
    })
}

/// The point `across` metres to starboard of the ping's position (port negative), after moving
/// that position astern by the ping's layback (XTF `Layback`, metres from the recorded position
/// back to the towfish; 0, negative or non-finite: none).
pub(crate) fn offset_position(ping: &PingHeader, across: f64) -> (f64, f64) {
    // Starboard is 90° clockwise from the heading (degrees from north).
    let heading = f64::from(ping.heading).to_radians();
    let bearing = heading + std::f64::consts::FRAC_PI_2;
    let layback = f64::from(ping.layback);
    let astern = if layback.is_finite() && layback > 0.0 {
        layback
    } else {
        0.0
    };
    let north = across * bearing.cos() - astern * heading.cos();
    let east = across * bearing.sin() - astern * heading.sin();
    let lat = ping.sensor_y + (north / EARTH_RADIUS).to_degrees();
    let lon =
        ping.sensor_x + (east / (EARTH_RADIUS * ping.sensor_y.to_radians().cos())).to_degrees();
    (lat, lon)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ping(heading: f32, layback: f32) -> PingHeader {
        PingHeader {
            time: Default::default(),
            ping_number: 7,
            sound_velocity: 1500.0,
            sensor_x: -68.8,
            sensor_y: 48.4,
            sensor_speed: 2.0,
            sensor_depth: 0.0,
            altitude: 3.0,
            pitch: 0.0,
            roll: 0.0,
            heading,
            layback,
        }
    }

    /// Metres north and east of the ping's recorded position.
    fn offset(p: &PingHeader, across: f64) -> (f64, f64) {
        let (lat, lon) = offset_position(p, across);
        let north = (lat - p.sensor_y).to_radians() * EARTH_RADIUS;
        let east = (lon - p.sensor_x).to_radians() * EARTH_RADIUS * p.sensor_y.to_radians().cos();
        (north, east)
    }

    #[test]
    fn starboard_is_right_of_the_heading_and_the_layback_astern() {
        // Heading north: starboard is east; a 10 m layback puts the fish 10 m south.
        let (n, e) = offset(&ping(0.0, 0.0), 4.0);
        assert!(n.abs() < 1e-6 && (e - 4.0).abs() < 1e-6, "{n} {e}");
        let (n, e) = offset(&ping(0.0, 10.0), 4.0);
        assert!((n + 10.0).abs() < 1e-6 && (e - 4.0).abs() < 1e-6, "{n} {e}");
        // Heading east: starboard is south, astern is west.
        let (n, e) = offset(&ping(90.0, 10.0), 4.0);
        assert!((n + 4.0).abs() < 1e-6 && (e + 10.0).abs() < 1e-6, "{n} {e}");
        // A corrupt layback is ignored.
        assert_eq!(
            offset(&ping(0.0, f32::NAN), 4.0),
            offset(&ping(0.0, 0.0), 4.0)
        );
    }

    /// A region of `columns` × `rows` with its box at (`x`, `y`).
    fn region(x: usize, y: usize, columns: usize, rows: usize) -> Region {
        let area = (columns * rows) as u64;
        Region {
            area,
            sum_x: area * x as u64 + rows as u64 * (columns * (columns - 1) / 2) as u64,
            sum_y: area * y as u64 + columns as u64 * (rows * (rows - 1) / 2) as u64,
            min_x: x,
            min_y: y,
            max_x: x + columns - 1,
            max_y: y + rows - 1,
            first_pixel_column_major: (x, y),
        }
    }

    #[test]
    fn extents_come_from_the_columns_and_the_fixes() {
        // Pings 0.1 m apart due north.
        let step = (0.1 / EARTH_RADIUS).to_degrees();
        let pings: Vec<PingHeader> = (0..10)
            .map(|k| PingHeader {
                sensor_y: 48.4 + k as f64 * step,
                ..ping(0.0, 0.0)
            })
            .collect();
        // Ground range: 0.05 m a column; 20 columns and 5 pings.
        let ground = Geometry::Ground {
            port: false,
            spacing: vec![0.05; 10],
        };
        let e = ground
            .extent(&region(10, 2, 20, 5), 100, &pings, true)
            .unwrap();
        assert!((e.range_m - 1.0).abs() < 1e-6, "{e:?}");
        // Four steps between the first and last ping centres, five pings of box.
        assert!((e.cross_range_m.unwrap() - 0.5).abs() < 1e-6, "{e:?}");
        // Slant range at 3 m altitude, 10 m over 100 columns: columns 40–59 span the ground
        // from √(3.95² − 9) to √(5.95² − 9).
        let slant = Geometry::Slant {
            port: false,
            ranges: vec![10.0; 10],
        };
        let e = slant
            .extent(&region(40, 0, 20, 1), 100, &pings, true)
            .unwrap();
        let expected = (5.95f64.powi(2) - 9.0).sqrt() - (3.95f64.powi(2) - 9.0).sqrt();
        assert!((e.range_m - expected).abs() < 1e-9, "{e:?}");
        assert_eq!(e.cross_range_m, None, "one ping has no length");
        // Projected navigation in metres; a ping without a fix leaves the length unknown.
        let mut projected = pings.clone();
        for (k, p) in projected.iter_mut().enumerate() {
            (p.sensor_x, p.sensor_y) = (5000.0, 1000.0 + 0.2 * k as f64);
        }
        let e = ground
            .extent(&region(0, 0, 1, 3), 100, &projected, false)
            .unwrap();
        assert!((e.cross_range_m.unwrap() - 0.6).abs() < 1e-9, "{e:?}");
        projected[0].sensor_x = 0.0;
        projected[0].sensor_y = 0.0;
        let e = ground
            .extent(&region(0, 0, 1, 3), 100, &projected, false)
            .unwrap();
        assert_eq!(e.cross_range_m, None);
        assert!(ground.extent(&region(0, 0, 1, 1), 100, &[], true).is_none());
    }

    #[test]
    fn slant_range_becomes_ground_range_from_nadir() {
        let pings = [ping(0.0, 0.0)];
        // Starboard, 100 columns over 10 m: column 50 is 5 m slant, 4 m ground at 3 m altitude.
        let geometry = Geometry::Slant {
            port: false,
            ranges: vec![10.0],
        };
        let g = geometry.locate((50.0, 0.0), 100, &pings, true).unwrap();
        assert!((g.across_track_m - 4.0).abs() < 1e-9 && g.ping == 7);
        // Port counts from the last column and is negative.
        let port = Geometry::Slant {
            port: true,
            ranges: vec![10.0],
        };
        let g = port.locate((49.0, 0.0), 100, &pings, false).unwrap();
        assert!((g.across_track_m + 4.0).abs() < 1e-9 && g.position.is_none());
        assert!(geometry.locate((1.0, 0.0), 100, &[], true).is_none());
    }
}
