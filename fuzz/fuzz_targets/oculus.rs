//! Coverage-guided fuzzing of the Oculus ping reader and the fan picture.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_io::oculus::{OculusReader, fan_picture};
use std::io::Cursor;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let mut reader = OculusReader::new(Cursor::new(data), Path::new("<fuzz>"));
    while let Some(ping) = reader.next_ping() {
        let Ok(ping) = ping else { break };
        let (beams, ranges) = ping.samples.dimensions();
        assert!(beams > 0 && ranges > 0);
        assert_eq!(ping.bearings_deg.len(), beams as usize);
        assert!(ping.range_resolution_m > 0.0 && ping.beam_spacing_rad().is_finite());
        assert!(reader.offset() as usize <= data.len());
        // A small fan keeps each run fast; the geometry is what is under test.
        let _ = fan_picture(&ping, 64);
    }
});
