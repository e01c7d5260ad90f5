//! `xtask evaluate` on the bundled SDVDs mannequin tiles, pinned by a snapshot, and its bad
//! inputs: one error naming the file, before anything is scored.

use std::path::{Path, PathBuf};
use xtask::evaluate::{evaluate, evaluate_rows, load, read_rows};

/// A fresh folder pair `images/`, `masks/` under the test's temporary directory.
fn folders(name: &str) -> (PathBuf, PathBuf) {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    let (images, masks) = (root.join("images"), root.join("masks"));
    std::fs::create_dir_all(&images).unwrap();
    std::fs::create_dir_all(&masks).unwrap();
    (images, masks)
}

/// The ten SDVDs tiles of `fixtures/reference/inputs`, copied as images and `_mask` masks.
fn sdvds_tiles(name: &str) -> (PathBuf, PathBuf) {
    let (images, masks) = folders(name);
    let dir = xtask::fixtures_dir().join("reference/inputs");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        if let Some(tile) = file.strip_prefix("sdvds_") {
            let to = if tile.ends_with("_mask.png") {
                &masks
            } else {
                &images
            };
            std::fs::copy(&path, to.join(tile)).unwrap();
        }
    }
    (images, masks)
}

#[test]
fn the_mannequin_tiles_scored_side_by_side() {
    let (images, masks) = sdvds_tiles("evaluate-sdvds");
    let inputs = load(&images, &masks, None, &[]).unwrap();
    assert_eq!(inputs.len(), 10);
    assert!(
        inputs.iter().all(|i| i.parts.len() == 1),
        "one mannequin per tile"
    );
    let methods = ["improved-otsu", "max-entropy", "otsu"].map(|m| m.parse().unwrap());
    // Every run scores the tiles with the low-resolution preset, the method's settings
    // replaced by `overrides`.
    let score = |overrides, methods: &[sonar_detect::Method]| {
        let settings = xtask::evaluate::Settings {
            overrides,
            ..Default::default()
        };
        evaluate(&inputs, "low-res-sss".parse().unwrap(), settings, methods).unwrap()
    };
    let scores = score(Default::default(), &methods);
    // The same counts as reproduce-paper's "all 10 mannequin tiles" rows (docs/reproduction.md).
    assert_eq!(scores.summary.rows[0][2..6], ["7", "3", "41", "23"]);
    assert_eq!(scores.summary.rows[1][2..6], ["9", "1", "45", "17"]);
    assert_eq!(scores.per_image.rows.len(), 30);
    insta::assert_snapshot!("evaluation_sdvds", scores.summary.markdown());
    // How far the ten tiles vouch for others: each method's intervals, and how often a
    // resample meets issue 19's side-scan target.
    let target = xtask::bootstrap::Target {
        ppv: 0.30,
        recall: 0.90,
    };
    insta::assert_snapshot!(
        "bootstrap_sdvds",
        scores.bootstrap(2000, 1, Some(target), None).markdown()
    );
    // Against maximum entropy on the same draws: it finds more mannequins than Otsu and the
    // improved Otsu with about as many false alarms, so neither is at least it in most
    // resamples; the reference's own row has nothing to compare.
    let against = scores.bootstrap(2000, 1, Some(target), Some("max-entropy"));
    assert_eq!(against.rows[1][7..], ["—", "—"]);
    let share = |row: usize| {
        against.rows[row][7]
            .trim_end_matches(" %")
            .parse::<f64>()
            .unwrap()
    };
    assert!(share(0) < 20.0 && share(2) < 5.0, "{:?}", against.rows);
    // Rejecting regions with a local contrast below 1 keeps every true positive and drops
    // more than half the false ones (docs/DETECTION.md's ablation).
    let contrasted = score(
        sonar_detect::Overrides {
            min_contrast: Some(1.0),
            ..Default::default()
        },
        &methods,
    );
    for (plain, filtered) in scores.summary.rows.iter().zip(&contrasted.summary.rows) {
        assert_eq!(plain[2], filtered[2], "{}: true positives kept", plain[0]);
        let (before, after): (u32, u32) = (plain[4].parse().unwrap(), filtered[4].parse().unwrap());
        assert!(after * 2 < before, "{}: FP {before} → {after}", plain[0]);
    }
    // The default merges the fragments of one echo: every target stays, and 10 of the 18 false
    // alarms are merged into another detection, 8 of them across a gap of seabed that only
    // the regions' reach of 3 bridges, 4 only at 3 rather than 2 (docs/DETECTION.md, "One
    // landmark per echo" and "A longer reach on side-scan"). It segments
    // each tile's data without its padding: on the whole tiles, the one that is 244 rows of
    // padding under 12 of data loses its mannequin ("No-data padding"). And it drops lines one
    // pixel thick: one tile's nadir line ("Lines one pixel thick").
    let recommended = ["recommended".parse().unwrap()];
    let counts = |overrides| score(overrides, &recommended).summary.rows[0][2..5].to_vec();
    assert_eq!(counts(Default::default()), ["10", "0", "8"]);
    let unmerged = sonar_detect::Overrides {
        merge_fraction: Some(None),
        ..Default::default()
    };
    assert_eq!(counts(unmerged), ["10", "0", "18"]);
    let unreaching = sonar_detect::Overrides {
        merge_reach: Some(0),
        ..Default::default()
    };
    assert_eq!(counts(unreaching), ["10", "0", "16"]);
    let reach_of_2 = sonar_detect::Overrides {
        merge_reach: Some(sonar_detect::DEFAULT_MERGE_REACH),
        ..Default::default()
    };
    assert_eq!(counts(reach_of_2), ["10", "0", "12"]);
    let whole = sonar_detect::Overrides {
        crop_padding: Some(false),
        ..Default::default()
    };
    assert_eq!(counts(whole), ["9", "1", "8"]);
    let any_thickness = sonar_detect::Overrides {
        min_thickness: Some(1),
        ..Default::default()
    };
    assert_eq!(counts(any_thickness), ["10", "0", "9"]);
}

