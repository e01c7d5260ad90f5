//! Synthetic sonar scenes with exact ground truth: side-scan waterfalls and forward-looking
//! fans of objects on a textured seabed, generated from a seed.
//!
//! The paper's three images are not public and real images come without part-level truth, so
//! the reproduction and the tests run on scenes of the same kind whose every part is known.
//! [`ScenePreset::Ship`], [`ScenePreset::Branch`] and [`ScenePreset::Body`] resemble the paper's shipwreck,
//! tree branch and mannequin images; [`SceneConfig`] describes any other scene.
//!
//! ```
//! use sim_world::scene::ScenePreset;
//! let scene = ScenePreset::Branch.generate(7)?;
//! assert_eq!(scene.image.dimensions(), (500, 500));
//! assert_eq!(scene.parts.len(), 1);
//! let branch = scene.parts[0].footprint.as_ref().expect("the branch is imaged");
//! let [x, y] = scene.sonar.pixel_to_ground(branch.centroid[0], branch.centroid[1]).unwrap();
//! assert!((25.0..40.0).contains(&x) && (20.0..40.0).contains(&y), "({x}, {y})");
//! # Ok::<(), sim_world::scene::SceneError>(())
//! ```
//!
//! # The image-formation model
//!
//! The sonar at altitude `H` looks along lines of sight over flat ground: for side-scan one
//! line per ping, perpendicular to the track, ping `p` at along-track `y = (p + ½)·Δy`; for a
//! forward-looking sonar one line per beam at bearing `θ_b`, evenly spread over the fan.
//! Along a line, ground cells at ground range `g` (spacing `Δr/2`) carry
//!
//! - a height `z(g)`: the maximum over the objects' height fields ([`Shape`]);
//! - a backscatter coefficient `ρ`: the object's reflectivity, or on the seabed
//!   `ρ₀·exp(c·n − c²/2)·(1 + a·sin(2π(x cos φ + y sin φ)/λ))`, with `n` a smooth,
//!   approximately unit-variance Gaussian field (two octaves of lattice noise of correlation
//!   length `L` and `L/3.7`; mean-preserving log-normal patches of contrast `c`) and sand
//!   ripples of amplitude `a`, wavelength `λ` and crest direction `φ`.
//!
//! A cell is **visible** when no nearer cell rises above the ray from the sonar to it
//! (a running minimum of the depression slope `(H − z)/g`); hidden ground is acoustic
//! **shadow**, of length `g·z/(H − z)` behind an object of height `z` at range `g`. A visible
//! cell returns, by Lambert's law, `ρ·cos²χ` where `χ` is the angle between the ray and the
//! surface normal (`cos χ = (z′·g + H − z) / (r·√(1 + z′²))`, `z′` the slope along the line),
//! so faces turned to the sonar are **highlights**; the return lands in the slant-range bin of
//! `r = √(g² + (H − z)²)`, which also gives layover. Bins nearer than `H` receive nothing:
//! the dark **water column** at nadir, closed by the bright first bottom return.
//!
//! The binned signal `S(r)` becomes the mean intensity
//!
//! `I(r) = S(r)·(r/H)^(β − κ)·10^(−2(α − α′)·r/10) + spots + ν·Ī`
//!
//! with two-way spreading `κ` and absorption `α` (dB/m) only partly undone by the
//! time-varying gain's `β` and `α′` (an imperfect TVG leaves a near-to-far trend), `ν` the
//! noise floor relative to the mean seabed level `Ī`, and bright **spots** (sludge, fish:
//! random 4-connected blobs of 1 to a few tens of bins that cast no shadow). The sample is the
//! speckled amplitude `A = √(I·τ)·R`, `R` Rayleigh with `E[R²] = 1` and `τ = 1`
//! ([`Speckle::Rayleigh`]) or `τ ~ Gamma(ν, 1/ν)` ([`Speckle::K`], K-distributed amplitude
//! for cluttered seabeds). A fan is resampled from beams × bins to a Cartesian image by
//! nearest neighbour (which keeps the speckle statistics); outside the fan the sample is
//! exactly 0. The 8-bit image is the sonar-io default mapping (linear, clipped at a
//! percentile).
//!
//! Ground truth comes from the same pass: a bin is labelled with the part whose visible cell
//! returned into it, and it is shadow when it lies beyond nadir and nothing returned into it.
//! Randomness is ChaCha8 and counter-based lattice noise, one stream per line, so a seed gives
//! the same scene whatever the thread count.

