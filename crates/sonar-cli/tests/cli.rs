//! The `sonar-landmarks` binary end to end on the bundled real data, and its messages.

use std::path::Path;
use std::process::{Command, Output};
use test_fixtures::path;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn p(relative: &str) -> String {
    path(relative).display().to_string()
}

/// Rows of the JSON output.
fn json_rows(o: &Output) -> Vec<serde_json::Value> {
    serde_json::from_slice::<Vec<serde_json::Value>>(&o.stdout)
        .unwrap_or_else(|e| panic!("JSON: {e}\n{}", stderr(o)))
}

#[test]
fn scotsman_wreck_largest_region_holds_the_labelled_hit() {
    let o = run(&[
        "detect",
        &p("xtf/scotsman-iver2.xtf"),
        "--channel",
        "starboard",
        "--preset",
        "high-res-sss",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_rows(&o);
    let largest = rows
        .iter()
        .max_by_key(|r| r["area"].as_u64().unwrap())
        .unwrap();
    let (x0, y0) = (
        largest["bbox_x"].as_f64().unwrap(),
        largest["bbox_y"].as_f64().unwrap(),
    );
    let (w, h) = (
        largest["bbox_w"].as_f64().unwrap(),
        largest["bbox_h"].as_f64().unwrap(),
    );
    // OpenSidescan's hit: channel 1 (starboard), sample 138, ping 281.
    assert!(
        (x0..x0 + w).contains(&138.0) && (y0..y0 + h).contains(&281.0),
        "{largest}"
    );
    // On the wreck: the rough hull box of SOURCES.md, samples 150–450, pings 165–390.
    let (cx, cy) = (
        largest["centroid_x"].as_f64().unwrap(),
        largest["centroid_y"].as_f64().unwrap(),
    );
    assert!(
        (150.0..=450.0).contains(&cx) && (165.0..=390.0).contains(&cy),
        "centroid ({cx}, {cy})"
    );
    // Georeferenced near the survey (48.4457 N, 68.8281 W), starboard of the track.
    assert!((largest["latitude"].as_f64().unwrap() - 48.4457).abs() < 0.001);
    assert!((largest["longitude"].as_f64().unwrap() + 68.8281).abs() < 0.001);
    assert!(largest["across_track_m"].as_f64().unwrap() > 0.0);
    assert_eq!(largest["source"], "starboard");
    // Its size on the seabed: the hull box spans about 225 pings at about 0.12 m a ping along
    // track, and 300 slant samples of 2.93 cm across it.
    let along = largest["cross_range_extent_m"].as_f64().unwrap();
    let across = largest["range_extent_m"].as_f64().unwrap();
    assert!((20.0..=35.0).contains(&along), "{along} m along track");
    assert!((5.0..=15.0).contains(&across), "{across} m across track");
}

#[test]
fn mannequin_tiles_ppv_and_recall() {
    let dir = path("reference/inputs");
    let tiles: Vec<String> = {
        let mut t: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|q| {
                let n = q.file_name().unwrap().to_str().unwrap();
                n.starts_with("sdvds_") && !n.ends_with("_mask.png")
            })
            .map(|q| q.display().to_string())
            .collect();
        t.sort();
        t
    };
    assert_eq!(tiles.len(), 10);
    let mut args = vec!["detect", "--preset", "low-res-sss", "--json"];
    args.extend(tiles.iter().map(String::as_str));
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_rows(&o);
    let mut table =
        String::from("| tile | landmarks | on target | PPV | recall |\n|---|---|---|---|---|\n");
    for tile in &tiles {
        let mask_path = tile.replace(".png", "_mask.png");
        let sonar_io::Raster::Gray8(mask) = sonar_io::load_raster(&mask_path).unwrap() else {
            panic!("8-bit mask")
        };
        let on_mask = |r: &serde_json::Value| {
            let (x, y) = (
                r["centroid_x"].as_f64().unwrap().round() as u32,
                r["centroid_y"].as_f64().unwrap().round() as u32,
            );
            mask.get_pixel(x.min(mask.width() - 1), y.min(mask.height() - 1))
                .0[0]
                > 0
        };
        let landmarks: Vec<&serde_json::Value> = rows
            .iter()
            .filter(|r| r["file"] == tile.as_str() && r["landmark"] == true)
            .collect();
        let hits = landmarks.iter().filter(|r| on_mask(r)).count();
        let ppv = if landmarks.is_empty() {
            "—".to_string()
        } else {
            format!("{:.2}", hits as f64 / landmarks.len() as f64)
        };
        let name = Path::new(tile)
            .file_stem()
            .unwrap()
            .to_str()
            .unwrap()
            .trim_start_matches("sdvds_");
        table.push_str(&format!(
            "| {name} | {} | {hits} | {ppv} | {} |\n",
            landmarks.len(),
            u8::from(hits > 0)
        ));
    }
    insta::assert_snapshot!("mannequin_tiles", table);
}

/// Spec §8 counts the first centroid on a part; a reader who takes rows in order must meet an
/// image's landmarks before its rejected regions, or a fragment listed above its echo's
/// landmark would take the hit.
#[test]
fn each_image_lists_its_landmarks_before_its_rejected_regions() {
    let dir = path("reference/inputs");
    let mut args = vec![
        "detect".to_string(),
        "--preset".into(),
        "low-res-sss".into(),
        "--json".into(),
    ];
    for entry in std::fs::read_dir(&dir).unwrap() {
        let tile = entry.unwrap().path();
        let name = tile.file_name().unwrap().to_str().unwrap();
        if name.starts_with("sdvds_") && !name.ends_with("_mask.png") {
            args.push(tile.display().to_string());
        }
    }
    let o = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_rows(&o);
    let top = |r: &serde_json::Value| r["bbox_y"].as_u64().unwrap();
    let mut reordered = 0;
    for tile in &args[4..] {
        let of_tile: Vec<&serde_json::Value> =
            rows.iter().filter(|r| r["file"] == tile.as_str()).collect();
        let first_rejected = of_tile.iter().position(|r| r["landmark"] == false);
        if let Some(i) = first_rejected {
            assert!(
                of_tile[i..].iter().all(|r| r["landmark"] == false),
                "{tile}: a landmark after a rejected region"
            );
        }
        let (landmarks, rejected) = of_tile.split_at(first_rejected.unwrap_or(of_tile.len()));
        if rejected
            .iter()
            .any(|r| landmarks.iter().any(|l| top(r) < top(l)))
        {
            reordered += 1;
        }
    }
    assert!(
        reordered > 0,
        "no tile has a rejected region above a landmark: the order is not exercised"
    );
}

#[test]
fn detect_writes_csv_and_overlays() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-overlays");
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "detect",
        &p("sdvds/tile.png"),
        "--method",
        "max-entropy",
        "--overlay",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert!(csv.starts_with("file,source,area,centroid_x,centroid_y,bbox_x,bbox_y,bbox_w,bbox_h,landmark,water_column,contrast,level,method,preset,x,t,n_x,limit,fired,t_star_j,t_star,gamma,ping,across_track_m,latitude,longitude,range_extent_m,cross_range_extent_m\n"), "{csv}");
    assert!(csv.lines().count() > 1);
    assert!(out.join("tile_image.png").exists());
    assert!(
        stderr(&o).contains("1 inputs"),
        "summary line: {}",
        stderr(&o)
    );
}

