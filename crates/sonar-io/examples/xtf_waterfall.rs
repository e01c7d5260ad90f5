//! Writes the 8-bit waterfall of every side-scan channel of an XTF file as PNG.
//!
//! `cargo run -p sonar-io --example xtf_waterfall -- fixtures/xtf/scotsman-iver2.xtf /tmp/scotsman`

use sonar_io::xtf::{SampleOrder, read_waterfalls};
use sonar_io::{Gray8Mapping, save_gray_png};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(prefix)) = (args.next(), args.next()) else {
        return Err("usage: xtf_waterfall INPUT.xtf OUTPUT_PREFIX".into());
    };
    let waterfalls = read_waterfalls(&input, SampleOrder::NadirOutward)?;
    println!(
        "{} pings, packets by type {:?}",
        waterfalls.pings.len(),
        waterfalls.counts.by_type
    );
    for channel in &waterfalls.channels {
        let grey = channel.image.to_gray8(&Gray8Mapping::default())?;
        let out = format!("{prefix}_{}.png", channel.name.to_lowercase());
        save_gray_png(&grey, &out)?;
        println!(
            "{}: {} x {} -> {out}",
            channel.name,
            grey.width(),
            grey.height()
        );
    }
    Ok(())
}
