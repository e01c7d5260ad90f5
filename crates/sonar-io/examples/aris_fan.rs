//! Writes frame 0 of an ARIS recording as a fan-shaped PNG.
//!
//! `cargo run -p sonar-io --example aris_fan -- fixtures/aris/sample.aris /tmp/fan.png`

use sonar_io::aris::{ArisReader, FanGeometry, fan_image};
use sonar_io::save_gray_png;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(output)) = (args.next(), args.next()) else {
        return Err("usage: aris_fan INPUT.aris OUTPUT.png".into());
    };
    let mut reader = ArisReader::open(&input)?;
    let frame = reader.next_frame().ok_or("the recording has no frames")??;
    let fan = fan_image(&frame, &FanGeometry::for_beams(frame.beams));
    save_gray_png(&fan, &output)?;
    println!(
        "frame {}: {} beams x {} samples -> {output} ({} x {})",
        frame.header.frame_index,
        frame.beams,
        frame.header.samples_per_beam,
        fan.width(),
        fan.height()
    );
    Ok(())
}