#[test]
fn the_default_reports_the_contrast_it_judged_by() {
    let tile = p("sdvds/tile.png");
    let rows = json_rows(&run(&[
        "detect",
        &tile,
        "--preset",
        "low-res-sss",
        "--json",
    ]));
    assert!(rows.iter().any(|r| r["landmark"] == true), "{rows:?}");
    for r in &rows {
        let contrast = r["contrast"].as_f64().unwrap();
        // A region below the default's contrast floor of 1 is clutter, never a landmark.
        assert!(contrast >= 1.0 || r["landmark"] == false, "{r}");
    }
    let plain = json_rows(&run(&[
        "detect",
        &tile,
        "--method",
        "max-entropy",
        "--json",
    ]));
    assert!(!plain.is_empty() && plain.iter().all(|r| r["contrast"].is_null()));
}

#[test]
fn detect_aris_frames_and_every_method_runs() {
    let o = run(&[
        "detect",
        &p("aris/sample.aris"),
        "--frame",
        "2",
        "--preset",
        "fls",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(json_rows(&o).iter().all(|r| r["source"] == "frame 2"));
    // Sizes in metres: the sample spacing is 14 µs × 1435.9 m/s / 2 = 1.0051 cm.
    let aris = p("aris/sample.aris");
    let frame_1 = |extra: &[&str]| {
        let base = [
            "detect",
            &aris,
            "--frame",
            "1",
            "--method",
            "max-entropy",
            "--json",
        ];
        json_rows(&run(&[&base[..], extra].concat()))
    };
    let rows = frame_1(&[]);
    assert!(!rows.is_empty());
    for r in &rows {
        let rows_m = r["bbox_h"].as_f64().unwrap() * 14e-6 * 1435.9 / 2.0;
        let range = r["range_extent_m"].as_f64().unwrap();
        assert!((range - rows_m).abs() < 1e-3 * rows_m, "{r}");
        assert!(r["cross_range_extent_m"].as_f64().unwrap() > 0.0, "{r}");
    }
    // --max-size-m drops the regions larger than it.
    let small = frame_1(&["--max-size-m", "5"]);
    assert_eq!(small.len(), rows.len());
    let bbox = |r: &serde_json::Value| {
        ["bbox_x", "bbox_y", "bbox_w", "bbox_h"].map(|k| r[k].as_u64().unwrap())
    };
    for s in &small {
        let r = rows
            .iter()
            .find(|r| bbox(r) == bbox(s))
            .expect("the same region");
        let fits = r["range_extent_m"].as_f64().unwrap() <= 5.0
            && r["cross_range_extent_m"].as_f64().unwrap() <= 5.0;
        assert_eq!(
            s["landmark"],
            r["landmark"].as_bool().unwrap() && fits,
            "{s}"
        );
    }
    assert!(
        rows.iter()
            .zip(&small)
            .any(|(r, s)| r["landmark"] != s["landmark"])
    );
    for method in [
        "otsu",
        "local",
        "iterative",
        "isodata",
        "li",
        "yen",
        "triangle",
        "mean",
        "moments",
        "intermeans",
        "sauvola",
        "niblack",
    ] {
        let o = run(&["detect", &p("nksid/cylinder_183.jpg"), "--method", method]);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
    }
    let o = run(&[
        "detect",
        &p("xtf/scotsman-iver2.xtf"),
        "--slant-correct",
        "--channel",
        "port",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        json_rows(&o)
            .iter()
            .all(|r| r["across_track_m"].as_f64().unwrap() <= 0.0),
        "port is to the left"
    );
}

/// An Oculus ping: read as a forward-looking frame with the `fls` preset by default, its
/// regions sized from the ping's range resolution and bearings, described and drawn.
#[test]
fn oculus_pings_are_detected_sized_described_and_drawn() {
    let pings = p("oculus/one_ping_8bit.raw");
    let o = run(&["detect", &pings, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_rows(&o);
    assert!(!rows.is_empty());
    assert!(
        rows.iter()
            .all(|r| r["source"] == "frame 0" && r["preset"] == "fls")
    );
    // 0.0028422 m a row; 256 beams over 60°.
    let (step, beam) = (0.002_842_188_971_079_431_5, 60f64.to_radians() / 255.0);
    let sized = json_rows(&run(&[
        "detect",
        &pings,
        "--method",
        "max-entropy",
        "--json",
    ]));
    assert!(!sized.is_empty());
    for r in &sized {
        let f = |key: &str| r[key].as_f64().unwrap();
        let range = f("bbox_h") * step;
        assert!((f("range_extent_m") - range).abs() < 1e-9 * range, "{r}");
        let across = f("bbox_w") * beam * f("centroid_y") * step;
        assert!(
            (f("cross_range_extent_m") - across).abs() < 1e-9 * across,
            "{r}"
        );
    }
    let text = stdout(&run(&["inspect", &pings]));
    for needle in [
        "Format: Oculus",
        "Pings: 1",
        "Ping ids: 415323 to 415323",
        "256 × 703, bearings -30.00° to 30.00°",
        "Range 2 m (mode 2)",
        "sound speed 1490.7 m/s",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let picture = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("oculus_ping.png");
    let o = run(&["waterfall", &pings, "-o", picture.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sonar_io::Raster::Gray8(img) = sonar_io::load_raster(&picture).unwrap() else {
        panic!()
    };
    assert_eq!(img.dimensions(), (600, 597), "a fan of ±30° over 2 m");
}

#[test]
fn inspect_describes_recordings() {
    let o = run(&["inspect", &p("xtf/scotsman-iver2.xtf")]);
    assert!(o.status.success());
    let text = stdout(&o);
    for needle in [
        "Format: XTF",
        "Side-scan pings: 461",
        "2013-09-10 21:13:08.000 to 2013-09-10 21:14:00.230",
        "Navigation extent: lat 48.44",
        "type 0: 461",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let text = stdout(&run(&["inspect", &p("xtf/0009_150708_R2Testing_0001.xtf")]));
    assert!(
        text.contains("type 3: 1203")
            && text.contains("type 65: 923")
            && text.contains("923 skipped"),
        "{text}"
    );
    let text = stdout(&run(&["inspect", &p("aris/sample.aris")]));
    assert!(
        text.contains("Frames: 6") && text.contains("48 × 2000"),
        "{text}"
    );
    let text = stdout(&run(&["inspect", &p("synthetic/float32.tif")]));
    assert!(text.contains("37 × 23 pixels, f32"), "{text}");
}

#[test]
fn waterfall_writes_pictures() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let out = dir.join("scotsman_waterfall.png");
    let o = run(&[
        "waterfall",
        &p("xtf/scotsman-iver2.xtf"),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sonar_io::Raster::Gray8(img) = sonar_io::load_raster(&out).unwrap() else {
        panic!()
    };
    assert_eq!(img.dimensions(), (2048, 461), "port | starboard");
    let fan = dir.join("aris_fan.png");
    assert!(
        run(&[
            "waterfall",
            &p("aris/sample.aris"),
            "--output",
            fan.to_str().unwrap(),
            "--frame",
            "5"
        ])
        .status
        .success()
    );
    let o = run(&[
        "waterfall",
        &p("aris/sample.aris"),
        "--output",
        fan.to_str().unwrap(),
        "--frame",
        "9",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("frame 9 requested, the recording has 6"));
}

/// `simulate` writes a scene whose detections can be checked against its own ground truth: the
/// round trip a user runs to try the tool without data of their own.
#[test]
fn simulate_writes_a_scene_that_detect_reads() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-simulate");
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "simulate",
        "body",
        "--seed",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "body_seed2.png",
        "body_seed2_labels.png",
        "body_seed2_shadow.png",
        "body_seed2_parts.csv",
        "body_seed2_parts_outlined.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let parts = std::fs::read_to_string(out.join("body_seed2_parts.csv")).unwrap();
    assert_eq!(parts.lines().count(), 6, "header + five parts:\n{parts}");
    let image = out.join("body_seed2.png");
    let o = run(&[
        "detect",
        image.to_str().unwrap(),
        "--preset",
        "fls",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!json_rows(&o).is_empty());
    let o = run(&["simulate", "wreck", "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "unknown preset is a usage error");
    assert!(
        stderr(&o).contains("ship"),
        "lists the presets: {}",
        stderr(&o)
    );
}

#[test]
fn help_reads_like_a_manual() {
    let o = run(&["--help"]);
    assert!(o.status.success());
    let text = stdout(&o);
    for needle in [
        "detect",
        "inspect",
        "waterfall",
        "simulate",
        "Examples:",
        "Exit status",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
    let text = stdout(&run(&["detect", "--help"]));
    for needle in [
        "--method",
        "improved-otsu",
        "--preset",
        "--slant-correct",
        "--overlay",
        "--json",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
}

#[test]
fn a_bad_setting_is_one_error_before_any_input_is_read() {
    for (flag, value, says) in [
        ("--merge-fraction", "1.5", "merge fraction"),
        ("--merge-reach", "100", "merge reach"),
        ("--landmark-factor", "0", "landmark factor"),
        ("--min-thickness", "0", "minimum thickness"),
        ("--min-contrast", "NaN", "minimum contrast"),
        ("--canny-high", "2", "canny_high"),
        ("--gamma", "0", "gamma"),
    ] {
        let tile = p("sdvds/tile.png");
        let o = run(&["detect", flag, value, &tile, &tile, "/no/such/file.png"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{flag}: {err}");
        assert_eq!(err.lines().count(), 1, "{flag}: {err}");
        assert!(err.contains(says), "{flag}: {err}");
        assert!(stdout(&o).is_empty(), "{flag}: nothing is written");
    }
}

#[test]
fn bad_input_gets_one_line_each_and_the_others_are_still_processed() {
    let bad_dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-bad");
    std::fs::create_dir_all(&bad_dir).unwrap();
    let corrupt = bad_dir.join("corrupt.xtf");
    let mut bytes = test_fixtures::bytes("xtf/scotsman-iver2.xtf")[..1024 + 3 * 4480].to_vec();
    bytes[1024 + 4480] = 0; // break the second packet's magic number
    std::fs::write(&corrupt, bytes).unwrap();
    let text = bad_dir.join("notes.png");
    std::fs::write(&text, "not an image").unwrap();
    let o = run(&[
        "detect",
        "/no/such/file.png",
        corrupt.to_str().unwrap(),
        text.to_str().unwrap(),
        &p("sdvds/tile.png"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("/no/such/file.png: file not found"), "{err}");
    assert!(err.contains("notes.png: unsupported format"), "{err}");
    // The damaged recording is used up to its damage, with a warning that says where.
    assert!(
        err.contains("warning: ")
            && err.contains("no packet magic 0xFACE at byte 5504")
            && err.contains("used the 1 complete pings before byte 5504"),
        "{err}"
    );
    assert!(
        err.contains("4 inputs") && err.contains("2 failed"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    assert!(
        stdout(&o).lines().count() > 1,
        "the good tile is still reported"
    );
    // --strict: the damaged recording is a failure, and nothing of it is used.
    let o = run(&["detect", "--strict", corrupt.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("strict reading uses nothing") && err.contains("1 failed"),
        "{err}"
    );
    assert_eq!(stdout(&o).lines().count(), 1, "only the CSV header");
    // Usage errors exit with 2.
    assert_eq!(run(&["detect"]).status.code(), Some(2));
    assert_eq!(
        run(&["detect", "x.png", "--method", "nonsense"])
            .status
            .code(),
        Some(2)
    );
}

/// `detect` on the Scotsman starboard channel with `extra` options: its JSON rows and stderr.
fn scotsman_starboard(extra: &[&str]) -> (Vec<serde_json::Value>, String) {
    let scotsman = p("xtf/scotsman-iver2.xtf");
    let mut args = vec!["detect", &scotsman, "--channel", "starboard", "--json"];
    args.extend(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    (json_rows(&o), stderr(&o))
}

#[test]
fn every_decision_is_a_column_and_every_knob_a_flag() {
    // The paper's method, with any further options.
    let detect =
        |extra: &[&str]| scotsman_starboard(&[&["--method", "improved-otsu"], extra].concat());
    // The default on side-scan is the size-free improved Otsu with local contrast: its limit
    // is 600 per megapixel of the channel (461 pings of 1 000 samples or so).
    let (rows, _) = scotsman_starboard(&[]);
    let r = &rows[0];
    assert_eq!(r["method"], "recommended");
    let limit = r["limit"].as_u64().unwrap();
    assert!((200..=400).contains(&limit) && r["fired"] == true, "{r}");
    let (rows, _) = detect(&["--limit-per-mpx", "1000000"]);
    assert_eq!(rows[0]["fired"], false, "{}", rows[0]);
    // The Scotsman starboard channel: T = 90/255, N_x = 404 > 300, so the rule fires.
    let (rows, _) = detect(&[]);
    let r = &rows[0];
    assert_eq!(
        (r["method"].as_str(), r["preset"].as_str()),
        (Some("improved-otsu"), Some("high-res-sss"))
    );
    assert_eq!(
        (r["x"].as_u64(), r["n_x"].as_u64(), r["limit"].as_u64()),
        (Some(30), Some(404), Some(300))
    );
    assert_eq!(r["fired"], true);
    assert_eq!(r["t"].as_f64(), Some(90.0 / 255.0));
    assert_eq!(r["t_star"], r["level"]);
    assert!(r["t_star_j"].as_f64().unwrap() > r["t"].as_f64().unwrap());
    assert_eq!(r["gamma"].as_f64(), Some(1.415));
    // A higher limit keeps the Otsu level; γ = 1 turns the power law off.
    let (rows, _) = detect(&["--limit", "1000", "--gamma", "1"]);
    assert_eq!(
        (rows[0]["fired"].as_bool(), rows[0]["limit"].as_u64()),
        (Some(false), Some(1000))
    );
    assert_eq!(rows[0]["level"].as_f64(), Some(90.0 / 255.0));
    // --open-area sets x; the old --min-area still works, with a warning.
    let (rows, _) = detect(&["--open-area", "12"]);
    assert!(rows.iter().all(|r| r["x"] == 12));
    let (rows, err) = detect(&["--min-area", "12"]);
    assert!(
        rows.iter().all(|r| r["x"] == 12) && err.contains("--open-area"),
        "{err}"
    );
    // --landmark-factor 1 makes every region of at least x a landmark; 0 is refused.
    let (rows, _) = detect(&["--landmark-factor", "1"]);
    assert!(
        rows.iter()
            .any(|r| r["area"].as_u64() < Some(120) && r["landmark"] == true),
        "a region under 4·x is a landmark"
    );
    let o = run(&[
        "detect",
        &p("xtf/scotsman-iver2.xtf"),
        "--landmark-factor",
        "0",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("landmark factor"));
    // --flatten thresholds the channel after removing its range and along-track trends.
    let (rows, _) = scotsman_starboard(&["--method", "max-entropy", "--flatten", "true"]);
    let (plain, _) = scotsman_starboard(&["--method", "max-entropy"]);
    assert_ne!(rows[0]["level"], plain[0]["level"]);
    // Other methods leave the improved-Otsu columns empty.
    let (rows, _) = scotsman_starboard(&["--method", "max-entropy"]);
    assert!(rows[0]["n_x"].is_null() && rows[0]["method"] == "max-entropy");
    // --canny-high and the help that explains the columns.
    let (rows, _) = detect(&["--canny-high", "0.5"]);
    assert_ne!(rows[0]["n_x"].as_u64(), Some(404));
    let help = stdout(&run(&["detect", "--help"]));
    for needle in [
        "--limit",
        "--limit-per-mpx",
        "--canny-high",
        "--gamma",
        "--open-area",
        "--flatten",
        "--landmark-factor",
        "--min-size-m",
        "--max-size-m",
        "range_extent_m",
        "t_star_j",
        "Columns",
    ] {
        assert!(help.contains(needle), "{needle}");
    }
    assert!(!help.contains("--min-area"));
    // The default's constants, written out in the help, are the library's.
    let fls = format!(
        "opens at {} pixels",
        sonar_detect::RECOMMENDED_FLS_OPEN_AREA
    );
    let contrast = format!(
        "{} seabed spreads",
        sonar_detect::RECOMMENDED_FLS_MIN_CONTRAST
    );
    assert!(help.contains(&fls) && help.contains(&contrast), "{help}");
}

#[test]
fn the_bottom_line_at_nadir_is_not_a_landmark() {
    let rows = |extra: &[&str]| scotsman_starboard(extra).0;
    // A 9 × 461 px stripe along the nadir edge: the first bottom return.
    let is_stripe = |r: &&serde_json::Value| {
        (
            r["bbox_x"].as_u64(),
            r["bbox_w"].as_u64(),
            r["bbox_h"].as_u64(),
        ) == (Some(0), Some(9), Some(461))
    };
    let default = rows(&[]);
    let stripe = default.iter().find(is_stripe).expect("the nadir stripe");
    assert_eq!(
        (
            stripe["water_column"].as_bool(),
            stripe["landmark"].as_bool()
        ),
        (Some(true), Some(false))
    );
    // The wreck is far from nadir and stays a landmark.
    let wreck = default.iter().max_by_key(|r| r["area"].as_u64()).unwrap();
    assert_eq!(
        (wreck["water_column"].as_bool(), wreck["landmark"].as_bool()),
        (Some(false), Some(true))
    );
    // --keep-water-column restores the paper's rule.
    let kept = rows(&["--keep-water-column"]);
    assert_eq!(kept.iter().find(is_stripe).unwrap()["landmark"], true);
    assert_eq!(kept.len(), default.len());
}

#[test]
fn geojson_and_kml_place_the_wreck_where_the_survey_was() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-gis");
    std::fs::create_dir_all(&dir).unwrap();
    let (geo, kml) = (dir.join("hits.geojson"), dir.join("hits.kml"));
    for out in [&geo, &kml] {
        let o = run(&[
            "detect",
            &p("xtf/scotsman-iver2.xtf"),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // A real reader: RFC 7946 FeatureCollection of points, WGS 84 longitude then latitude.
    let text = std::fs::read_to_string(&geo).unwrap();
    let parsed: geojson::GeoJson = text.parse().expect("valid GeoJSON");
    let geojson::GeoJson::FeatureCollection(collection) = parsed else {
        panic!("a FeatureCollection")
    };
    let csv = run(&["detect", &p("xtf/scotsman-iver2.xtf")]);
    assert_eq!(
        collection.features.len(),
        stdout(&csv).lines().count() - 1,
        "one feature per row"
    );
    for feature in &collection.features {
        let Some(geojson::Geometry {
            value: geojson::GeometryValue::Point { coordinates: c },
            ..
        }) = &feature.geometry
        else {
            panic!("every XTF row has a position")
        };
        assert!(
            (c[0] + 68.8281).abs() < 0.002 && (c[1] - 48.4457).abs() < 0.002,
            "{c:?}"
        );
        let props = feature.properties.as_ref().unwrap();
        assert!(props.contains_key("landmark") && props.contains_key("n_x"));
    }
    assert!(text.contains("flat seafloor"));
    // KML: a placemark per row, coordinates longitude,latitude.
    let kml = std::fs::read_to_string(&kml).unwrap();
    assert!(kml.starts_with("<?xml") && kml.trim_end().ends_with("</kml>"));
    assert_eq!(
        kml.matches("<Placemark>").count(),
        collection.features.len()
    );
    assert!(kml.contains("<coordinates>-68.82") && kml.contains("flat seafloor"));
    // --format wins over the extension; --json is short for --format json.
    let o = run(&["detect", &p("sdvds/tile.png"), "--format", "geojson"]);
    assert!(
        stdout(&o).contains("\"FeatureCollection\"") && stdout(&o).contains("\"geometry\": null")
    );
}

#[test]
fn a_georeferenced_mosaic_puts_the_wreck_where_detect_places_it() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-mosaic");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("mosaic.png");
    let o = run(&[
        "waterfall",
        &p("xtf/scotsman-iver2.xtf"),
        "--georef",
        "--detections",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("flat seafloor"));
    // The world file: x pixel size, two zero rotations, negative y size, top-left centre.
    let world: Vec<f64> = std::fs::read_to_string(dir.join("mosaic.pgw"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(world.len(), 6);
    assert!(world[0] > 0.0 && world[1] == 0.0 && world[2] == 0.0 && world[3] < 0.0);
    let mosaic = image::open(&png).unwrap().to_rgb8();
    // The wreck's landmark, as detect georeferences it, falls on the mosaic where data is.
    let (rows, _) = scotsman_starboard(&[]);
    let wreck = rows.iter().max_by_key(|r| r["area"].as_u64()).unwrap();
    let (lat, lon) = (
        wreck["latitude"].as_f64().unwrap(),
        wreck["longitude"].as_f64().unwrap(),
    );
    let column = ((lon - world[4]) / world[0]).round() as u32;
    let row = ((lat - world[5]) / world[3]).round() as u32;
    assert!(
        column < mosaic.width() && row < mosaic.height(),
        "({column}, {row})"
    );
    // Marked in colour (the detection's box), on a mosaic that is mostly grey data.
    let around = (row.saturating_sub(5)..row + 6)
        .flat_map(|y| (column.saturating_sub(5)..column + 6).map(move |x| (x, y)))
        .filter(|&(x, y)| x < mosaic.width() && y < mosaic.height())
        .any(|(x, y)| {
            let px = mosaic.get_pixel(x, y).0;
            px[0] != px[1] || px[1] != px[2]
        });
    assert!(around, "no mark near the wreck at ({column}, {row})");
    // Not for images, nor for files without side-scan.
    let o = run(&[
        "waterfall",
        &p("sdvds/tile.png"),
        "--georef",
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--georef needs an XTF line"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_batch_larger_than_the_open_file_limit_keeps_every_row() {
    // Each input's rows wait in a temporary file, closed once the input is done: 80 inputs
    // under a limit of 32 open files.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("many-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    for k in 0..80 {
        std::fs::copy(p("sdvds/tile.png"), dir.join(format!("tile{k:02}.png"))).unwrap();
    }
    let command = "ulimit -n 32 && exec \"$0\" detect \"$1\" --format csv";
    let o = Command::new("sh")
        .args(["-c", command, env!("CARGO_BIN_EXE_sonar-landmarks")])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let one = run(&["detect", &p("sdvds/tile.png"), "--format", "csv"]);
    let per_tile = stdout(&one).lines().count() - 1;
    let text = stdout(&o);
    assert_eq!(text.lines().count() - 1, 80 * per_tile);
    // In input order.
    let files: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert!(files.is_sorted(), "{files:?}");
}

#[test]
fn one_large_image_gives_the_same_rows_on_one_thread_and_on_three() {
    // 2.3 Mpx: above the size that keeps Canny's derivative planes, so the bands are used.
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("large-speckle.png");
    test_fixtures::sonar_like_image(2048, 1100, 7)
        .save(&path)
        .unwrap();
    let args = [path.to_str().unwrap(), "--method", "improved-otsu"];
    let one = rows_on_threads(&args, "1");
    assert!(one.lines().count() > 1, "{one}");
    assert_eq!(rows_on_threads(&args, "3"), one);
}

/// The CSV rows of `detect` with `args` on `threads` image threads (it must succeed).
fn rows_on_threads(args: &[&str], threads: &str) -> String {
    let mut all = vec!["detect"];
    all.extend_from_slice(args);
    all.extend(["--image-threads", threads]);
    let o = run(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

#[test]
fn an_xtf_lines_channels_side_by_side_give_the_rows_of_one_at_a_time() {
    let line = p("xtf/scotsman-iver2.xtf");
    let args = [
        line.as_str(),
        "--window-pings",
        "256",
        "--window-overlap",
        "64",
    ];
    let one = rows_on_threads(&args, "1");
    assert!(
        one.contains(",port,") && one.contains(",starboard,"),
        "{one}"
    );
    assert_eq!(rows_on_threads(&args, "2"), one);
}
