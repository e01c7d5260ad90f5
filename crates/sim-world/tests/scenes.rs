//! The synthetic sonar scenes: determinism, ground-truth consistency, the model's statistics,
//! the fan's geometry, bad configurations, the writer, and a summary snapshot of each preset.

use sim_world::scene::SceneError;
use sim_world::scene::{Scene, SceneConfig, ScenePreset, Seabed, Sonar, Speckle, Spots};
use std::fmt::Write;

fn ship() -> &'static Scene {
    static SCENE: std::sync::OnceLock<Scene> = std::sync::OnceLock::new();
    SCENE.get_or_init(|| ScenePreset::Ship.generate(1).unwrap())
}

#[test]
fn same_seed_same_bytes_whatever_the_thread_count() {
    let a = ScenePreset::Branch.generate(5).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| ScenePreset::Branch.generate(5).unwrap());
    assert_eq!(a.image, b.image);
    assert_eq!(a.wide, b.wide);
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.parts, b.parts);
    let c = ScenePreset::Branch.generate(6).unwrap();
    let differing = a
        .image
        .as_raw()
        .iter()
        .zip(c.image.as_raw())
        .filter(|(x, y)| x != y)
        .count();
    assert!(
        differing > a.image.as_raw().len() / 2,
        "{differing} pixels differ"
    );
}

#[test]
fn part_centroids_and_boxes_are_those_of_the_label_image() {
    for preset in ScenePreset::ALL {
        let scene = if preset == ScenePreset::Ship {
            ship().clone()
        } else {
            preset.generate(2).unwrap()
        };
        assert_eq!(
            scene.parts.len(),
            preset.config().objects.iter().filter(|o| o.is_part).count()
        );
        for part in &scene.parts {
            let f = part
                .footprint
                .as_ref()
                .unwrap_or_else(|| panic!("{} is not imaged", part.name));
            let pixels: Vec<(u32, u32)> = scene
                .labels
                .enumerate_pixels()
                .filter(|(_, _, p)| p.0[0] == part.id)
                .map(|(x, y, _)| (x, y))
                .collect();
            assert_eq!(f.area, pixels.len() as u64, "{}", part.name);
            let n = pixels.len() as f64;
            let cx = pixels.iter().map(|p| f64::from(p.0)).sum::<f64>() / n;
            let cy = pixels.iter().map(|p| f64::from(p.1)).sum::<f64>() / n;
            assert!((f.centroid[0] - cx).abs() < 1e-9 && (f.centroid[1] - cy).abs() < 1e-9);
            let bbox = [
                pixels.iter().map(|p| p.0).min().unwrap(),
                pixels.iter().map(|p| p.1).min().unwrap(),
                pixels.iter().map(|p| p.0).max().unwrap(),
                pixels.iter().map(|p| p.1).max().unwrap(),
            ];
            assert_eq!(f.bbox, bbox, "{}", part.name);
            // The part is imaged where the config put it on the ground.
            let [gx, gy] = scene.sonar.pixel_to_ground(cx, cy).unwrap();
            let config = preset.config();
            let object = config.objects.iter().find(|o| o.name == part.name).unwrap();
            let b = object.bounds();
            assert!(
                (b[0] - 1.0..b[2] + 1.0).contains(&gx) && (b[1] - 1.0..b[3] + 1.0).contains(&gy),
                "{}: ({gx:.2}, {gy:.2}) outside {b:?}",
                part.name
            );
        }
    }
}

/// Moments of `A/√I` over every pixel with signal: E[a²] = 1 for any model; E[a] = √π/2 and
/// E[a⁴] = 2 for Rayleigh; E[a⁴] = 2(1 + 1/ν) for K with shape ν.
fn normalised_moments(scene: &Scene) -> (f64, f64, f64) {
    let (mut m1, mut m2, mut m4, mut n) = (0.0, 0.0, 0.0, 0.0);
    for (&a, &i) in scene
        .wide
        .samples()
        .iter()
        .zip(scene.mean_intensity.samples())
    {
        if i > 0.0 {
            let a = f64::from(a) / f64::from(i).sqrt();
            m1 += a;
            m2 += a * a;
            m4 += a.powi(4);
            n += 1.0;
        }
    }
    (m1 / n, m2 / n, m4 / n)
}

