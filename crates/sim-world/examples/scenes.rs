//! Renders the three preset scenes side by side with their ground-truth part outlines, and
//! saves each scene (PNGs and a parts CSV), for looking at them next to real sonar tiles.
//!
//! ```text
//! cargo run --release -p sim-world --example scenes -- [SEED] [OUT_DIR]
//! ```
//! Defaults: seed 1, `target/scenes`.

use sim_world::scene::ScenePreset;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let out = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenes"));
    let mut panels = Vec::new();
    for preset in ScenePreset::ALL {
        let scene = preset.generate(seed)?;
        scene.write(&out, preset.name())?;
        for part in &scene.parts {
            match &part.footprint {
                Some(f) => println!(
                    "{:>6} part {} {:<14} {:>6} px, centroid ({:.1}, {:.1})",
                    preset.name(),
                    part.id,
                    part.name,
                    f.area,
                    f.centroid[0],
                    f.centroid[1]
                ),
                None => println!(
                    "{:>6} part {} {} is not imaged",
                    preset.name(),
                    part.id,
                    part.name
                ),
            }
        }
        panels.push(scene.outlined());
    }
    let gap = 16;
    let width = panels.iter().map(|p| p.width()).sum::<u32>() + gap * (panels.len() as u32 - 1);
    let height = panels.iter().map(|p| p.height()).max().unwrap_or(0);
    let mut sheet = image::RgbImage::from_pixel(width, height, image::Rgb([255, 255, 255]));
    let mut left = 0;
    for p in &panels {
        image::imageops::replace(&mut sheet, p, i64::from(left), 0);
        left += p.width() + gap;
    }
    let path = out.join("presets.png");
    sonar_io::save_rgb_png(&sheet, &path)?;
    println!(
        "wrote {} and each scene's PNGs and parts CSV",
        path.display()
    );
    Ok(())
}
