//! Canny against `reference/canny/`: an executable numpy statement of MATLAB's
//! `edge(I, 'canny', thresh, sigma)` (spec §6) that sums every convolution in kernel order,
//! as this crate does, so the f64 results must agree bit for bit.

mod common;

use common::digest;
use edge_morph::{
    CannyParams, CannyPrecision, CannyThresholds, Connectivity, FloatImage, Mask, canny,
    canny_smoothed_mask, count_small_components, filter_replicate, gaussian_kernel_2d,
};
use test_fixtures::{csv_value, mask_digests, reference_input as input, reference_inputs};

const PRESETS: [(&str, u64, f64); 3] = [
    ("high_res_sss", 30, 0.33),
    ("low_res_sss", 15, 0.1255),
    ("fls", 40, 0.13),
];

/// The constant input. The reference's edge maps of it are rounding noise (its derivative is
/// ~1e-17 everywhere, normalised to 1); ours are empty by design (see the `canny` docs).
const CONSTANT_INPUT: &str = "syn_const";

/// Inputs the Canny reference covers (it skips the ground-truth masks), less the constant one.
fn canny_inputs() -> Vec<String> {
    reference_inputs()
        .into_iter()
        .filter(|n| !n.ends_with("_mask") && n != CONSTANT_INPUT)
        .collect()
}

#[test]
fn the_constant_input_has_no_edges_where_the_reference_has_noise() {
    let golden = mask_digests("canny");
    let image = input(CONSTANT_INPUT);
    let out = canny(&FloatImage::from_gray(&image), &CannyParams::default()).unwrap();
    assert_eq!(out.edges.count(), 0);
    assert_eq!(
        golden[&(CONSTANT_INPUT.to_string(), "auto".to_string())].count,
        0
    );
    // The reference reports 900 noise edges on the all-true Otsu binary; N_x is 0 either way
    // (one 900-pixel component is not small), so the improved-Otsu rule is unaffected.
    assert_eq!(
        golden[&(CONSTANT_INPUT.to_string(), "edges_high_res_sss".to_string())].count,
        900
    );
    let b = Mask::from_fn(32, 32, |_, _| true);
    let kernel = gaussian_kernel_2d(3, 0.5).unwrap();
    let smoothed = filter_replicate(&FloatImage::from_mask(&b), &kernel).unwrap();
    let edges = canny(
        &smoothed,
        &CannyParams {
            thresholds: CannyThresholds::Scalar(0.33),
            ..Default::default()
        },
    )
    .unwrap()
    .edges;
    assert_eq!(edges.count(), 0);
}

#[test]
fn automatic_canny_matches_the_reference_bit_for_bit() {
    let golden = mask_digests("canny");
    let mut failures = Vec::new();
    for name in canny_inputs() {
        let image = FloatImage::from_gray(&input(&name));
        let out = canny(&image, &CannyParams::default()).unwrap();
        let csv = format!("reference/canny/{name}/auto.csv");
        let low: f64 = csv_value(&csv, &csv_first(&csv), "low").parse().unwrap();
        let high: f64 = csv_value(&csv, &csv_first(&csv), "high").parse().unwrap();
        assert_eq!((out.low, out.high), (low, high), "{name}: thresholds");
        let expected = golden[&(name.clone(), "auto".to_string())];
        if digest(&out.edges) != expected {
            failures.push(format!(
                "{name}: ours {:?}, reference {expected:?}",
                digest(&out.edges)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "edge maps differ:\n{}",
        failures.join("\n")
    );
}

/// The value of the first data row's first column (the auto.csv rows have no key column).
fn csv_first(relative: &str) -> String {
    let mut reader = csv::Reader::from_path(test_fixtures::path(relative)).unwrap();
    reader.records().next().unwrap().unwrap()[0].to_string()
}

#[test]
fn improved_otsu_edge_maps_and_component_counts_match_the_reference() {
    let golden = mask_digests("canny");
    let kernel = gaussian_kernel_2d(3, 0.5).unwrap();
    let mut failures = Vec::new();
    for name in canny_inputs() {
        let image = input(&name);
        let level: f64 = csv_value(
            &format!("reference/canny/{name}/otsu.csv"),
            &csv_first(&format!("reference/canny/{name}/otsu.csv")),
            "level",
        )
        .parse()
        .unwrap();
        let (w, h) = image.dimensions();
        let b = Mask::from_fn(w as usize, h as usize, |x, y| {
            f64::from(image.get_pixel(x as u32, y as u32).0[0]) > level * 255.0
        });
        assert_eq!(
            digest(&b),
            golden[&(name.clone(), "otsu_b".to_string())],
            "{name}: otsu_b"
        );
        let smoothed = filter_replicate(&FloatImage::from_mask(&b), &kernel).unwrap();
        for (preset, x, high) in PRESETS {
            let params = CannyParams {
                thresholds: CannyThresholds::Scalar(high),
                ..Default::default()
            };
            let edges = canny(&smoothed, &params).unwrap().edges;
            let streamed = canny_smoothed_mask(b.view(), &kernel, &params).unwrap();
            assert_eq!(
                streamed.edges, edges,
                "{name}/{preset}: canny_smoothed_mask"
            );
            let expected = golden[&(name.clone(), format!("edges_{preset}"))];
            if digest(&edges) != expected {
                failures.push(format!(
                    "{name}/{preset}: ours {:?}, reference {expected:?}",
                    digest(&edges)
                ));
                continue;
            }
            let nx_csv = format!("reference/canny/{name}/nx.csv");
            let components: usize = csv_value(&nx_csv, preset, "components").parse().unwrap();
            let n_x: usize = csv_value(&nx_csv, preset, "n_x").parse().unwrap();
            let labelled = edge_morph::regions(edges.view(), Connectivity::Eight).len();
            assert_eq!(labelled, components, "{name}/{preset}: components");
            assert_eq!(
                count_small_components(edges.view(), x, Connectivity::Eight),
                n_x,
                "{name}/{preset}: N_x"
            );
        }
    }
    assert!(
        failures.is_empty(),
        "edge maps differ:\n{}",
        failures.join("\n")
    );
}

// Measured: 0 of 4 309 280 pixels differ (all 48 maps identical); the contract is 99.9 %.
#[test]
fn fast_magnitude_agrees_with_the_reference_on_at_least_999_per_mille_of_pixels() {
    let golden = mask_digests("canny");
    let (mut differing, mut total, mut identical_maps) = (0usize, 0usize, 0usize);
    let inputs = canny_inputs();
    for name in &inputs {
        let image = FloatImage::from_gray(&input(name));
        let exact = canny(&image, &CannyParams::default()).unwrap().edges;
        assert_eq!(
            digest(&exact),
            golden[&(name.clone(), "auto".to_string())],
            "{name}"
        );
        let fast_params = CannyParams {
            precision: CannyPrecision::Fast,
            ..Default::default()
        };
        let fast = canny(&image, &fast_params).unwrap().edges;
        let d = exact
            .as_bytes()
            .iter()
            .zip(fast.as_bytes())
            .filter(|(a, b)| a != b)
            .count();
        differing += d;
        total += exact.as_bytes().len();
        identical_maps += usize::from(d == 0);
    }
    eprintln!(
        "fast Canny: {differing} of {total} pixels differ; {identical_maps} of {} maps identical",
        inputs.len()
    );
    assert!(
        differing * 1000 <= total,
        "{differing} of {total} pixels differ"
    );
}