/// A detections CSV of `rows` (each `file,centroid_x,centroid_y,landmark,method`) at `path`.
fn write_rows(path: &Path, rows: &[String]) {
    let mut text = String::from("file,centroid_x,centroid_y,landmark,method\n");
    for row in rows {
        text.push_str(row);
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn rows_of_detections_score_as_the_detector_does() {
    let (images, masks) = sdvds_tiles("evaluate-rows");
    let inputs = load(&images, &masks, None, &[]).unwrap();
    let preset: sonar_detect::Preset = "low-res-sss".parse().unwrap();
    let methods = ["recommended", "max-entropy"].map(|m| m.parse().unwrap());
    let scored = evaluate(&inputs, preset, Default::default(), &methods).unwrap();
    // Each tile's detections as `detect` reports them, listed bottom row first: the count
    // must not depend on the rows' order.
    let mut rows = Vec::new();
    for method in methods {
        let detector = sonar_detect::Detector::new(method, preset);
        for input in &inputs {
            let found = detector
                .detect_image(
                    &images.join(&input.name),
                    sonar_detect::Source::Image,
                    input.image.clone(),
                )
                .unwrap();
            for d in found.detections.iter().rev() {
                let (x, y) = d.region.centroid();
                rows.push(format!(
                    "dir/{},{x},{y},{},{method}",
                    input.name, d.landmark
                ));
            }
        }
    }
    let csv = images.parent().unwrap().join("rows.csv");
    write_rows(&csv, &rows);
    let from_rows = evaluate_rows(&inputs, read_rows(&csv, &inputs).unwrap()).unwrap();
    assert_eq!(from_rows.summary.rows.len(), 2);
    for (mine, theirs) in from_rows.summary.rows.iter().zip(&scored.summary.rows) {
        assert_eq!(mine[0], theirs[0]);
        // TP, FN and FP; TN differs, since merged fragments are rows (not detected).
        assert_eq!(mine[2..5], theirs[2..5], "{}", mine[0]);
    }
    assert_eq!(from_rows.summary.rows[0][2..5], ["10", "0", "8"]);
    // An image without rows has no detections: its mannequin is a false negative.
    let first = &inputs[0].name;
    let others: Vec<String> = rows
        .iter()
        .filter(|r| !r.starts_with(&format!("dir/{first},")))
        .cloned()
        .collect();
    write_rows(&csv, &others);
    let fewer = evaluate_rows(&inputs, read_rows(&csv, &inputs).unwrap()).unwrap();
    assert_eq!(fewer.summary.rows[0][2..4], ["9", "1"]);
    // Rows made for other images are refused, not cut short.
    let elsewhere = xtask::evaluate::Rows {
        label: "other".into(),
        images: vec![Vec::new(); 3],
    };
    let e = evaluate_rows(&inputs, vec![elsewhere]).err().unwrap();
    assert!(
        e.to_string().contains("3 lists of centroids for 10 images"),
        "{e}"
    );
    // Bad rows: one error naming the file and the line.
    let bad = |rows: &[&str], needle: &str| {
        let rows: Vec<String> = rows.iter().map(|r| r.to_string()).collect();
        write_rows(&csv, &rows);
        let e = read_rows(&csv, &inputs).err().expect("refused").to_string();
        assert!(
            e.starts_with(csv.to_str().unwrap()) && e.contains(needle),
            "{e}"
        );
    };
    let tile = |rest: &str| format!("{first},{rest}");
    bad(
        &["elsewhere.png,1,1,true,m"],
        "line 2: \"elsewhere.png\" is not one of the images",
    );
    bad(
        &[&tile("1,1,true,m"), &tile("x,1,true,m")],
        "line 3: centroid_x \"x\" is not a number",
    );
    bad(
        &[&tile("1,256,true,m")],
        "centroid_y 256 lies off the 256 x 256 image",
    );
    bad(&[&tile("NaN,1,true,m")], "centroid_x NaN lies off");
    bad(
        &[&tile("1,1,yes,m")],
        "landmark \"yes\" is neither true nor false",
    );
    std::fs::write(
        &csv,
        format!("file,source,centroid_x,centroid_y,landmark\n{first},frame 3,1,1,true\n"),
    )
    .unwrap();
    let e = read_rows(&csv, &inputs).err().unwrap().to_string();
    assert!(e.contains("line 2: source \"frame 3\""), "{e}");
    std::fs::write(&csv, "file,centroid_x,landmark\n").unwrap();
    let e = read_rows(&csv, &inputs).err().unwrap().to_string();
    assert!(e.contains("no column \"centroid_y\""), "{e}");
}

fn error_of(images: &Path, masks: &Path) -> String {
    match load(images, masks, None, &[]) {
        Ok(_) => panic!("loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_inputs_are_one_line_naming_the_file() {
    let (images, masks) = sdvds_tiles("evaluate-bad");
    let first = std::fs::read_dir(&masks)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    // A missing mask.
    let kept = first.with_extension("kept");
    std::fs::rename(&first, &kept).unwrap();
    let e = error_of(&images, &masks);
    let stem = first
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap()
        .trim_end_matches("_mask")
        .to_string();
    assert!(e.contains(&stem) && e.contains("no mask"), "{e}");
    // A mask of another size.
    image::GrayImage::new(5, 5).save(&first).unwrap();
    let e = error_of(&images, &masks);
    assert!(
        e.contains(first.to_str().unwrap()) && e.contains("mask is 5 x 5"),
        "{e}"
    );
    // A colour mask with pixels that are not grey (a grey one saved as RGB is fine).
    image::RgbImage::from_pixel(256, 256, image::Rgb([0, 0, 0]))
        .save(&first)
        .unwrap();
    assert!(load(&images, &masks, None, &[]).is_ok());
    image::RgbImage::from_pixel(256, 256, image::Rgb([200, 0, 0]))
        .save(&first)
        .unwrap();
    let e = error_of(&images, &masks);
    assert!(
        e.contains(first.to_str().unwrap()) && e.contains("8-bit grey"),
        "{e}"
    );
    // No images at all.
    let (empty, _) = folders("evaluate-empty");
    assert!(error_of(&empty, &masks).contains("no images"));
    std::fs::rename(&kept, &first).unwrap();
}

#[test]
fn a_mask_may_share_its_images_format() {
    // As SDVDs' negative tiles do: `NAME.jpg` in images/, `NAME.jpg` in masks/.
    let (images, masks) = folders("evaluate-same-format");
    let tile = image::GrayImage::from_fn(32, 32, |x, y| image::Luma([(x * 7 + y * 3) as u8]));
    tile.save(images.join("tile.pgm")).unwrap();
    image::GrayImage::new(32, 32)
        .save(masks.join("tile.pgm"))
        .unwrap();
    let inputs = load(&images, &masks, None, &[]).unwrap();
    assert_eq!((inputs.len(), inputs[0].parts.len()), (1, 0));
    // A PNG mask of the same name comes first.
    let mut one_part = image::GrayImage::new(32, 32);
    one_part.put_pixel(3, 3, image::Luma([255]));
    one_part.save(masks.join("tile.png")).unwrap();
    assert_eq!(load(&images, &masks, None, &[]).unwrap()[0].parts.len(), 1);
}

#[test]
fn a_comparison_against_a_method_not_scored_is_refused_before_anything_is_written() {
    let (images, masks) = folders("evaluate-against");
    let out = images.parent().unwrap().join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("evaluate")
        .arg("--images")
        .arg(&images)
        .arg("--masks")
        .arg(&masks)
        .args(["--preset", "low-res-sss", "--method", "recommended"])
        .args(["--bootstrap", "10", "--against", "max-entropy", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("--against max-entropy") && stderr.contains("--method max-entropy"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
}