mod presets;
mod shapes;

pub(crate) mod model;

pub use presets::ScenePreset;

/// Why a scene could not be made or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The scene's description is out of range.
    #[error("scene config: {0}")]
    Config(String),
    /// The scene could not be mapped to 8 bits, or an image could not be written.
    #[error(transparent)]
    Image(#[from] sonar_io::Error),
    /// A file could not be written (the parts table).
    #[error("{path}: {detail}", path = .path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// What was wrong.
        detail: String,
    },
}
pub use shapes::{Object, Shape};

use image::GrayImage;
use sonar_io::{Gray8Mapping, WideImage};
use std::path::Path;

/// The largest display a scene may have, in pixels (a 16 k × 16 k mosaic).
pub const MAX_PIXELS: u64 = 1 << 28;

/// The sonar and its display geometry.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Sonar {
    /// One side-scan channel in slant range: rows are pings (along-track), columns slant-range
    /// bins from nadir outwards. Ground frame: `x` across-track ground range, `y` along-track.
    SideScan {
        /// Pings (image rows).
        pings: u32,
        /// Slant-range bins per ping (image columns).
        bins: u32,
        /// Slant-range bin size, metres.
        slant_resolution_m: f64,
        /// Along-track distance between pings, metres.
        ping_spacing_m: f64,
        /// Towfish altitude above the seabed, metres.
        altitude_m: f64,
    },
    /// A forward-looking sonar shown as a fan: the apex at the bottom centre of the image, range
    /// upwards. Ground frame: `x` to the right, `y` forward, origin below the sonar.
    Fan {
        /// Beams across the fan.
        beams: u32,
        /// Range bins per beam.
        bins: u32,
        /// Range bin size, metres.
        range_resolution_m: f64,
        /// Half the fan's opening, degrees.
        half_angle_deg: f64,
        /// Height of the sonar above the seabed, metres.
        altitude_m: f64,
        /// Display pixel size, metres.
        pixel_m: f64,
    },
}

impl Sonar {
    pub(crate) fn bins(&self) -> usize {
        match *self {
            Sonar::SideScan { bins, .. } | Sonar::Fan { bins, .. } => bins as usize,
        }
    }

    pub(crate) fn range_resolution(&self) -> f64 {
        match *self {
            Sonar::SideScan {
                slant_resolution_m: r,
                ..
            }
            | Sonar::Fan {
                range_resolution_m: r,
                ..
            } => r,
        }
    }

    pub(crate) fn altitude(&self) -> f64 {
        match *self {
            Sonar::SideScan { altitude_m, .. } | Sonar::Fan { altitude_m, .. } => altitude_m,
        }
    }

    fn max_range(&self) -> f64 {
        self.bins() as f64 * self.range_resolution()
    }

    /// The ground area the lines of sight cover, `[min_x, min_y, max_x, max_y]`, metres.
    pub(crate) fn ground_bounds(&self) -> [f64; 4] {
        let r = self.max_range();
        match *self {
            Sonar::SideScan {
                pings,
                ping_spacing_m,
                ..
            } => [0.0, 0.0, r, f64::from(pings) * ping_spacing_m],
            Sonar::Fan { .. } => [-r, 0.0, r, r],
        }
    }

    /// The display's `(width, height)` in pixels.
    pub fn display_size(&self) -> (u32, u32) {
        match *self {
            Sonar::SideScan { pings, bins, .. } => (bins, pings),
            Sonar::Fan {
                half_angle_deg,
                pixel_m,
                ..
            } => {
                let r = self.max_range();
                let half_width = (r * half_angle_deg.to_radians().sin().min(1.0) / pixel_m).ceil();
                ((2.0 * half_width) as u32, (r / pixel_m).ceil() as u32)
            }
        }
    }

