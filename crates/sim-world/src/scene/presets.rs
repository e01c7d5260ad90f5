//! The three scenes that stand in for the paper's images (spec §1): each has the paper image's
//! kind, resolution and character — a dark-skewed histogram and many small bright spots, so
//! that traditional Otsu cuts too low and the improved-Otsu rule fires.

use super::shapes::{Object, Shape};
use super::{Receiver, Scene, SceneConfig, SceneError, Seabed, Sonar, Speckle, Spots};
use crate::rng::Noise;

/// A preset scene; [`ScenePreset::config`] is its full description, to copy and vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScenePreset {
    /// High-resolution side-scan (1000 × 1000 px, 5 cm bins, 50 m slant range) of a wreck broken
    /// into a bow and a stern section, with boulders around it. Stands in for the paper's DE340D
    /// image of a shipwreck.
    Ship,
    /// Low-resolution side-scan (500 × 500 px, 12 cm bins, 60 m), coarser and noisier
    /// (K-distributed speckle, more spots), of one bent branch. Stands in for the Klein 3500
    /// image of a tree branch.
    Branch,
    /// Forward-looking sonar (256 beams over 90°, 6 m, shown as a 566 × 400 px fan) of a
    /// mannequin of five parts lying in the lower centre. Stands in for the paper's FLS image.
    Body,
}

impl ScenePreset {
    /// All three, in the paper's order.
    pub const ALL: [ScenePreset; 3] = [ScenePreset::Ship, ScenePreset::Branch, ScenePreset::Body];

    /// Lower-case name: `ship`, `branch`, `body`.
    pub fn name(self) -> &'static str {
        match self {
            ScenePreset::Ship => "ship",
            ScenePreset::Branch => "branch",
            ScenePreset::Body => "body",
        }
    }

    /// One line saying what the scene shows.
    pub fn description(self) -> &'static str {
        match self {
            ScenePreset::Ship => {
                "high-resolution side-scan of a wreck in two sections (1000 × 1000)"
            }
            ScenePreset::Branch => "low-resolution, noisier side-scan of a branch (500 × 500)",
            ScenePreset::Body => "forward-looking sonar fan with a five-part mannequin (566 × 400)",
        }
    }

    /// Generates the preset for `seed`.
    pub fn generate(self, seed: u64) -> Result<Scene, SceneError> {
        self.config().generate(seed)
    }

    /// The preset's full description.
    pub fn config(self) -> SceneConfig {
        match self {
            ScenePreset::Ship => ship(),
            ScenePreset::Branch => branch(),
            ScenePreset::Body => body(),
        }
    }
}

fn mound(centre: [f64; 2], half_lengths: [f64; 2], heading_deg: f64, height: f64, p: f64) -> Shape {
    Shape::Mound {
        centre,
        half_lengths,
        heading_deg,
        height,
        squareness: p,
    }
}

fn capsule(from: [f64; 2], to: [f64; 2], radius: f64, height: f64) -> Shape {
    Shape::Capsule {
        from,
        to,
        radius,
        height,
    }
}

fn part(name: &str, reflectivity: f64, shapes: Vec<Shape>) -> Object {
    Object {
        name: name.into(),
        is_part: true,
        reflectivity,
        shapes,
    }
}

/// `count` boulders (rounded mounds, not parts) at fixed places drawn from `layout` inside
/// `area = [min_x, min_y, max_x, max_y]`, with half-sizes in `size` metres.
fn boulders(count: usize, area: [f64; 4], size: [f64; 2], layout: u64) -> Vec<Object> {
    let mut rng = Noise::new(layout);
    (0..count)
        .map(|k| {
            let mut between = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
            let centre = [between(area[0], area[2]), between(area[1], area[3])];
            let a = between(size[0], size[1]);
            let b = a * between(0.6, 1.0);
            let height = a * between(0.5, 1.0);
            let heading = between(0.0, 180.0);
            Object {
                name: format!("boulder {}", k + 1),
                is_part: false,
                reflectivity: between(1.5, 2.5),
                shapes: vec![mound(centre, [a, b], heading, height, 2.0)],
            }
        })
        .collect()
}

