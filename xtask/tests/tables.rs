//! The reproduced tables on the bundled real data, pinned by a snapshot (timings excluded).
//! A changed snapshot is a changed result: review it, do not accept it blindly.

use xtask::reproduce::{real_inputs, reproduce, tables};

#[test]
fn reproduced_tables_on_real_data() {
    let inputs = real_inputs(&xtask::fixtures_dir()).unwrap();
    assert_eq!(inputs.len(), 11, "Scotsman + 10 mannequin tiles");
    let reports: Vec<_> = inputs.iter().map(|i| reproduce(i).unwrap()).collect();
    // The Scotsman: the reference values of the improved-Otsu rule.
    assert_eq!(reports[0].improved.otsu.level.grey(), 90.0);
    assert_eq!(reports[0].improved.n_x, 404);
    insta::assert_snapshot!("reproduced_tables", tables(&reports));
}

#[test]
fn reproduced_slam_tables() {
    insta::assert_snapshot!(
        "reproduced_slam_tables",
        xtask::reproduce::slam_tables().unwrap()
    );
}
