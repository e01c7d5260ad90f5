//! Coverage-guided fuzzing of the XTF path as `detect` and `waterfall` drive it: the packet
//! reader, whole-line waterfalls (with damage) and along-track windows, the 8-bit mapping and
//! the slant-range correction.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_io::Gray8Mapping;
use sonar_io::xtf::{PingWindows, SampleOrder, Waterfalls, WindowSpec, XtfReader};
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(mut reader) = XtfReader::new(Cursor::new(data), Path::new("<fuzz>")) {
        while let Some(packet) = reader.next_packet() {
            if packet.is_err() {
                break;
            }
        }
    }
    if let Ok(reader) = XtfReader::new(Cursor::new(data), Path::new("<fuzz>")) {
        let spec = WindowSpec { size: 3, overlap: 1 };
        if let Ok(windows) = PingWindows::new(reader, SampleOrder::Stored, spec) {
            for window in windows {
                let Ok(window) = window else { break };
                assert!(!window.pings.is_empty() && window.pings.len() <= 3);
            }
        }
    }
    let Ok(reader) = XtfReader::new(Cursor::new(data), Path::new("<fuzz>")) else {
        return;
    };
    let Ok(waterfalls) = Waterfalls::from_reader(reader, SampleOrder::Stored) else {
        return;
    };
    let altitudes: Vec<f32> = waterfalls.pings.iter().map(|p| p.altitude).collect();
    for channel in &waterfalls.channels {
        let _ = channel.image.to_gray8(&Gray8Mapping::default());
        let _ = channel.image.to_gray8(&Gray8Mapping::MinMax);
        if let Ok(ground) = channel.to_ground_range(&altitudes) {
            let _ = ground.image.to_gray8(&Gray8Mapping::default());
        }
    }
});
