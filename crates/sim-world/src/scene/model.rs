//! The image-formation model (equations in the module docs of [`super`]): per line of sight
//! (a side-scan ping or a forward-looking beam), ground cells are lit by Lambert's law, hidden
//! by the objects nearer the sonar, and binned by slant range; then come the range gain, the
//! noise floor, bright spots and speckle.

use super::shapes::Object;
use super::{SceneConfig, Sonar, Speckle};
use crate::rng::{Noise, lattice_normal, substream};
use rayon::prelude::*;

/// Ground samples per slant-range bin: enough that every bin beyond nadir receives at least one
/// ground cell on flat ground (a bin spans `dr·r/g ≥ dr` of ground).
const CELLS_PER_BIN: f64 = 2.0;

/// Heights below this (metres) count as seabed.
const MIN_OBJECT_HEIGHT: f64 = 1e-3;

/// The speckle-free picture of every line of sight, before resampling to the display.
pub(crate) struct Lines {
    /// Lines (pings or beams).
    pub rows: usize,
    /// Slant-range bins per line.
    pub bins: usize,
    /// Mean intensity `I` (power), after gain, noise floor and spots.
    pub mean: Vec<f64>,
    /// Speckled amplitude `A`, `E[A²] = I`.
    pub amplitude: Vec<f64>,
    /// Ground-truth part id per bin (0: none).
    pub label: Vec<u8>,
    /// Whether the bin lies beyond nadir and no ground or object cell reaches it (shadow).
    pub shadow: Vec<bool>,
}

/// A smooth, approximately unit-variance Gaussian field: bilinear interpolation (smoothstep
/// weights) of seeded normals on a square lattice of spacing `length` metres.
struct LatticeField {
    inverse_length: f64,
    origin: [f64; 2],
    nx: usize,
    ny: usize,
    values: Vec<f64>,
}

impl LatticeField {
    fn new(seed: u64, length: f64, bounds: [f64; 4]) -> Self {
        let nx = ((bounds[2] - bounds[0]) / length).ceil() as usize + 2;
        let ny = ((bounds[3] - bounds[1]) / length).ceil() as usize + 2;
        let mut values = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                values.push(lattice_normal(seed, i as i64, j as i64));
            }
        }
        Self {
            inverse_length: 1.0 / length,
            origin: [bounds[0], bounds[1]],
            nx,
            ny,
            values,
        }
    }

    fn at(&self, x: f64, y: f64) -> f64 {
        let u = ((x - self.origin[0]) * self.inverse_length).max(0.0);
        let v = ((y - self.origin[1]) * self.inverse_length).max(0.0);
        let (i, j) = ((u as usize).min(self.nx - 2), (v as usize).min(self.ny - 2));
        let smooth = |t: f64| {
            let t = t.clamp(0.0, 1.0);
            t * t * (3.0 - 2.0 * t)
        };
        let (fu, fv) = (smooth(u - i as f64), smooth(v - j as f64));
        let k = j * self.nx + i;
        let (a, b) = (self.values[k], self.values[k + 1]);
        let (c, d) = (self.values[k + self.nx], self.values[k + self.nx + 1]);
        let top = a + fu * (b - a);
        let bottom = c + fu * (d - c);
        // Interpolating independent unit normals lowers the variance to a² at a cell's interior
        // on average, a = ∫((1 − s)² + s²)dt = 26/35 for smoothstep weights s: dividing by a
        // restores unit variance on average.
        (top + fv * (bottom - top)) * (35.0 / 26.0)
    }
}

/// One line of sight: ground points `origin + g·direction`.
#[derive(Clone, Copy)]
struct Line {
    origin: [f64; 2],
    direction: [f64; 2],
}

fn lines_of(sonar: &Sonar) -> Vec<Line> {
    match *sonar {
        Sonar::SideScan {
            pings,
            ping_spacing_m,
            ..
        } => (0..pings)
            .map(|p| Line {
                origin: [0.0, (f64::from(p) + 0.5) * ping_spacing_m],
                direction: [1.0, 0.0],
            })
            .collect(),
        Sonar::Fan {
            beams,
            half_angle_deg,
            ..
        } => {
            let half = half_angle_deg.to_radians();
            (0..beams)
                .map(|b| {
                    let theta = -half + (f64::from(b) + 0.5) * 2.0 * half / f64::from(beams);
                    Line {
                        origin: [0.0, 0.0],
                        direction: [theta.sin(), theta.cos()],
                    }
                })
                .collect()
        }
    }
}