    /// Where display pixel `(col, row)` (0-based, fractional allowed, pixel centres at
    /// integers) lies on the ground, `[x, y]` in metres, correcting slant range to ground range
    /// over flat ground; `None` in the water column or outside the fan.
    pub fn pixel_to_ground(&self, col: f64, row: f64) -> Option<[f64; 2]> {
        let h = self.altitude();
        let ground = |r: f64| (r > h).then(|| (r * r - h * h).sqrt());
        match *self {
            Sonar::SideScan {
                slant_resolution_m,
                ping_spacing_m,
                ..
            } => {
                let g = ground((col + 0.5) * slant_resolution_m)?;
                Some([g, (row + 0.5) * ping_spacing_m])
            }
            Sonar::Fan { .. } => {
                let (r, theta) = self.fan_frame()?.polar(col, row)?;
                let g = ground(r)?;
                Some([g * theta.sin(), g * theta.cos()])
            }
        }
    }

    /// The pixel grid of a fan display, derived once; `None` for side-scan.
    fn fan_frame(&self) -> Option<FanFrame> {
        let Sonar::Fan {
            half_angle_deg,
            pixel_m,
            ..
        } = *self
        else {
            return None;
        };
        let (width, height) = self.display_size();
        Some(FanFrame {
            pixel_m,
            half_width: f64::from(width) / 2.0,
            height: f64::from(height),
            half_angle: half_angle_deg.to_radians(),
            max_range: self.max_range(),
        })
    }

    /// The same sonar sampled `scale` times as finely (more lines and bins over the same
    /// ground, smaller cells): `at_resolution(2.0)` doubles each side of the display. Sizes
    /// round to whole lines and bins; checked when a scene is generated. Speckle and spots are
    /// drawn per cell, as a real sonar's speckle is per resolution cell.
    ///
    /// ```
    /// use sim_world::scene::ScenePreset;
    /// let ship = ScenePreset::Ship.config().sonar;
    /// assert_eq!(ship.at_resolution(0.5).display_size(), (500, 500));
    /// ```
    pub fn at_resolution(&self, scale: f64) -> Sonar {
        let count = |n: u32| {
            (f64::from(n) * scale)
                .round()
                .clamp(0.0, f64::from(u32::MAX)) as u32
        };
        match *self {
            Sonar::SideScan {
                pings,
                bins,
                slant_resolution_m,
                ping_spacing_m,
                altitude_m,
            } => Sonar::SideScan {
                pings: count(pings),
                bins: count(bins),
                slant_resolution_m: slant_resolution_m / scale,
                ping_spacing_m: ping_spacing_m / scale,
                altitude_m,
            },
            Sonar::Fan {
                beams,
                bins,
                range_resolution_m,
                half_angle_deg,
                altitude_m,
                pixel_m,
            } => Sonar::Fan {
                beams: count(beams),
                bins: count(bins),
                range_resolution_m: range_resolution_m / scale,
                half_angle_deg,
                altitude_m,
                pixel_m: pixel_m / scale,
            },
        }
    }

    fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be finite and positive, got {v}"))
            }
        };
        positive("range resolution", self.range_resolution())?;
        positive("altitude", self.altitude())?;
        if self.bins() == 0 {
            return Err("the sonar needs at least one range bin".into());
        }
        match *self {
            Sonar::SideScan {
                pings,
                ping_spacing_m,
                ..
            } => {
                positive("ping spacing", ping_spacing_m)?;
                if pings == 0 {
                    return Err("a side-scan scene needs at least one ping".into());
                }
            }
            Sonar::Fan {
                beams,
                half_angle_deg,
                pixel_m,
                ..
            } => {
                positive("pixel size", pixel_m)?;
                if beams == 0 {
                    return Err("a fan needs at least one beam".into());
                }
                if !(half_angle_deg > 0.0 && half_angle_deg < 90.0) {
                    return Err(format!(
                        "the fan's half angle must lie in (0°, 90°), got {half_angle_deg}°"
                    ));
                }
                if self.max_range() / pixel_m > 1e5 {
                    return Err("the fan display would be over 100 000 pixels high".into());
                }
            }
        }
        let (w, h) = self.display_size();
        let lines = match *self {
            Sonar::SideScan { pings, .. } => u64::from(pings),
            Sonar::Fan { beams, .. } => u64::from(beams),
        };
        if u64::from(w) * u64::from(h) > MAX_PIXELS || lines * self.bins() as u64 > MAX_PIXELS {
            return Err(format!(
                "the scene would have {w} × {h} pixels ({lines} lines × {} bins); the limit is {MAX_PIXELS}",
                self.bins()
            ));
        }
        Ok(())
    }
}

