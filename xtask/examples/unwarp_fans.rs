//! Forward-looking fan images and their masks redrawn as range × bearing frames, the layout
//! of a sonar's own recording (ARIS samples × beams), so that `xtask evaluate` can score the
//! detector on the frames as a raw recording would give them (docs/DETECTION.md, "Segmenting
//! fans in range × bearing cells").
//!
//! ```sh
//! cargo run --release -p xtask --example unwarp_fans -- IMAGES MASKS OUT BEARINGS RANGE_STEP
//! ```
//!
//! Each fan's apex is found by `FanLayout::estimate`, and its cells laid out by
//! `FanCells::with_grid`: `BEARINGS` equal columns between its outermost bearings (beam 0
//! right-most, as ARIS stores it), rows of `RANGE_STEP` pixels of range; the mask's cells take
//! the same pixels as the image's (`FanCells::redraw`). The frames go to `OUT/images` and
//! `OUT/masks` under the same names.

use sonar_detect::{FanCells, FanLayout};
use std::path::{Path, PathBuf};

type BoxError = Box<dyn std::error::Error>;

fn main() -> Result<(), BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [images, masks, out, bearings, range_step] = &args[..] else {
        return Err("usage: unwarp_fans IMAGES MASKS OUT BEARINGS RANGE_STEP".into());
    };
    let bearings: usize = bearings.parse()?;
    let range_step: f64 = range_step.parse()?;
    if bearings == 0 || range_step.is_nan() || range_step <= 0.0 {
        return Err("BEARINGS must be at least 1 and RANGE_STEP above 0".into());
    }
    let (out_images, out_masks) = (Path::new(out).join("images"), Path::new(out).join("masks"));
    std::fs::create_dir_all(&out_images)?;
    std::fs::create_dir_all(&out_masks)?;
    let mut names: Vec<PathBuf> = std::fs::read_dir(images)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    names.sort();
    for path in &names {
        let name = path.file_name().ok_or("no file name")?;
        let mask_path = Path::new(masks).join(name);
        let fan = image::open(path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .to_luma8();
        let mask = image::open(&mask_path)
            .map_err(|e| format!("{}: {e}", mask_path.display()))?
            .to_luma8();
        let FanLayout::Fan { apex } = FanLayout::estimate(&fan) else {
            return Err(format!("{}: no fan (no two straight sides)", path.display()).into());
        };
        let cells = FanCells::with_grid(&fan, apex, bearings, range_step)
            .ok_or_else(|| format!("{}: the fan spans no range or bearing", path.display()))?;
        cells.unwarp(&fan)?.save(out_images.join(name))?;
        let mask_cells = cells
            .redraw(&fan, &mask)
            .map_err(|e| format!("{}: {e}", mask_path.display()))?;
        mask_cells.save(out_masks.join(name))?;
    }
    println!(
        "{} frames of {bearings} bearings, one row per {range_step} pixels of range, in {out}",
        names.len()
    );
    Ok(())
}
