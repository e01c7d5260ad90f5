//! The improved Otsu on the real Scotsman wreck waterfall (starboard channel), pinned by a
//! snapshot: the reference gives T = 90/255 and N_30 = 404 > 300, so the rule fires.

use seg_otsu::{ImprovedOtsuParams, ImprovedOtsuReport, Preset, improved_otsu};
use std::fmt::Write;
use test_fixtures::path;

fn scotsman() -> image::GrayImage {
    match sonar_io::load_raster(path("reference/inputs/scotsman_stbd.png")).unwrap() {
        sonar_io::Raster::Gray8(g) => g,
        other => panic!("expected 8-bit, got {}", other.sample_type()),
    }
}

fn summary(r: &ImprovedOtsuReport) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "T            = {:.4} ({}/255)",
        r.otsu.level.value(),
        r.otsu.level.grey()
    )
    .unwrap();
    writeln!(
        s,
        "canny        = low {:.4}, high {:.4}",
        r.canny_thresholds.0, r.canny_thresholds.1
    )
    .unwrap();
    writeln!(s, "edge pixels  = {}", r.edges.count()).unwrap();
    writeln!(s, "N_x          = {} (limit {})", r.small_contours, r.limit).unwrap();
    writeln!(s, "fired        = {}", r.fired).unwrap();
    writeln!(
        s,
        "T*           = {:.4} ({}/255)",
        r.refined.value(),
        r.refined.grey()
    )
    .unwrap();
    writeln!(s, "T* original  = {:.4}", r.refined_on_original).unwrap();
    writeln!(
        s,
        "foreground   = {} of {} px",
        r.binary.count(),
        r.binary.width() * r.binary.height()
    )
    .unwrap();
    s
}

#[test]
fn high_resolution_preset_on_the_scotsman_waterfall() {
    let report =
        improved_otsu(&scotsman(), &ImprovedOtsuParams::preset(Preset::HighResSss)).unwrap();
    assert_eq!(report.otsu.level.grey(), 90.0);
    assert_eq!(report.small_contours, 404);
    assert!(report.fired);
    assert!(
        report.refined_on_original > report.otsu.level.value(),
        "T* raises the threshold"
    );
    insta::assert_snapshot!("scotsman_high_res_sss", summary(&report));
}

#[test]
fn ablation_without_the_power_law() {
    let params = ImprovedOtsuParams {
        gamma: 1.0,
        ..ImprovedOtsuParams::preset(Preset::HighResSss)
    };
    let report = improved_otsu(&scotsman(), &params).unwrap();
    assert!(report.fired);
    // With γ = 1, J = I and T* on both scales coincide.
    assert_eq!(report.refined.value(), report.refined_on_original);
    insta::assert_snapshot!("scotsman_high_res_sss_gamma_1", summary(&report));
}