/// A fan display's geometry: the apex at the bottom centre, slant range upwards.
struct FanFrame {
    pixel_m: f64,
    half_width: f64,
    height: f64,
    half_angle: f64,
    max_range: f64,
}

impl FanFrame {
    /// Slant range and bearing `(r, θ)` of display pixel `(col, row)`; `None` outside the fan.
    fn polar(&self, col: f64, row: f64) -> Option<(f64, f64)> {
        let x = (col + 0.5 - self.half_width) * self.pixel_m;
        let y = (self.height - row - 0.5) * self.pixel_m;
        let (r, theta) = (x.hypot(y), x.atan2(y));
        (r < self.max_range && theta.abs() <= self.half_angle).then_some((r, theta))
    }
}

/// The seabed's backscatter texture (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Seabed {
    /// Mean backscatter coefficient `ρ₀` (objects' reflectivities are relative to 1.0).
    pub reflectivity: f64,
    /// Log-normal patch contrast `c` (standard deviation of `ln ρ`); 0 for a uniform seabed.
    pub patch_contrast: f64,
    /// Patch correlation length `L`, metres.
    pub patch_length_m: f64,
    /// Ripple amplitude `a` in [0, 1]; 0 for none.
    pub ripple_amplitude: f64,
    /// Ripple wavelength `λ`, metres.
    pub ripple_wavelength_m: f64,
    /// Direction `φ` of the ripples' wave vector from the `x` axis, degrees.
    pub ripple_heading_deg: f64,
}

/// Range-dependent intensity: losses and the time-varying gain that partly undoes them.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Receiver {
    /// Two-way spreading exponent `κ` on intensity (4 for spherical spreading).
    pub spreading_exponent: f64,
    /// Absorption `α`, dB per metre of range (one way).
    pub absorption_db_per_m: f64,
    /// The gain's range exponent `β`.
    pub tvg_exponent: f64,
    /// The gain's absorption compensation `α′`, dB/m.
    pub tvg_absorption_db_per_m: f64,
    /// Noise floor `ν`, relative to the mean seabed intensity.
    pub noise_floor: f64,
}

/// The speckle model of the amplitude.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Speckle {
    /// Rayleigh amplitude (fully developed speckle).
    Rayleigh,
    /// K-distributed amplitude with shape `ν > 0` (small: spiky clutter; ∞: Rayleigh).
    K {
        /// The Gamma texture's shape `ν`.
        shape: f64,
    },
}

/// Small bright returns that cast no shadow.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spots {
    /// Spots per million bins (lines × bins).
    pub per_megapixel: f64,
    /// Largest spot, in bins; sizes are uniform in `1..=max_pixels`.
    pub max_pixels: u32,
    /// Added intensity, uniform in `[lo, hi]` times the mean seabed intensity.
    pub brightness: [f64; 2],
}

/// Everything that defines a scene; with a seed it defines every pixel.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SceneConfig {
    /// Name in tables and file names.
    pub name: String,
    /// The sonar and display geometry.
    pub sonar: Sonar,
    /// The seabed texture.
    pub seabed: Seabed,
    /// Losses and gain.
    pub receiver: Receiver,
    /// Speckle model.
    pub speckle: Speckle,
    /// Bright spots.
    pub spots: Spots,
    /// Ground-truth parts and clutter, in ground metres.
    pub objects: Vec<Object>,
    /// Percentile at which the 8-bit mapping clips (sonar-io's default is 99.5).
    pub clip_percentile: f64,
}

