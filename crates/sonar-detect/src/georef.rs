//! From a waterfall pixel to a ping, an across-track distance and a position on the Earth.
//!
//! Flat-seafloor approximation: ground range `√(r² − h²)` from the ping's altitude, across the
//! heading (port to the left), no towfish layback; positions on a sphere of the mean Earth
//! radius. Good to metres near nadir-to-mid-range on a flat bottom, not a survey-grade solution.

use sonar_io::xtf::PingHeader;

/// Mean Earth radius (IUGG), m.
const EARTH_RADIUS: f64 = 6_371_008.8;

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
        let has_fix = ping.sensor_x != 0.0 && ping.sensor_y != 0.0;
        Some(Georef {
            ping: ping.ping_number,
            across_track_m: signed,
            position: (geographic && has_fix).then(|| offset_position(ping, signed)),
        })
    }
}

/// The point `across` metres to starboard of the ping's position (port negative).
fn offset_position(ping: &PingHeader, across: f64) -> (f64, f64) {
    // Starboard is 90° clockwise from the heading (degrees from north).
    let bearing = (f64::from(ping.heading) + 90.0).to_radians();
    let (north, east) = (across * bearing.cos(), across * bearing.sin());
    let lat = ping.sensor_y + (north / EARTH_RADIUS).to_degrees();
    let lon =
        ping.sensor_x + (east / (EARTH_RADIUS * ping.sensor_y.to_radians().cos())).to_degrees();
    (lat, lon)
}
