//! One thinning pass against scikit-image 0.26 `thin(max_num_iter=1)` (fixture made by
//! `fixtures/reference/thin/make_thin_fixtures.py`).

mod common;

use common::digest;
use edge_morph::{MaskView, thin_once};
use test_fixtures::{MaskDigest, path};

#[test]
fn one_thinning_pass_matches_scikit_image() {
    let table = std::fs::read_to_string(path("reference/thin/thin.csv")).unwrap();
    let mut checked = 0;
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let raster = sonar_io::load_raster(path(&format!("reference/{}", f[0]))).unwrap();
        let sonar_io::Raster::Gray8(grey) = raster else {
            panic!("{}: 8-bit mask expected", f[0])
        };
        let thinned = thin_once(MaskView::from_gray(&grey));
        let expected = MaskDigest {
            rows: f[1].parse().unwrap(),
            cols: f[2].parse().unwrap(),
            count: f[3].parse().unwrap(),
            fnv1a64: u64::from_str_radix(f[4], 16).unwrap(),
        };
        assert_eq!(digest(&thinned), expected, "{}", f[0]);
        checked += 1;
    }
    assert_eq!(checked, 7);
}