fn ship() -> SceneConfig {
    let mut objects = vec![
        part(
            "bow section",
            3.0,
            vec![
                mound([25.0, 19.0], [9.5, 3.2], 35.0, 2.2, 5.0),
                mound([27.5, 21.0], [2.6, 2.0], 35.0, 3.0, 8.0),
            ],
        ),
        part(
            "stern section",
            3.0,
            vec![
                mound([31.0, 33.5], [7.0, 3.0], 50.0, 2.0, 5.0),
                mound([31.5, 34.2], [2.0, 1.6], 50.0, 3.2, 8.0),
            ],
        ),
    ];
    objects.extend(boulders(14, [14.0, 3.0, 44.0, 47.0], [0.3, 0.9], 0x5a1b));
    SceneConfig {
        name: "ship".into(),
        sonar: Sonar::SideScan {
            pings: 1000,
            bins: 1000,
            slant_resolution_m: 0.05,
            ping_spacing_m: 0.05,
            altitude_m: 12.0,
        },
        seabed: Seabed {
            reflectivity: 1.0,
            patch_contrast: 0.45,
            patch_length_m: 6.0,
            ripple_amplitude: 0.3,
            ripple_wavelength_m: 1.5,
            ripple_heading_deg: 20.0,
        },
        receiver: Receiver {
            spreading_exponent: 4.0,
            absorption_db_per_m: 0.06,
            tvg_exponent: 5.5,
            tvg_absorption_db_per_m: 0.03,
            noise_floor: 0.05,
        },
        speckle: Speckle::Rayleigh,
        spots: Spots {
            per_megapixel: 600.0,
            max_pixels: 30,
            brightness: [2.0, 8.0],
        },
        objects,
        clip_percentile: 99.5,
    }
}

fn branch() -> SceneConfig {
    let mut objects = vec![part(
        "branch",
        4.0,
        vec![
            capsule([26.0, 24.0], [29.0, 26.5], 0.36, 0.5),
            capsule([29.0, 26.5], [32.5, 27.5], 0.34, 0.46),
            capsule([32.5, 27.5], [35.0, 30.5], 0.3, 0.42),
            capsule([29.0, 26.5], [28.4, 29.6], 0.22, 0.34),
        ],
    )];
    objects.extend(boulders(6, [15.0, 5.0, 55.0, 55.0], [0.3, 0.7], 0xb7a2));
    SceneConfig {
        name: "branch".into(),
        sonar: Sonar::SideScan {
            pings: 500,
            bins: 500,
            slant_resolution_m: 0.12,
            ping_spacing_m: 0.12,
            altitude_m: 10.0,
        },
        seabed: Seabed {
            reflectivity: 1.0,
            patch_contrast: 0.5,
            patch_length_m: 8.0,
            ripple_amplitude: 0.0,
            ripple_wavelength_m: 0.0,
            ripple_heading_deg: 0.0,
        },
        receiver: Receiver {
            spreading_exponent: 4.0,
            absorption_db_per_m: 0.04,
            tvg_exponent: 5.3,
            tvg_absorption_db_per_m: 0.02,
            noise_floor: 0.15,
        },
        speckle: Speckle::K { shape: 3.0 },
        spots: Spots {
            per_megapixel: 2000.0,
            max_pixels: 15,
            brightness: [1.5, 6.0],
        },
        objects,
        clip_percentile: 99.5,
    }
}

fn body() -> SceneConfig {
    // The mannequin lies with its head towards `u` (heading 100°, a little left of forward);
    // `v` points to its left.
    let (s, c) = 100f64.to_radians().sin_cos();
    let (u, v) = ([c, s], [-s, c]);
    let at = |along: f64, side: f64| {
        [
            0.1 + along * u[0] + side * v[0],
            3.0 + along * u[1] + side * v[1],
        ]
    };
    let objects = vec![
        part(
            "head",
            2.2,
            vec![mound(at(0.5, 0.0), [0.12, 0.10], 100.0, 0.2, 2.0)],
        ),
        part(
            "torso",
            2.2,
            vec![mound(at(0.0, 0.0), [0.34, 0.19], 100.0, 0.24, 3.0)],
        ),
        part(
            "left arm",
            2.2,
            vec![capsule(at(0.28, 0.26), at(-0.3, 0.33), 0.055, 0.1)],
        ),
        part(
            "right arm",
            2.2,
            vec![capsule(at(0.28, -0.26), at(-0.3, -0.33), 0.055, 0.1)],
        ),
        part(
            "legs",
            2.2,
            vec![
                capsule(at(-0.32, 0.1), at(-1.12, 0.14), 0.08, 0.14),
                capsule(at(-0.32, -0.1), at(-1.12, -0.14), 0.08, 0.14),
            ],
        ),
    ];
    SceneConfig {
        name: "body".into(),
        sonar: Sonar::Fan {
            beams: 256,
            bins: 300,
            range_resolution_m: 0.02,
            half_angle_deg: 45.0,
            altitude_m: 1.0,
            pixel_m: 0.015,
        },
        seabed: Seabed {
            reflectivity: 1.0,
            patch_contrast: 0.5,
            patch_length_m: 1.0,
            ripple_amplitude: 0.0,
            ripple_wavelength_m: 0.0,
            ripple_heading_deg: 0.0,
        },
        receiver: Receiver {
            spreading_exponent: 4.0,
            absorption_db_per_m: 0.1,
            tvg_exponent: 5.0,
            tvg_absorption_db_per_m: 0.05,
            noise_floor: 0.1,
        },
        speckle: Speckle::Rayleigh,
        spots: Spots {
            per_megapixel: 1500.0,
            max_pixels: 40,
            brightness: [2.0, 10.0],
        },
        objects,
        clip_percentile: 99.5,
    }
}