/// Where a part appears in the display.
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// Labelled pixels.
    pub area: u64,
    /// Mean `[column, row]` of the labelled pixels, 0-based.
    pub centroid: [f64; 2],
    /// Inclusive pixel box `[min_col, min_row, max_col, max_row]`.
    pub bbox: [u32; 4],
}

/// One ground-truth part.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Its value in [`Scene::labels`] (1, 2, …).
    pub id: u8,
    /// Name ("bow section", "head").
    pub name: String,
    /// Where it appears; `None` when it is wholly hidden or outside the display.
    pub footprint: Option<Footprint>,
}

/// A generated scene: images and ground truth.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The config's name.
    pub name: String,
    /// Geometry, for mapping pixels to ground metres.
    pub sonar: Sonar,
    /// The 8-bit image the segmentation runs on.
    pub image: GrayImage,
    /// The speckled amplitude before the 8-bit mapping.
    pub wide: WideImage<f32>,
    /// The speckle-free mean intensity `I` (power; `E[wide²] = mean_intensity`).
    pub mean_intensity: WideImage<f32>,
    /// Part id per pixel (0: not a part).
    pub labels: GrayImage,
    /// 255 where the seabed is in acoustic shadow, else 0.
    pub shadow: GrayImage,
    /// The parts, in id order.
    pub parts: Vec<Part>,
}

