//! The architecture invariants of docs/ARCHITECTURE.md, checked on the manifests: a dependency
//! that breaks one fails here, not in a review.

use serde_json::Value;
use std::collections::BTreeMap;
use std::process::Command;

/// Each workspace crate's dependencies (normal and build; dev-dependencies only when
/// `with_dev`), from `cargo metadata`.
fn dependencies(with_dev: bool) -> BTreeMap<String, Vec<String>> {
    dependencies_where(|d| with_dev || d["kind"].as_str() != Some("dev"))
}

/// Each workspace crate's dependencies that `keep` accepts (given `cargo metadata`'s entry).
fn dependencies_where(keep: impl Fn(&Value) -> bool) -> BTreeMap<String, Vec<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--no-deps",
            "--offline",
            "--format-version",
            "1",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    meta["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .expect("dependencies")
                .iter()
                .filter(|d| keep(d))
                .map(|d| d["name"].as_str().expect("name").to_string())
                .collect();
            (p["name"].as_str().expect("name").to_string(), deps)
        })
        .collect()
}

/// The edges `from → to` that exist, for `from` and `to` matching the given names.
fn edges(deps: &BTreeMap<String, Vec<String>>, from: &[&str], to: &[&str]) -> Vec<String> {
    deps.iter()
        .filter(|(name, _)| from.contains(&name.as_str()))
        .flat_map(|(name, ds)| {
            ds.iter()
                .filter(|d| to.contains(&d.as_str()))
                .map(move |d| format!("{name} → {d}"))
        })
        .collect()
}

const SEGMENTATION: &[&str] = &["seg-otsu", "seg-baselines", "edge-morph"];

#[test]
fn sonar_io_knows_no_thresholds() {
    let deps = dependencies(false);
    let to: Vec<&str> = SEGMENTATION
        .iter()
        .copied()
        .chain(["sonar-detect"])
        .collect();
    assert_eq!(edges(&deps, &["sonar-io"], &to), Vec::<String>::new());
}

#[test]
fn the_filter_knows_no_pixels() {
    let deps = dependencies(false);
    let found = edges(
        &deps,
        &["aekf-slam", "fastslam"],
        &["image", "imageproc", "sonar-io"],
    );
    assert_eq!(found, Vec::<String>::new());
}

#[test]
fn segmentation_knows_no_slam_or_simulation() {
    let deps = dependencies(false);
    let found = edges(&deps, SEGMENTATION, &["aekf-slam", "fastslam", "sim-world"]);
    assert_eq!(found, Vec::<String>::new());
}

#[test]
fn nothing_depends_on_the_cli_or_xtask() {
    let deps = dependencies(true);
    let all: Vec<&str> = deps.keys().map(String::as_str).collect();
    assert_eq!(
        edges(&deps, &all, &["sonar-cli", "xtask"]),
        Vec::<String>::new()
    );
}

/// A library may offer its flags behind an optional feature (`sonar-detect`'s `clap`), which
/// only the command lines turn on: no library pulls clap into its users' builds.
#[test]
fn only_the_command_lines_know_clap() {
    let required = dependencies_where(|d| d["optional"].as_bool() != Some(true));
    let libraries: Vec<&str> = required
        .keys()
        .map(String::as_str)
        .filter(|n| !["sonar-cli", "xtask"].contains(n))
        .collect();
    assert_eq!(
        edges(&required, &libraries, &["clap"]),
        Vec::<String>::new()
    );
    let turning_clap_on = dependencies_where(|d| {
        d["features"]
            .as_array()
            .is_some_and(|f| f.iter().any(|f| f == "clap"))
    });
    let all: Vec<&str> = turning_clap_on.keys().map(String::as_str).collect();
    assert_eq!(
        edges(&turning_clap_on, &libraries, &all),
        Vec::<String>::new()
    );
}

#[test]
fn the_checks_see_the_whole_workspace() {
    let deps = dependencies(true);
    for name in [
        "sonar-io",
        "sonar-detect",
        "aekf-slam",
        "fastslam",
        "sonar-cli",
        "xtask",
    ] {
        assert!(
            deps.contains_key(name),
            "{name} missing from {:?}",
            deps.keys()
        );
    }
    // The checks could fail: the CLI does depend on the detector.
    assert_eq!(
        edges(&deps, &["sonar-cli"], &["sonar-detect"]),
        vec!["sonar-cli → sonar-detect"]
    );
}
