//! Coverage-guided fuzzing of the ARIS reader and the fan picture.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_io::aris::{ArisReader, FanGeometry, fan_image};
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(mut reader) = ArisReader::new(Cursor::new(data), Path::new("<fuzz>")) else {
        return;
    };
    while let Some(frame) = reader.next_frame() {
        let Ok(frame) = frame else { break };
        // A small fan keeps each run fast; the geometry is what is under test.
        let geometry = FanGeometry {
            width: 64,
            ..FanGeometry::for_beams(frame.beams)
        };
        let _ = fan_image(&frame, &geometry);
    }
});
