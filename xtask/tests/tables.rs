//! The reproduced tables, pinned by snapshots (timings excluded): on the bundled real data, on
//! the synthetic scenes, and the SLAM tables. A changed snapshot is a changed result: review
//! it, do not accept it blindly.

use xtask::report::{seed_sweep_table, segmentation_tables};
use xtask::reproduce::{InputReport, real_inputs, reproduce, synthetic_inputs};
use xtask::slam::{detected_sets, filter_table, paper_sets, run_set, summary_table};
use xtask::table::{Table, markdown};

#[test]
fn reproduced_tables_on_real_data() {
    let inputs = real_inputs(&xtask::fixtures_dir()).unwrap();
    assert_eq!(inputs.len(), 11, "Scotsman + 10 mannequin tiles");
    let reports: Vec<_> = inputs.iter().map(|i| reproduce(i).unwrap()).collect();
    // The Scotsman: the reference values of the improved-Otsu rule.
    assert_eq!(reports[0].improved.otsu.level.grey(), 90.0);
    assert_eq!(reports[0].improved.small_contours, 404);
    insta::assert_snapshot!(
        "reproduced_tables",
        markdown(&segmentation_tables(&reports))
    );
    // The report's tables run over the synthetic scenes first, then the real data.
    let mut all: Vec<InputReport> = synthetic_inputs(1)
        .unwrap()
        .iter()
        .map(|(i, _)| reproduce(i).unwrap())
        .collect();
    all.extend(reports);
    assert_in_committed_report(&segmentation_tables(&all));
}

#[test]
fn reproduced_tables_on_synthetic_scenes_and_slam() {
    let synthetic = synthetic_inputs(1).unwrap();
    let reports: Vec<InputReport> = synthetic
        .iter()
        .map(|(i, _)| reproduce(i).unwrap())
        .collect();
    // The paper's premise holds on each stand-in: Otsu cuts too low and the rule fires.
    for r in &reports {
        assert!(r.improved.fired, "{}", r.name);
        assert!(r.improved.small_contours > r.improved.limit, "{}", r.name);
    }
    insta::assert_snapshot!(
        "reproduced_synthetic_tables",
        markdown(&segmentation_tables(&reports))
    );
    // The report's comparison over seeds 1–10 (reproduce-paper's SWEEP_SEEDS).
    let more: Vec<Vec<InputReport>> = (2..=10)
        .map(|seed| {
            synthetic_inputs(seed)
                .unwrap()
                .iter()
                .map(|(i, _)| reproduce(i).unwrap())
                .collect()
        })
        .collect();
    let per_seed: Vec<&[InputReport]> = std::iter::once(&reports[..])
        .chain(more.iter().map(Vec::as_slice))
        .collect();
    insta::assert_snapshot!(
        "reproduced_ppv_over_seeds",
        seed_sweep_table(&per_seed).markdown()
    );
    assert_in_committed_report(&[seed_sweep_table(&per_seed)]);
    let (detected, transforms) = detected_sets(&synthetic, &reports).unwrap();
    assert_eq!(transforms.len(), 3);
    let results: Vec<_> = paper_sets()
        .into_iter()
        .chain(detected)
        .map(|s| run_set(s).unwrap())
        .collect();
    let mut tables: Vec<_> = results.iter().map(|r| r.table()).collect();
    tables.push(summary_table(&results, &transforms));
    tables.push(filter_table(&results));
    insta::assert_snapshot!("reproduced_slam_tables", markdown(&tables));
    assert_in_committed_report(&tables);
}

/// The committed report (docs/reproduction.md) holds each of `tables` as computed now: it is
/// current in everything but the timings, which are never compared.
fn assert_in_committed_report(tables: &[Table]) {
    let committed = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/reproduction.md"),
    )
    .expect("docs/reproduction.md is committed");
    for t in tables {
        assert!(
            committed.contains(&t.markdown()),
            "docs/reproduction.md is stale in table `{}`: refresh it with \
             `cargo run --release -p xtask -- reproduce-paper --update-docs`",
            t.title
        );
    }
}