impl SceneConfig {
    fn validate(&self) -> Result<(), String> {
        self.sonar.validate()?;
        let finite_nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be finite and ≥ 0, got {v}"))
            }
        };
        let s = &self.seabed;
        finite_nonneg("seabed reflectivity", s.reflectivity)?;
        finite_nonneg("patch contrast", s.patch_contrast)?;
        finite_nonneg("ripple wavelength", s.ripple_wavelength_m)?;
        if !(s.patch_length_m.is_finite() && s.patch_length_m > 0.0) {
            return Err(format!(
                "patch length must be positive, got {}",
                s.patch_length_m
            ));
        }
        if !(0.0..=1.0).contains(&s.ripple_amplitude) || !s.ripple_heading_deg.is_finite() {
            return Err("ripple amplitude must lie in [0, 1] with a finite heading".into());
        }
        let r = &self.receiver;
        for (name, v) in [
            ("spreading exponent", r.spreading_exponent),
            ("absorption", r.absorption_db_per_m),
            ("TVG exponent", r.tvg_exponent),
            ("TVG absorption", r.tvg_absorption_db_per_m),
            ("noise floor", r.noise_floor),
        ] {
            finite_nonneg(name, v)?;
        }
        if let Speckle::K { shape } = self.speckle
            && !(shape.is_finite() && shape > 0.0)
        {
            return Err(format!(
                "the K distribution's shape must be positive, got {shape}"
            ));
        }
        let p = &self.spots;
        finite_nonneg("spot density", p.per_megapixel)?;
        if p.max_pixels == 0 || p.per_megapixel > 1e5 {
            return Err("spots need at least one pixel each and at most 1e5 per Mpx".into());
        }
        if !(p.brightness.iter().all(|b| b.is_finite() && *b >= 0.0)
            && p.brightness[0] <= p.brightness[1])
        {
            return Err(format!(
                "spot brightness must be 0 ≤ lo ≤ hi, got {:?}",
                p.brightness
            ));
        }
        if self.objects.iter().filter(|o| o.is_part).count() > 255 {
            return Err("at most 255 ground-truth parts fit the 8-bit label image".into());
        }
        for o in &self.objects {
            if o.shapes.is_empty() || !o.shapes.iter().all(|s| s.is_valid()) {
                return Err(format!(
                    "object `{}`: every shape needs finite, positive dimensions (mounds: squareness ≥ 2)",
                    o.name
                ));
            }
            finite_nonneg("object reflectivity", o.reflectivity)?;
        }
        if !(self.clip_percentile > 0.0 && self.clip_percentile <= 100.0) {
            return Err(format!(
                "clip percentile must lie in (0, 100], got {}",
                self.clip_percentile
            ));
        }
        Ok(())
    }

    /// Generates the scene for `seed`.
    ///
    /// # Errors
    /// [`SceneError::Config`] when a parameter is out of range (non-positive sizes, more than
    /// [`MAX_PIXELS`], NaN); [`SceneError::Image`] when the rendered scene has no signal to map to
    /// 8 bits (e.g. zero reflectivity everywhere).
    pub fn generate(&self, seed: u64) -> Result<Scene, SceneError> {
        self.validate().map_err(SceneError::Config)?;
        let lines = model::render(self, seed);
        let (width, height) = self.sonar.display_size();
        let (amplitude, mean, labels, shadow) = match self.sonar {
            Sonar::SideScan { .. } => {
                let shadow = lines.shadow.iter().map(|&s| 255 * u8::from(s)).collect();
                (
                    to_f32(&lines.amplitude),
                    to_f32(&lines.mean),
                    lines.label,
                    shadow,
                )
            }
            Sonar::Fan { .. } => self.resample_fan(&lines, width, height),
        };
        let wide = WideImage::from_vec(width, height, amplitude)?;
        let image = wide.to_gray8(&Gray8Mapping::PercentileClip {
            percentile: self.clip_percentile,
        })?;
        let labels = GrayImage::from_raw(width, height, labels).expect("one label per pixel");
        let parts = parts_of(&labels, &self.objects);
        Ok(Scene {
            name: self.name.clone(),
            sonar: self.sonar.clone(),
            image,
            wide,
            mean_intensity: WideImage::from_vec(width, height, mean)?,
            labels,
            shadow: GrayImage::from_raw(width, height, shadow).expect("one flag per pixel"),
            parts,
        })
    }

    /// Beams × bins to the Cartesian fan, by nearest neighbour; 0 outside the fan.
    fn resample_fan(
        &self,
        lines: &model::Lines,
        width: u32,
        height: u32,
    ) -> (Vec<f32>, Vec<f32>, Vec<u8>, Vec<u8>) {
        let (
            Some(frame),
            Sonar::Fan {
                range_resolution_m, ..
            },
        ) = (self.sonar.fan_frame(), &self.sonar)
        else {
            unreachable!("fan resampling asked of a side-scan sonar")
        };
        let half = frame.half_angle;
        let n = width as usize * height as usize;
        let (mut amp, mut mean) = (vec![0.0f32; n], vec![0.0f32; n]);
        let (mut label, mut shadow) = (vec![0u8; n], vec![0u8; n]);
        for row in 0..height {
            for col in 0..width {
                let Some((r, theta)) = frame.polar(f64::from(col), f64::from(row)) else {
                    continue;
                };
                let bin = ((r / range_resolution_m) as usize).min(lines.bins - 1);
                let beam = (((theta + half) / (2.0 * half)) * lines.rows as f64) as usize;
                let from = beam.min(lines.rows - 1) * lines.bins + bin;
                let to = row as usize * width as usize + col as usize;
                amp[to] = lines.amplitude[from] as f32;
                mean[to] = lines.mean[from] as f32;
                label[to] = lines.label[from];
                shadow[to] = 255 * u8::from(lines.shadow[from]);
            }
        }
        (amp, mean, label, shadow)
    }
}

