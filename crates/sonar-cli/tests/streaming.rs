//! Survey-length XTF lines stream in along-track windows: memory does not grow with the line,
//! and every object is reported once.

use std::path::PathBuf;
use std::process::Command;

/// Writes the Scotsman line repeated `repeats` times and runs `detect` on it with `extra`
/// options: the CSV rows and the peak memory the summary line reports, in bytes.
fn detect_long_line(repeats: usize, extra: &[&str]) -> (Vec<String>, f64) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("streaming");
    std::fs::create_dir_all(&dir).unwrap();
    let line = dir.join(format!("scotsman-x{repeats}.xtf"));
    std::fs::write(&line, test_fixtures::long_scotsman_line(repeats)).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
        .arg("detect")
        .arg(&line)
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    std::fs::remove_file(&line).unwrap();
    let mib: f64 = err
        .split("peak memory ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no peak memory in {err}"));
    let rows = String::from_utf8_lossy(&o.stdout)
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect();
    (rows, mib * f64::from(1 << 20))
}

/// Windows of 256 pings, 64 shared: the 1× line (461 pings) already needs three.
const WINDOWS: [&str; 4] = ["--window-pings", "256", "--window-overlap", "64"];

#[test]
fn memory_stays_flat_as_the_line_grows() {
    // One window's images at a time, and the rows on disk until they are written: flat
    // within 10 % from six lines to eighteen (growing with the line would be 3×). The first
    // windows still warm the allocator's arenas, so the 1× line peaks lower (measured
    // 2026-12-19: 12.3–12.6 MiB at 1×, 13.1–13.6 at 6×, 13.5–13.6 at 18×, 13.6–13.8 at 36×);
    // against it the bound is a quarter.
    let (_, one) = detect_long_line(1, &WINDOWS);
    let (six, six_peak) = detect_long_line(6, &WINDOWS);
    let (eighteen, long) = detect_long_line(18, &WINDOWS);
    assert!(
        long <= 1.1 * six_peak,
        "peak {long} bytes at 18×, {six_peak} at 6×"
    );
    assert!(long <= 1.25 * one, "peak {long} bytes at 18×, {one} at 1×");
    // Windows fall differently on each copy, so the rows grow about, not exactly, threefold.
    let ratio = eighteen.len() as f64 / six.len() as f64;
    assert!(
        (2.5..3.5).contains(&ratio),
        "{} rows at 18×, {} at 6×",
        eighteen.len(),
        six.len()
    );
    // The whole line as one image grows with it.
    let (_, whole) = detect_long_line(6, &["--window-pings", "0"]);
    assert!(whole > 2.0 * one, "whole line {whole} bytes, windows {one}");
}

#[test]
fn an_object_in_an_overlap_is_reported_once() {
    // The wreck (pings 165–390 of each copy) lies in the overlap of two 400-ping windows.
    let (rows, _) = detect_long_line(
        2,
        &[
            "--window-pings",
            "400",
            "--window-overlap",
            "300",
            "--channel",
            "starboard",
        ],
    );
    let wrecks: Vec<&String> = rows
        .iter()
        .filter(|r| {
            let f: Vec<&str> = r.split(',').collect();
            let (x, y, w, h) = (f[5], f[6], f[7], f[8]);
            let (x, y, w, h): (usize, usize, usize, usize) = (
                x.parse().unwrap(),
                y.parse().unwrap(),
                w.parse().unwrap(),
                h.parse().unwrap(),
            );
            // OpenSidescan's hit (sample 138, ping 281) in the first copy.
            (x..x + w).contains(&138) && (y..y + h).contains(&281)
        })
        .collect();
    assert_eq!(wrecks.len(), 1, "{wrecks:?}");
}

/// 100× the Scotsman line (46 100 pings, 207 MB): run on demand with
/// `cargo test --release -p sonar-cli --test streaming -- --ignored --nocapture`.
#[test]
#[ignore = "writes a 207 MB line; a measurement, not a check for every run"]
fn a_hundred_lines_stream_in_the_memory_of_one() {
    let mib = |b: f64| b / f64::from(1 << 20);
    for extra in [&[][..], &WINDOWS[..]] {
        let runs: Vec<(usize, usize, f64)> = [1, 10, 100]
            .into_iter()
            .map(|n| {
                let (rows, peak) = detect_long_line(n, extra);
                (n, rows.len(), peak)
            })
            .collect();
        for (n, rows, peak) in &runs {
            println!(
                "{extra:?}: {n}× the line: {rows} rows, peak {:.0} MiB",
                mib(*peak)
            );
        }
        // Growing with the line would be 10× from 10× to 100×. The default windows (1024
        // pings) are longer than the 1× line, which therefore needs less than one window.
        assert!(runs[2].2 <= 1.1 * runs[1].2, "100× against 10×: {runs:?}");
        if !extra.is_empty() {
            // Windows shorter than the line: flat from the first line on.
            assert!(runs[2].2 <= 1.1 * runs[0].2, "100× against 1×: {runs:?}");
        }
    }
}
