//! A north-up picture of a side-scan line on the Earth: every ground-range sample placed at its
//! position, with a world file so that GIS tools put the picture where the survey was.

use crate::error::{Error, Result};
use crate::georef::{EARTH_RADIUS, has_fix, offset_position, track_distance};
use image::GrayImage;
use sonar_io::Gray8Mapping;
use sonar_io::xtf::{ChannelKind, Waterfalls};

/// The largest mosaic, in pixels (a quarter gigapixel): a finer resolution is an error.
const MAX_PIXELS: u64 = 1 << 28;

/// A mosaic and where it lies: a grid of `degrees_per_pixel` in longitude and latitude whose
/// top-left pixel centre is at `top_left`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mosaic {
    /// North up, east right; 0 where no sample fell.
    pub image: GrayImage,
    /// `(longitude, latitude)` of the top-left pixel's centre, degrees (WGS 84).
    pub top_left: (f64, f64),
    /// `(longitude, latitude)` degrees per pixel (latitude decreasing downward).
    pub degrees_per_pixel: (f64, f64),
    /// The ground size of a pixel, metres.
    pub resolution_m: f64,
}

impl Mosaic {
    /// The six lines of an ESRI world file (`.pgw`, `.jgw`, `.tfw`): the pixel size in x, two
    /// rotations (0), the negative pixel size in y, and the top-left pixel centre.
    pub fn world_file(&self) -> String {
        let (lon, lat) = self.top_left;
        let (dx, dy) = self.degrees_per_pixel;
        format!("{dx:.12}\n0\n0\n{:.12}\n{lon:.12}\n{lat:.12}\n", -dy)
    }

    /// The pixel `(column, row)` of a position, if it lies on the mosaic.
    pub fn pixel_of(&self, latitude: f64, longitude: f64) -> Option<(u32, u32)> {
        let (lon0, lat0) = self.top_left;
        let (dx, dy) = self.degrees_per_pixel;
        let column = ((longitude - lon0) / dx).round();
        let row = ((lat0 - latitude) / dy).round();
        let inside = |v: f64, n: u32| v >= 0.0 && v < f64::from(n);
        (inside(column, self.image.width()) && inside(row, self.image.height()))
            .then_some((column as u32, row as u32))
    }
}

/// Places both side-scan channels of `waterfalls`, resampled to flat-seafloor ground range,
/// on a north-up grid of `resolution_m` metres (`None`: the coarser of the median across-track
/// spacing and the median distance between consecutive pings, so that pings leave no gaps).
/// Each pixel keeps the brightest sample that falls in it; thin gaps between pings are filled
/// from their neighbours. Pings without a position (no fix,
/// or navigation in projected metres) are left out; a line with none is an error.
pub fn mosaic(waterfalls: &Waterfalls, resolution_m: Option<f64>) -> Result<Mosaic> {
    let no_position = || Error::InvalidParameter {
        name: "navigation",
        value: 0.0,
        why: "no ping has a latitude and longitude to place the mosaic with",
    };
    if !waterfalls.header.geographic_navigation() {
        return Err(no_position());
    }
    let altitudes: Vec<f32> = waterfalls.pings.iter().map(|p| p.altitude).collect();
    let mut sides = Vec::new();
    for channel in &waterfalls.channels {
        let sign = match channel.kind {
            ChannelKind::Port => -1.0,
            ChannelKind::Starboard => 1.0,
            _ => continue,
        };
        if channel.image.samples().is_empty() {
            continue;
        }
        let ground = channel.to_ground_range(&altitudes)?;
        let grey = ground.image.to_gray8(&Gray8Mapping::default())?;
        sides.push((sign, ground, grey));
    }
    let fixed: Vec<usize> = (0..waterfalls.pings.len())
        .filter(|&y| has_fix(&waterfalls.pings[y]))
        .collect();
    if fixed.is_empty() || sides.is_empty() {
        return Err(no_position());
    }
    let resolution = match resolution_m {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => {
            return Err(Error::InvalidParameter {
                name: "mosaic resolution (m)",
                value: r,
                why: "must be finite and > 0",
            });
        }
        None => default_resolution(waterfalls, &fixed, &sides),
    };
    // Every valid sample, visited as (latitude, longitude, value). A ping's positions are
    // linear in the across-track distance, so each ping's trigonometry is done once.
    let each_sample = |visit: &mut dyn FnMut(f64, f64, u8)| {
        for &y in &fixed {
            let ping = &waterfalls.pings[y];
            let (lat0, lon0) = offset_position(ping, 0.0);
            let (lat1, lon1) = offset_position(ping, 1.0);
            let (dlat, dlon) = (lat1 - lat0, lon1 - lon0);
            for (sign, ground, grey) in &sides {
                let (w, spacing) = (grey.width() as usize, f64::from(ground.spacing[y]));
                let row = &grey.as_raw()[y * w..(y + 1) * w];
                for (j, &v) in row.iter().enumerate() {
                    if ground.valid[y * w + j] {
                        let across = sign * (j as f64 + 0.5) * spacing;
                        visit(lat0 + across * dlat, lon0 + across * dlon, v);
                    }
                }
            }
        }
    };
    // Two passes, the extent then the pixels, rather than a list of every sample.
    let (mut south, mut north, mut west, mut east) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    each_sample(&mut |lat, lon, _| {
        (south, north, west, east) = (south.min(lat), north.max(lat), west.min(lon), east.max(lon));
    });
    let mid_lat = 0.5 * (south + north);
    let dy = (resolution / EARTH_RADIUS).to_degrees();
    let dx = dy / mid_lat.to_radians().cos();
    let width = ((east - west) / dx).floor() as u64 + 1;
    let height = ((north - south) / dy).floor() as u64 + 1;
    if width.saturating_mul(height) > MAX_PIXELS {
        return Err(Error::InvalidParameter {
            name: "mosaic resolution (m)",
            value: resolution,
            why: "gives a mosaic of more than 2^28 pixels; choose a coarser one",
        });
    }
    let (w, h) = (width as usize, height as usize);
    let (mut pixels, mut covered) = (vec![0u8; w * h], vec![false; w * h]);
    each_sample(&mut |lat, lon, v| {
        let column = ((lon - west) / dx).round().clamp(0.0, (w - 1) as f64) as usize;
        let row = ((north - lat) / dy).round().clamp(0.0, (h - 1) as f64) as usize;
        let i = row * w + column;
        pixels[i] = pixels[i].max(v);
        covered[i] = true;
    });
    for _ in 0..GAP_FILL_PASSES {
        fill_gaps(&mut pixels, &mut covered, w, h);
    }
    let image = GrayImage::from_raw(width as u32, height as u32, pixels).expect("w × h pixels");
    Ok(Mosaic {
        image,
        top_left: (west, north),
        degrees_per_pixel: (dx, dy),
        resolution_m: resolution,
    })
}

