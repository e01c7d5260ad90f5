//! Coverage-guided fuzzing of the XTF reader and waterfall builder.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_io::xtf::{SampleOrder, Waterfalls, XtfReader};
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
        let _ = Waterfalls::from_reader(reader, SampleOrder::NadirOutward);
    }
});
