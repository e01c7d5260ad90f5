//! Bit-exact agreement with GNU Octave 7.3 / image 2.14 on every reference input:
//! bwareaopen, bridge, imdilate, imfill, regionprops and bwlabel counts (spec §7).

mod common;

use common::digest;
use edge_morph::{
    Connectivity, Mask, Region, area_open, bridge, dilate_square, fill_holes, regions,
};
use test_fixtures::{csv_value, mask_digests, path, reference_input as input, reference_inputs};

/// `bw0 = double(I) > graythresh(I) * 255`, with Octave's own level.
fn octave_bw0(name: &str) -> Mask {
    let image = input(name);
    let level_x255: f64 = csv_value(
        &format!("reference/octave/{name}/thresholds.csv"),
        "otsu",
        "level_x255",
    )
    .parse()
    .unwrap();
    let (w, h) = image.dimensions();
    Mask::from_fn(w as usize, h as usize, |x, y| {
        f64::from(image.get_pixel(x as u32, y as u32).0[0]) > level_x255
    })
}

#[test]
fn morphology_chain_matches_octave_on_every_input() {
    let golden = mask_digests("octave");
    let mut checked = 0;
    let mut failures = Vec::new();
    for name in reference_inputs() {
        let bw0 = octave_bw0(&name);
        let opened_30 = area_open(bw0.view(), 30, Connectivity::Eight);
        let bridged = bridge(opened_30.view());
        let dilated = dilate_square(bridged.view(), 3).unwrap();
        let filled = fill_holes(dilated.view(), Connectivity::Four);
        let ours = [
            ("bw0", bw0.clone()),
            ("open_15", area_open(bw0.view(), 15, Connectivity::Eight)),
            ("open_30", opened_30),
            ("open_40", area_open(bw0.view(), 40, Connectivity::Eight)),
            ("bridge_30", bridged),
            ("dilate_30", dilated),
            ("fill_30", filled),
        ];
        for (step, mask) in &ours {
            let key = (name.clone(), step.to_string());
            let expected = golden
                .get(&key)
                .unwrap_or_else(|| panic!("no golden {key:?}"));
            if digest(mask) != *expected {
                failures.push(format!(
                    "{name}/{step}: ours {:?}, Octave {expected:?}",
                    digest(mask)
                ));
            }
            checked += 1;
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} masks differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert_eq!(checked, 59 * 7);
}

/// One row of `regions_30.csv`.
#[derive(Debug)]
struct OctaveRegion {
    area: u64,
    centroid_x_mean: f64,
    centroid_y_mean: f64,
    bbox: [f64; 4],
    first_pixel_colmajor: u64,
}

fn octave_regions(name: &str) -> Vec<OctaveRegion> {
    let mut reader =
        csv::Reader::from_path(path(&format!("reference/octave/{name}/regions_30.csv"))).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |n: &str| {
        headers
            .iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let (area, cx, cy) = (col("area"), col("centroid_x_mean"), col("centroid_y_mean"));
    let bb = [col("bbox_x"), col("bbox_y"), col("bbox_w"), col("bbox_h")];
    let first = col("first_pixel_colmajor");
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let f = |i: usize| r[i].parse::<f64>().unwrap();
            OctaveRegion {
                area: r[area].parse().unwrap(),
                centroid_x_mean: f(cx),
                centroid_y_mean: f(cy),
                bbox: bb.map(f),
                first_pixel_colmajor: r[first].parse().unwrap(),
            }
        })
        .collect()
}

fn column_major_index(region: &Region, rows: usize) -> u64 {
    let (x, y) = region.first_pixel_column_major;
    (x * rows + y + 1) as u64
}

#[test]
fn regionprops_matches_octave_exactly_on_every_input() {
    let golden = mask_digests("octave");
    let mut total = 0;
    for name in reference_inputs() {
        let fill = &golden[&(name.clone(), "fill_30".to_string())];
        let bw0 = octave_bw0(&name);
        let opened = area_open(bw0.view(), 30, Connectivity::Eight);
        let dilated = dilate_square(bridge(opened.view()).view(), 3).unwrap();
        let filled = fill_holes(dilated.view(), Connectivity::Four);
        assert_eq!(digest(&filled), *fill, "{name}: fill_30 differs");
        let mut ours = regions(filled.view(), Connectivity::Eight);
        // MATLAB orders regions by their first pixel in a column-major scan.
        ours.sort_by_key(|r| column_major_index(r, fill.rows));
        let theirs = octave_regions(&name);
        assert_eq!(ours.len(), theirs.len(), "{name}: region count");
        let count: usize = std::fs::read_to_string(path(&format!(
            "reference/octave/{name}/labels_30_count.txt"
        )))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
        assert_eq!(ours.len(), count, "{name}: bwlabel count");
        for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            let at = format!("{name} region {k}");
            assert_eq!(a.area, b.area, "{at}: area");
            assert_eq!(
                column_major_index(a, fill.rows),
                b.first_pixel_colmajor,
                "{at}: first pixel"
            );
            assert_eq!(
                a.matlab_centroid(),
                (b.centroid_x_mean, b.centroid_y_mean),
                "{at}: centroid"
            );
            assert_eq!(a.matlab_bounding_box(), b.bbox, "{at}: bounding box");
        }
        total += ours.len();
    }
    assert!(total > 59, "regions compared: {total}");
}

#[test]
fn binary_patterns_match_octave_including_8_connected_fill() {
    let golden = mask_digests("octave");
    for name in ["syn_bridge", "syn_holes"] {
        let image = input(name);
        let bw = Mask::above(&image, 127);
        let cases = [
            ("bridge", bridge(bw.view())),
            ("fill", fill_holes(bw.view(), Connectivity::Four)),
            ("fill_conn8", fill_holes(bw.view(), Connectivity::Eight)),
            ("dilate", dilate_square(bw.view(), 3).unwrap()),
        ];
        for (step, mask) in cases {
            let expected = golden[&(name.to_string(), step.to_string())];
            assert_eq!(digest(&mask), expected, "{name}/{step}\nours:\n{mask:?}");
        }
    }
    // The reference README's counts: syn_bridge 23 → 62; syn_holes fill 3424, fill_conn8 2882.
    assert_eq!(
        bridge(Mask::above(&input("syn_bridge"), 127).view()).count(),
        62
    );
    let holes = Mask::above(&input("syn_holes"), 127);
    assert_eq!(fill_holes(holes.view(), Connectivity::Four).count(), 3424);
    assert_eq!(fill_holes(holes.view(), Connectivity::Eight).count(), 2882);
}