/// What every line of a scene shares: the geometry, the seabed fields and the objects.
struct LineRenderer<'a> {
    config: &'a SceneConfig,
    bins: usize,
    dr: f64,
    altitude: f64,
    /// Ground cell size and count along a line.
    dg: f64,
    cells: usize,
    patches: LatticeField,
    fine: LatticeField,
    part_ids: Vec<u8>,
    /// Ripple wavenumber (rad/m; 0: none) and the (sin, cos) of the ripple heading.
    ripple_k: f64,
    ripple_heading: (f64, f64),
}

/// One line's ground cells: height, reflectivity and part id of each (scratch, reused).
struct Cells {
    height: Vec<f64>,
    rho: Vec<f64>,
    part: Vec<u8>,
}

impl<'a> LineRenderer<'a> {
    fn new(config: &'a SceneConfig, seed: u64) -> Self {
        let sonar = &config.sonar;
        let (bins, dr, altitude) = (sonar.bins(), sonar.range_resolution(), sonar.altitude());
        let max_ground = ((bins as f64 * dr).powi(2) - altitude * altitude)
            .max(0.0)
            .sqrt();
        let dg = dr / CELLS_PER_BIN;
        let bounds = sonar.ground_bounds();
        let seabed = &config.seabed;
        Self {
            config,
            bins,
            dr,
            altitude,
            dg,
            cells: (max_ground / dg).ceil() as usize,
            patches: LatticeField::new(substream(seed, 1), seabed.patch_length_m, bounds),
            fine: LatticeField::new(substream(seed, 2), seabed.patch_length_m / 3.7, bounds),
            part_ids: part_ids(&config.objects),
            ripple_k: if seabed.ripple_wavelength_m > 0.0 {
                std::f64::consts::TAU / seabed.ripple_wavelength_m
            } else {
                0.0
            },
            ripple_heading: seabed.ripple_heading_deg.to_radians().sin_cos(),
        }
    }

    /// Range gain of every bin: time-varied gain against spreading and absorption.
    fn gain(&self) -> Vec<f64> {
        let receiver = &self.config.receiver;
        (0..self.bins)
            .map(|b| {
                let r = ((b as f64 + 0.5) * self.dr).max(self.altitude);
                let rel = r / self.altitude;
                let db =
                    -2.0 * (receiver.absorption_db_per_m - receiver.tvg_absorption_db_per_m) * r;
                rel.powf(receiver.tvg_exponent - receiver.spreading_exponent)
                    * 10f64.powf(db / 10.0)
            })
            .collect()
    }

    fn scratch(&self) -> Cells {
        Cells {
            height: vec![0.0; self.cells],
            rho: vec![0.0; self.cells],
            part: vec![0; self.cells],
        }
    }