fn to_f32(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

/// Area, centroid and box of every part, from the label image.
fn parts_of(labels: &GrayImage, objects: &[Object]) -> Vec<Part> {
    let ids = model::part_ids(objects);
    let n = ids.iter().copied().max().unwrap_or(0) as usize;
    let mut acc = vec![(0u64, 0.0f64, 0.0f64, [u32::MAX, u32::MAX, 0, 0]); n + 1];
    for (col, row, p) in labels.enumerate_pixels() {
        let a = &mut acc[p.0[0] as usize];
        a.0 += 1;
        a.1 += f64::from(col);
        a.2 += f64::from(row);
        a.3 = [
            a.3[0].min(col),
            a.3[1].min(row),
            a.3[2].max(col),
            a.3[3].max(row),
        ];
    }
    objects
        .iter()
        .zip(&ids)
        .filter(|&(_, &id)| id != 0)
        .map(|(o, &id)| {
            let (area, sx, sy, bbox) = acc[id as usize];
            Part {
                id,
                name: o.name.clone(),
                footprint: (area > 0).then(|| Footprint {
                    area,
                    centroid: [sx / area as f64, sy / area as f64],
                    bbox,
                }),
            }
        })
        .collect()
}

impl Scene {
    /// Saves the scene into `dir` as `{stem}.png` (8-bit image), `{stem}_labels.png` (part ids),
    /// `{stem}_shadow.png` and `{stem}_parts.csv` (id, name, area, centroid, box, and the
    /// centroid on the ground in metres), creating `dir` if needed.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<(), SceneError> {
        let io = |path: &Path, e: &dyn std::fmt::Display| SceneError::File {
            path: path.to_path_buf(),
            detail: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
        sonar_io::save_gray_png(&self.image, dir.join(format!("{stem}.png")))?;
        sonar_io::save_gray_png(&self.labels, dir.join(format!("{stem}_labels.png")))?;
        sonar_io::save_gray_png(&self.shadow, dir.join(format!("{stem}_shadow.png")))?;
        let path = dir.join(format!("{stem}_parts.csv"));
        let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, &e))?;
        w.write_record([
            "id",
            "name",
            "area_px",
            "centroid_col",
            "centroid_row",
            "min_col",
            "min_row",
            "max_col",
            "max_row",
            "ground_x_m",
            "ground_y_m",
        ])
        .map_err(|e| io(&path, &e))?;
        for p in &self.parts {
            let mut row = vec![p.id.to_string(), p.name.clone()];
            match &p.footprint {
                Some(f) => {
                    let ground = self.sonar.pixel_to_ground(f.centroid[0], f.centroid[1]);
                    row.extend([
                        f.area.to_string(),
                        format!("{:.3}", f.centroid[0]),
                        format!("{:.3}", f.centroid[1]),
                    ]);
                    row.extend(f.bbox.iter().map(u32::to_string));
                    row.extend(match ground {
                        Some([x, y]) => [format!("{x:.3}"), format!("{y:.3}")],
                        None => [String::new(), String::new()],
                    });
                }
                None => row.extend(
                    ["0".to_string()]
                        .into_iter()
                        .chain(std::iter::repeat_n(String::new(), 8)),
                ),
            }
            w.write_record(&row).map_err(|e| io(&path, &e))?;
        }
        w.flush().map_err(|e| io(&path, &e))?;
        Ok(())
    }

    /// The image in colour with each part's outline drawn in its own colour: for looking at a
    /// scene next to real data.
    pub fn outlined(&self) -> image::RgbImage {
        const COLOURS: [[u8; 3]; 6] = [
            [255, 64, 64],
            [64, 255, 64],
            [64, 160, 255],
            [255, 200, 0],
            [255, 64, 255],
            [0, 255, 255],
        ];
        let (w, h) = self.image.dimensions();
        let mut out = image::RgbImage::from_fn(w, h, |x, y| {
            let v = self.image.get_pixel(x, y).0[0];
            image::Rgb([v, v, v])
        });
        let at = |x: i64, y: i64| -> u8 {
            if x < 0 || y < 0 || x >= i64::from(w) || y >= i64::from(h) {
                0
            } else {
                self.labels.get_pixel(x as u32, y as u32).0[0]
            }
        };
        for y in 0..h {
            for x in 0..w {
                let id = at(i64::from(x), i64::from(y));
                let (xi, yi) = (i64::from(x), i64::from(y));
                let edge = id != 0
                    && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                        .iter()
                        .any(|&(dx, dy)| at(xi + dx, yi + dy) != id);
                if edge {
                    out.put_pixel(x, y, image::Rgb(COLOURS[(id as usize - 1) % COLOURS.len()]));
                }
            }
        }
        out
    }
}