/// Passes of [`fill_gaps`]: enough for the one- and two-pixel gaps between pings that fan
/// out as the heading changes.
const GAP_FILL_PASSES: usize = 2;

/// Gives every empty pixel with at least three covered neighbours (of eight) their mean: the
/// thin gaps between pings close, the swath's outer edge does not grow.
fn fill_gaps(pixels: &mut [u8], covered: &mut [bool], w: usize, h: usize) {
    let mut filled = Vec::new();
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let i = y * w + x;
            if covered[i] {
                continue;
            }
            let (mut sum, mut n) = (0u32, 0u32);
            for j in edge_morph::neighbours_8(i, w) {
                if covered[j] {
                    sum += u32::from(pixels[j]);
                    n += 1;
                }
            }
            if n >= 3 {
                filled.push((i, ((sum + n / 2) / n) as u8));
            }
        }
    }
    for (i, v) in filled {
        pixels[i] = v;
        covered[i] = true;
    }
}

/// The coarser of the median across-track spacing and the median distance between
/// consecutive fixed pings.
fn default_resolution(
    waterfalls: &Waterfalls,
    fixed: &[usize],
    sides: &[(f64, sonar_io::xtf::GroundRangeWaterfall, GrayImage)],
) -> f64 {
    let median = |mut v: Vec<f64>| {
        v.retain(|x| x.is_finite() && *x > 0.0);
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let across = median(sides[0].1.spacing.iter().map(|&s| f64::from(s)).collect());
    let along = median(
        fixed
            .windows(2)
            .filter_map(|pair| {
                let (a, b) = (&waterfalls.pings[pair[0]], &waterfalls.pings[pair[1]]);
                track_distance(a, b, true)
            })
            .collect(),
    );
    across.unwrap_or(1.0).max(along.unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonar_io::xtf::{SampleOrder, read_waterfalls};

    fn scotsman() -> Waterfalls {
        read_waterfalls(
            test_fixtures::path("xtf/scotsman-iver2.xtf"),
            SampleOrder::Stored,
        )
        .unwrap()
    }

    #[test]
    fn the_grid_and_its_world_file_agree() {
        let m = mosaic(&scotsman(), Some(0.5)).unwrap();
        assert_eq!(m.resolution_m, 0.5);
        let (lon, lat) = m.top_left;
        assert_eq!(m.pixel_of(lat, lon), Some((0, 0)));
        let (dx, dy) = m.degrees_per_pixel;
        let (w, h) = m.image.dimensions();
        let last = (lat - f64::from(h - 1) * dy, lon + f64::from(w - 1) * dx);
        assert_eq!(m.pixel_of(last.0, last.1), Some((w - 1, h - 1)));
        assert_eq!(m.pixel_of(lat + 1.0, lon), None);
        // 0.5 m is 0.5 / R radians of latitude; the longitude step is wider by 1 / cos(lat).
        assert!((dy.to_radians() * EARTH_RADIUS - 0.5).abs() < 1e-9);
        assert!((dx / dy - 1.0 / 48.4457f64.to_radians().cos()).abs() < 1e-3);
        let world: Vec<f64> = m.world_file().lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(world.len(), 6);
        assert!((world[0] - dx).abs() < 1e-12 && (world[3] + dy).abs() < 1e-12);
        assert!((world[4] - lon).abs() < 1e-9 && (world[5] - lat).abs() < 1e-9);
        // Most of the swath is covered: the gaps between pings were filled.
        let covered = m.image.as_raw().iter().filter(|&&v| v > 0).count();
        assert!(
            covered * 2 > m.image.as_raw().len() / 2,
            "{covered} of {}",
            m.image.as_raw().len()
        );
    }

    #[test]
    fn lines_that_cannot_be_placed_are_errors() {
        let mut w = scotsman();
        assert!(mosaic(&w, Some(0.0)).is_err());
        assert!(mosaic(&w, Some(f64::NAN)).is_err());
        assert!(mosaic(&w, Some(1e-6)).is_err(), "more than 2^28 pixels");
        w.header.nav_units = 0; // projected metres: no latitude and longitude to place it by
        assert!(mosaic(&w, None).is_err());
    }
}