    /// Objects `line` passes near, with the interval of `g` where it might hit each.
    fn objects_near(&self, line: &Line) -> Vec<(usize, f64, f64)> {
        self.config
            .objects
            .iter()
            .enumerate()
            .filter_map(|(k, o)| {
                let b = o.bounds();
                let c = [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
                let radius = 0.5 * (b[2] - b[0]).hypot(b[3] - b[1]);
                let (ox, oy) = (c[0] - line.origin[0], c[1] - line.origin[1]);
                let along = ox * line.direction[0] + oy * line.direction[1];
                let off2 = ox * ox + oy * oy - along * along;
                (off2 < radius * radius).then(|| {
                    let half = (radius * radius - off2).sqrt();
                    (k, along - half, along + half)
                })
            })
            .collect()
    }

    /// The ground along `line`: the highest object over each cell, else textured, rippled seabed.
    fn surface(&self, line: &Line, cells: &mut Cells) {
        let (config, seabed, dg) = (self.config, &self.config.seabed, self.dg);
        let near = self.objects_near(line);
        let (rs, rc) = self.ripple_heading;
        // The ripple phase is linear along the line: advance (sin, cos) by rotation.
        let phase_at = |g: f64| {
            let x = line.origin[0] + g * line.direction[0];
            let y = line.origin[1] + g * line.direction[1];
            self.ripple_k * (x * rc + y * rs)
        };
        let (step_sin, step_cos) = (phase_at(dg) - phase_at(0.0)).sin_cos();
        let (mut ripple_sin, mut ripple_cos) = phase_at(0.5 * dg).sin_cos();
        for k in 0..self.cells {
            let g = (k as f64 + 0.5) * dg;
            let x = line.origin[0] + g * line.direction[0];
            let y = line.origin[1] + g * line.direction[1];
            let ripple_phase_sin = ripple_sin;
            (ripple_sin, ripple_cos) = (
                ripple_sin * step_cos + ripple_cos * step_sin,
                ripple_cos * step_cos - ripple_sin * step_sin,
            );
            let (mut z, mut owner) = (0.0, None);
            for &(o, lo, hi) in &near {
                if g >= lo && g <= hi {
                    let h = config.objects[o].height_at(x, y);
                    if h > z {
                        (z, owner) = (h, Some(o));
                    }
                }
            }
            cells.height[k] = z;
            (cells.rho[k], cells.part[k]) = match owner {
                Some(o) if z > MIN_OBJECT_HEIGHT => {
                    (config.objects[o].reflectivity, self.part_ids[o])
                }
                _ => {
                    let c = seabed.patch_contrast;
                    let n = 0.8 * self.patches.at(x, y) + 0.6 * self.fine.at(x, y);
                    let texture = (c * n - 0.5 * c * c).exp();
                    let ripple = 1.0 + seabed.ripple_amplitude * ripple_phase_sin;
                    (seabed.reflectivity * texture * ripple.max(0.0), 0)
                }
            };
        }
    }

    /// Lights the cells into slant-range bins: sweeping outwards, keeping the smallest
    /// depression slope (H − z)/g seen so far, a cell is visible when nothing nearer rises above
    /// the ray to it; Lambert's cos² of the incidence sets its return.
    fn illuminate(&self, cells: &Cells, signal: &mut [f64], label: &mut [u8], lit: &mut [bool]) {
        let (dg, dr, height) = (self.dg, self.dr, &cells.height);
        let mut min_slope = f64::INFINITY;
        for k in 0..self.cells {
            let g = (k as f64 + 0.5) * dg;
            let drop = self.altitude - height[k];
            let slope_to = drop / g;
            if slope_to > min_slope + 1e-12 {
                continue;
            }
            min_slope = slope_to;
            let r = (g * g + drop * drop).sqrt();
            let bin = (r / dr) as usize;
            if bin >= self.bins {
                break;
            }
            let next = height[(k + 1).min(self.cells - 1)];
            let prev = height[k.saturating_sub(1)];
            let rise = (next - prev) / (2.0 * dg);
            // Lambert: cos²(incidence), the ray from the sonar against the surface normal.
            let cos_inc = (rise * g + drop) / (r * (1.0 + rise * rise).sqrt());
            if cos_inc > 0.0 {
                signal[bin] += cells.rho[k] * cos_inc * cos_inc * dg / dr;
                lit[bin] = true;
                if cells.part[k] != 0 && height[k] > MIN_OBJECT_HEIGHT {
                    label[bin] = cells.part[k];
                }
            }
        }
    }
}

/// Renders every line: geometry, Lambert lighting, shadows, gain, noise floor, spots, speckle.
pub(crate) fn render(config: &SceneConfig, seed: u64) -> Lines {
    let renderer = LineRenderer::new(config, seed);
    let lines = lines_of(&config.sonar);
    let (rows, bins) = (lines.len(), renderer.bins);
    let mut signal = vec![0.0f64; rows * bins];
    let mut label = vec![0u8; rows * bins];
    let mut lit = vec![false; rows * bins];
    signal
        .par_chunks_mut(bins)
        .zip(label.par_chunks_mut(bins))
        .zip(lit.par_chunks_mut(bins))
        .zip(lines.par_iter())
        .for_each_init(
            || renderer.scratch(),
            |cells, (((signal, label), lit), line)| {
                renderer.surface(line, cells);
                renderer.illuminate(cells, signal, label, lit);
            },
        );

    let gain = renderer.gain();
    let mut mean: Vec<f64> = signal
        .chunks(bins)
        .flat_map(|line| line.iter().zip(&gain).map(|(s, g)| s * g))
        .collect();
    let seabed_level = {
        let (sum, n) = mean
            .iter()
            .zip(&label)
            .filter(|&(&m, &l)| m > 0.0 && l == 0)
            .fold((0.0, 0usize), |(s, n), (m, _)| (s + m, n + 1));
        if n == 0 { 1.0 } else { sum / n as f64 }
    };
    add_spots(&mut mean, rows, bins, config, seed, seabed_level);
    for m in &mut mean {
        *m += config.receiver.noise_floor * seabed_level;
    }
    let dr = renderer.dr;
    let shadow = (0..rows * bins)
        .map(|i| !lit[i] && ((i % bins) as f64 + 0.5) * dr > renderer.altitude)
        .collect();
    let amplitude = speckle(&mean, bins, config.speckle, seed);
    Lines {
        rows,
        bins,
        mean,
        amplitude,
        label,
        shadow,
    }
}

/// Part ids 1, 2, … for the objects that are parts, in order; 0 for clutter.
pub(crate) fn part_ids(objects: &[Object]) -> Vec<u8> {
    let mut next = 0u8;
    objects
        .iter()
        .map(|o| {
            if o.is_part {
                next += 1;
                next
            } else {
                0
            }
        })
        .collect()
}

/// Small bright returns (sludge, fish) that cast no shadow: random 4-connected blobs of 1 to
/// `max_pixels` bins, each adding `brightness × seabed level` to the mean intensity.
fn add_spots(
    mean: &mut [f64],
    rows: usize,
    bins: usize,
    config: &SceneConfig,
    seed: u64,
    seabed_level: f64,
) {
    let spots = &config.spots;
    let count = (spots.per_megapixel * (rows * bins) as f64 / 1e6).round() as usize;
    let mut noise = Noise::new(substream(seed, 3));
    let mut blob: Vec<(usize, usize)> = Vec::with_capacity(spots.max_pixels as usize);
    for _ in 0..count {
        let size = 1 + noise.below(u64::from(spots.max_pixels)) as usize;
        let [lo, hi] = spots.brightness;
        let level = (lo + (hi - lo) * noise.uniform()) * seabed_level;
        blob.clear();
        blob.push((
            noise.below(rows as u64) as usize,
            noise.below(bins as u64) as usize,
        ));
        // Grow by random 4-neighbours of member bins; bounded, because a line image smaller
        // than the spot cannot hold it.
        for _ in 0..8 * size {
            if blob.len() == size {
                break;
            }
            let (r, c) = blob[noise.below(blob.len() as u64) as usize];
            let (r, c) = match noise.below(4) {
                0 => (r.saturating_sub(1), c),
                1 => ((r + 1).min(rows - 1), c),
                2 => (r, c.saturating_sub(1)),
                _ => (r, (c + 1).min(bins - 1)),
            };
            if !blob.contains(&(r, c)) {
                blob.push((r, c));
            }
        }
        for &(r, c) in &blob {
            mean[r * bins + c] += level;
        }
    }
}

/// Speckle: `A = √(I·τ)·R` with `R` Rayleigh of unit power and `τ = 1` (Rayleigh) or
/// `τ ~ Gamma(ν, 1/ν)` (K-distributed amplitude). One ChaCha8 stream per line, so lines are
/// drawn in parallel and the result does not depend on the thread count.
fn speckle(mean: &[f64], bins: usize, model: Speckle, seed: u64) -> Vec<f64> {
    let mut out = vec![0.0; mean.len()];
    out.par_chunks_mut(bins)
        .zip(mean.par_chunks(bins))
        .enumerate()
        .for_each(|(line, (out, mean))| {
            let mut noise = Noise::new(substream(seed, 1 << 32 | line as u64));
            for (a, &m) in out.iter_mut().zip(mean) {
                let texture = match model {
                    Speckle::Rayleigh => 1.0,
                    Speckle::K { shape } => noise.gamma_unit_mean(shape),
                };
                *a = (m * texture).sqrt() * noise.rayleigh_unit_power();
            }
        });
    out
}