#[test]
fn speckle_has_the_model_s_moments() {
    let (m1, m2, m4) = normalised_moments(ship());
    assert!(
        (m1 - std::f64::consts::PI.sqrt() / 2.0).abs() < 0.003,
        "E[a] = {m1}"
    );
    assert!((m2 - 1.0).abs() < 0.005, "E[a²] = {m2}");
    assert!((m4 - 2.0).abs() < 0.03, "E[a⁴] = {m4}");
    let Speckle::K { shape } = ScenePreset::Branch.config().speckle else {
        panic!("the branch preset uses K-distributed speckle")
    };
    let (_, m2, m4) = normalised_moments(&ScenePreset::Branch.generate(3).unwrap());
    assert!((m2 - 1.0).abs() < 0.02, "E[a²] = {m2}");
    let expected = 2.0 * (1.0 + 1.0 / shape);
    assert!(
        (m4 - expected).abs() < 0.1 * expected,
        "E[a⁴] = {m4}, K predicts {expected}"
    );
}

/// A bare, uniform seabed: a far-range patch of raw samples has Rayleigh statistics
/// (std/mean = √(4/π − 1) ≈ 0.523), with no help from the exposed mean intensity.
#[test]
fn a_flat_seabed_patch_is_rayleigh() {
    let mut config = ScenePreset::Ship.config();
    config.objects.clear();
    config.spots.per_megapixel = 0.0;
    config.seabed = Seabed {
        patch_contrast: 0.0,
        ripple_amplitude: 0.0,
        ..config.seabed
    };
    let scene = config.generate(9).unwrap();
    let patch: Vec<f64> = (200..800)
        .flat_map(|row| (850..900).map(move |col| (col, row)))
        .map(|(c, r)| f64::from(scene.wide.get(c, r).unwrap()))
        .collect();
    let n = patch.len() as f64;
    let mean = patch.iter().sum::<f64>() / n;
    let std = (patch.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let expected = (4.0 / std::f64::consts::PI - 1.0).sqrt();
    assert!(
        (std / mean - expected).abs() < 0.02,
        "std/mean = {}",
        std / mean
    );
}

#[test]
fn shadows_are_darker_than_the_seabed_around_them() {
    let scene = ship();
    let (mut shadow, mut seabed) = ((0.0, 0usize), (0.0, 0usize));
    for (k, (&a, s)) in scene
        .wide
        .samples()
        .iter()
        .zip(scene.shadow.as_raw())
        .enumerate()
    {
        let (col, row) = (k as u32 % scene.wide.width(), k as u32 / scene.wide.width());
        if scene.labels.get_pixel(col, row).0[0] != 0 || col < 300 {
            continue;
        }
        let acc = if *s == 255 { &mut shadow } else { &mut seabed };
        acc.0 += f64::from(a);
        acc.1 += 1;
    }
    assert!(shadow.1 > 20_000, "{} shadow pixels", shadow.1);
    let ratio = (shadow.0 / shadow.1 as f64) / (seabed.0 / seabed.1 as f64);
    // The noise floor is 5 % of the seabed's intensity: about √0.05 ≈ 0.22 in amplitude, less
    // the range gain's trend.
    assert!(ratio < 0.3, "shadow/seabed amplitude ratio {ratio:.3}");
}

#[test]
fn outside_the_fan_is_exactly_zero() {
    let scene = ScenePreset::Body.generate(4).unwrap();
    let Sonar::Fan {
        bins,
        range_resolution_m,
        half_angle_deg,
        pixel_m,
        ..
    } = scene.sonar
    else {
        panic!("the body preset is a fan")
    };
    let (w, h) = scene.image.dimensions();
    let max_range = f64::from(bins) * range_resolution_m;
    let (mut outside, mut inside_zero) = (0, 0);
    for row in 0..h {
        for col in 0..w {
            let x = (f64::from(col) + 0.5 - f64::from(w) / 2.0) * pixel_m;
            let y = (f64::from(h) - f64::from(row) - 0.5) * pixel_m;
            let is_outside =
                x.hypot(y) >= max_range || x.atan2(y).abs() > half_angle_deg.to_radians();
            let a = scene.wide.get(col, row).unwrap();
            if is_outside {
                outside += 1;
                assert_eq!(a, 0.0, "({col}, {row})");
                assert_eq!(scene.image.get_pixel(col, row).0[0], 0);
                assert_eq!(scene.labels.get_pixel(col, row).0[0], 0);
            } else if a == 0.0 {
                inside_zero += 1;
            }
        }
    }
    assert!(outside > (w * h / 4) as usize, "{outside} pixels outside");
    assert_eq!(inside_zero, 0);
}

#[test]
fn bad_configurations_are_errors_that_say_what_is_wrong() {
    let with = |f: &dyn Fn(&mut SceneConfig)| {
        let mut c = ScenePreset::Branch.config();
        f(&mut c);
        match c.generate(1) {
            Err(SceneError::Config(why)) => why,
            other => panic!("expected a config error, got {other:?}"),
        }
    };
    let side_scan = |pings: u32, bins: u32, dr: f64| Sonar::SideScan {
        pings,
        bins,
        slant_resolution_m: dr,
        ping_spacing_m: 0.1,
        altitude_m: 10.0,
    };
    assert!(with(&|c| c.sonar = side_scan(0, 100, 0.1)).contains("ping"));
    assert!(with(&|c| c.sonar = side_scan(10, 0, 0.1)).contains("bin"));
    assert!(with(&|c| c.sonar = side_scan(10, 10, f64::NAN)).contains("range resolution"));
    assert!(with(&|c| c.sonar = side_scan(100_000, 100_000, 0.1)).contains("limit"));
    assert!(with(&|c| c.speckle = Speckle::K { shape: 0.0 }).contains("shape"));
    assert!(
        with(&|c| c.spots = Spots {
            per_megapixel: 1.0,
            max_pixels: 0,
            brightness: [1.0, 2.0]
        })
        .contains("spot")
    );
    assert!(with(&|c| c.seabed.patch_length_m = -1.0).contains("patch length"));
    assert!(with(&|c| c.clip_percentile = 0.0).contains("percentile"));
    assert!(
        with(&|c| c.sonar = Sonar::Fan {
            beams: 8,
            bins: 8,
            range_resolution_m: 0.1,
            half_angle_deg: 95.0,
            altitude_m: 1.0,
            pixel_m: 0.1
        })
        .contains("half angle")
    );
    // A scene with no signal at all cannot be mapped to 8 bits: an error, not a black image.
    let mut dark = ScenePreset::Branch.config();
    dark.seabed.reflectivity = 0.0;
    dark.objects.clear();
    dark.spots.per_megapixel = 0.0;
    dark.receiver.noise_floor = 0.0;
    assert!(matches!(dark.generate(1), Err(SceneError::Image(_))));
}

#[test]
fn a_written_scene_reads_back() {
    let scene = ScenePreset::Body.generate(8).unwrap();
    let dir = std::env::temp_dir().join(format!("sim-world-scene-{}", std::process::id()));
    scene.write(&dir, "body").unwrap();
    let sonar_io::Raster::Gray8(image) = sonar_io::load_raster(dir.join("body.png")).unwrap()
    else {
        panic!("8-bit PNG expected")
    };
    assert_eq!(image, scene.image);
    let sonar_io::Raster::Gray8(labels) =
        sonar_io::load_raster(dir.join("body_labels.png")).unwrap()
    else {
        panic!("8-bit PNG expected")
    };
    assert_eq!(labels, scene.labels);
    let mut reader = csv::Reader::from_path(dir.join("body_parts.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 5);
    for (row, part) in rows.iter().zip(&scene.parts) {
        assert_eq!(&row[1], part.name);
        assert_eq!(
            row[2].parse::<u64>().unwrap(),
            part.footprint.as_ref().unwrap().area
        );
        let x: f64 = row[9].parse().unwrap();
        assert!(x.abs() < 2.0, "{x}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Size, parts, part areas and histogram quantiles of each preset at seed 1.
#[test]
fn preset_summaries() {
    let mut s = String::new();
    for preset in ScenePreset::ALL {
        let scene = if preset == ScenePreset::Ship {
            ship().clone()
        } else {
            preset.generate(1).unwrap()
        };
        let (w, h) = scene.image.dimensions();
        writeln!(s, "{}: {w}×{h} px", preset.name()).unwrap();
        let mut sorted = scene.image.as_raw().clone();
        sorted.sort_unstable();
        let q: Vec<String> = [1, 5, 25, 50, 75, 95, 99]
            .iter()
            .map(|p| format!("p{p}={}", sorted[(sorted.len() - 1) * p / 100]))
            .collect();
        writeln!(s, "  grey quantiles: {}", q.join(" ")).unwrap();
        let shadow = scene.shadow.as_raw().iter().filter(|&&v| v == 255).count();
        writeln!(s, "  shadow: {shadow} px").unwrap();
        for p in &scene.parts {
            let f = p.footprint.as_ref().unwrap();
            let [x, y] = scene
                .sonar
                .pixel_to_ground(f.centroid[0], f.centroid[1])
                .unwrap();
            writeln!(
                s,
                "  part {} {:<14} {:>6} px  centroid ({:.2}, {:.2}) px  ({x:.2}, {y:.2}) m",
                p.id, p.name, f.area, f.centroid[0], f.centroid[1]
            )
            .unwrap();
        }
    }
    insta::assert_snapshot!(s);
}

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any small configuration, sensible or absurd, gives a scene or a clear error: never a
    /// panic, and a scene always has the display's size and consistent parts.
    #[test]
    fn any_small_configuration_gives_a_scene_or_an_error(
        fan in proptest::bool::ANY,
        lines in 1u32..24,
        bins in 1u32..40,
        resolution in prop_oneof![Just(0.0), Just(f64::NAN), 0.01f64..2.0],
        altitude in prop_oneof![Just(-1.0), 0.1f64..30.0],
        half_angle in 1.0f64..89.0,
        spots in 0.0f64..5e4,
        max_pixels in 0u32..50,
        k_shape in prop_oneof![Just(0.0), 0.1f64..10.0],
        object in proptest::option::of((-5.0f64..40.0, -5.0f64..40.0, 0.01f64..10.0, 0.01f64..5.0)),
        seed in 0u64..1000,
    ) {
        let mut config = ScenePreset::Branch.config();
        config.sonar = if fan {
            Sonar::Fan { beams: lines, bins, range_resolution_m: resolution, half_angle_deg: half_angle, altitude_m: altitude, pixel_m: resolution.max(0.05) }
        } else {
            Sonar::SideScan { pings: lines, bins, slant_resolution_m: resolution, ping_spacing_m: 0.1, altitude_m: altitude }
        };
        config.spots = Spots { per_megapixel: spots, max_pixels, brightness: [1.0, 3.0] };
        config.speckle = Speckle::K { shape: k_shape };
        config.objects = object
            .map(|(x, y, size, height)| sim_world::scene::Object {
                name: "thing".into(),
                is_part: true,
                reflectivity: 3.0,
                shapes: vec![sim_world::scene::Shape::Mound { centre: [x, y], half_lengths: [size, size / 2.0], heading_deg: 30.0, height, squareness: 2.0 }],
            })
            .into_iter()
            .collect();
        match config.generate(seed) {
            Ok(scene) => {
                let (w, h) = config.sonar.display_size();
                prop_assert_eq!(scene.image.dimensions(), (w, h));
                prop_assert_eq!(scene.labels.dimensions(), (w, h));
                prop_assert_eq!(scene.parts.len(), config.objects.len());
                prop_assert!(scene.wide.samples().iter().all(|a| a.is_finite() && *a >= 0.0));
            }
            Err(SceneError::Config(why)) => prop_assert!(!why.is_empty()),
            Err(SceneError::Image(_)) => {} // nothing to map to 8 bits (e.g. no signal at all)
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }
}
