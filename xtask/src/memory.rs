//! `bench-memory`: the peak memory of the whole `sonar-landmarks detect` process on large
//! images, against issue 18's target of at most 12 bytes per pixel from 8 Mpx up.

use crate::peers::BenchImage;
use std::path::Path;
use std::process::Command;

type BoxError = Box<dyn std::error::Error>;

/// The target: peak resident bytes per pixel of `detect`, default method and preset.
pub const TARGET_BYTES_PER_PIXEL: f64 = 12.0;

/// The target applies from this size up (smaller images are dominated by the binary's own
/// few MiB).
pub const TARGET_FROM_MEGAPIXELS: f64 = 8.0;

/// One image's measurement.
pub struct MemoryRun {
    /// The image.
    pub image: BenchImage,
    /// `detect`'s own peak resident memory (`VmHWM`), bytes.
    pub peak_bytes: u64,
    /// Its wall-clock time, as it reports it, seconds.
    pub seconds: f64,
}

impl MemoryRun {
    /// Peak bytes per pixel.
    pub fn bytes_per_pixel(&self) -> f64 {
        self.peak_bytes as f64 / (self.image.megapixels() * 1e6)
    }
}

/// Runs `cli detect image` in a fresh process (rows written under `out_dir`) and reads the
/// peak memory and time from its summary line.
pub fn measure(cli: &Path, image: BenchImage, out_dir: &Path) -> Result<MemoryRun, BoxError> {
    let rows = out_dir.join("rows.csv");
    let out = Command::new(cli)
        .arg("detect")
        .arg(&image.path)
        .arg("-o")
        .arg(&rows)
        .output()?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        return Err(format!(
            "{} on {}: {}",
            cli.display(),
            image.path.display(),
            stderr.trim()
        )
        .into());
    }
    let (seconds, peak_bytes) = parse_summary(&stderr).ok_or_else(|| {
        format!(
            "no time and peak memory in the summary of {}: {stderr}",
            cli.display()
        )
    })?;
    Ok(MemoryRun {
        image,
        peak_bytes,
        seconds,
    })
}

/// `(seconds, peak bytes)` from `detect`'s summary line (`… in 0.70 s, peak memory 79.4 MiB`).
pub fn parse_summary(stderr: &str) -> Option<(f64, u64)> {
    let line = stderr.lines().rev().find(|l| l.contains("peak memory"))?;
    let seconds = line.split(" in ").nth(1)?.split(' ').next()?.parse().ok()?;
    let mib: f64 = line
        .split("peak memory ")
        .nth(1)?
        .strip_suffix(" MiB")?
        .parse()
        .ok()?;
    Some((seconds, (mib * f64::from(1 << 20)) as u64))
}

/// The report: one row per image, and whether the target holds.
pub fn report(runs: &[MemoryRun], command: &str, machine: &str) -> String {
    let mut s = format!(
        "Peak resident memory of the whole `sonar-landmarks detect IMAGE -o rows.csv` process \
         (release build, default method and preset; `VmHWM` as its summary line reports it, \
         rounded to 1 MiB). Command: `{command}`. Machine: {machine}.\n\n\
         | image | size | Mpx | peak | bytes/pixel | time | target ≤ {TARGET_BYTES_PER_PIXEL} B/px |\n\
         |---|---|---|---|---|---|---|\n"
    );
    for r in runs {
        let mpx = r.image.megapixels();
        let verdict = if mpx < TARGET_FROM_MEGAPIXELS {
            "— (below 8 Mpx)".to_string()
        } else if r.bytes_per_pixel() <= TARGET_BYTES_PER_PIXEL {
            "met".to_string()
        } else {
            format!(
                "missed by {:.0} %",
                100.0 * (r.bytes_per_pixel() / TARGET_BYTES_PER_PIXEL - 1.0)
            )
        };
        s.push_str(&format!(
            "| {} | {} × {} | {mpx:.1} | {:.0} MiB | {:.1} | {:.2} s | {verdict} |\n",
            r.image.name,
            r.image.size.0,
            r.image.size.1,
            r.peak_bytes as f64 / f64::from(1 << 20),
            r.bytes_per_pixel(),
            r.seconds,
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_line_gives_time_and_peak() {
        let stderr = "warning: x\nsonar-landmarks: 1 inputs, 1 images, 144 regions (138 \
                      landmarks), 0 failed, in 0.70 s, peak memory 79 MiB\n";
        assert_eq!(parse_summary(stderr), Some((0.70, 79 << 20)));
        assert_eq!(
            parse_summary("sonar-landmarks: 1 inputs, in 0.70 s\n"),
            None
        );
    }

    #[test]
    fn the_verdict_applies_from_8_mpx() {
        let run = |w: u32, h: u32, peak: u64| MemoryRun {
            image: BenchImage {
                name: "x".into(),
                path: "x.png".into(),
                size: (w, h),
            },
            peak_bytes: peak,
            seconds: 1.0,
        };
        let table = report(
            &[
                run(1000, 1000, 50 << 20),
                run(4096, 2048, 80 << 20),
                run(4096, 2048, 120 << 20),
            ],
            "cmd",
            "m",
        );
        let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| x ")).collect();
        assert!(rows[0].ends_with("| — (below 8 Mpx) |"), "{}", rows[0]);
        assert!(
            rows[1].contains("| 10.0 |") && rows[1].ends_with("| met |"),
            "{}",
            rows[1]
        );
        assert!(rows[2].ends_with("| missed by 25 % |"), "{}", rows[2]);
    }
}
