//! The size-free firing rule (issue 19): the same scene, rendered at 0.25×, 0.5×, 1× and 2×
//! its resolution, fires the same way, where the paper's fixed count does not.

use sim_world::scene::ScenePreset;
use sonar_detect::{Detector, Method, Preset};

const SCALES: [f64; 4] = [0.25, 0.5, 1.0, 2.0];
const SCENES: [(ScenePreset, Preset); 3] = [
    (ScenePreset::Ship, Preset::HighResSss),
    (ScenePreset::Branch, Preset::LowResSss),
    (ScenePreset::Body, Preset::Fls),
];

/// `(scale, N_x, limit, fired)` of `method` on `scene` rendered at each scale.
fn decisions(scene: ScenePreset, preset: Preset, method: Method) -> Vec<(f64, usize, usize, bool)> {
    SCALES
        .iter()
        .map(|&scale| {
            let mut config = scene.config();
            config.sonar = config.sonar.at_resolution(scale);
            let image = config.generate(1).unwrap().image;
            let rule = Detector::new(method, preset)
                .segment(&image)
                .unwrap()
                .rule
                .unwrap();
            (scale, rule.small_contours, rule.limit, rule.fired)
        })
        .collect()
}

#[test]
fn the_size_free_rule_decides_the_same_at_every_resolution() {
    for (scene, preset) in SCENES {
        let d = decisions(scene, preset, Method::SizeFreeOtsu);
        assert!(
            d.iter().all(|&(.., fired)| fired),
            "{}: {d:?}",
            scene.name()
        );
        // Not by a hair: N_x stays at least 1.5 times the limit at every scale.
        for &(scale, n_x, limit, _) in &d {
            assert!(
                n_x as f64 >= 1.5 * limit as f64,
                "{} at {scale}×: N_x {n_x}, limit {limit}",
                scene.name()
            );
        }
    }
}

#[test]
fn the_papers_fixed_count_changes_its_decision_with_the_resolution() {
    for (scene, preset) in SCENES {
        let d = decisions(scene, preset, Method::ImprovedOtsu);
        // It fires at 1× (where its limits were set) but not at a quarter of the resolution.
        let fired = |scale: f64| d.iter().find(|e| e.0 == scale).unwrap().3;
        assert!(fired(1.0) && !fired(0.25), "{}: {d:?}", scene.name());
    }
}
