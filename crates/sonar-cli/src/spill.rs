//! One input's rows kept on disk while the batch runs, so that memory does not grow with the
//! number of detections: a survey line of any length streams through a few windows' worth of
//! memory, and the rows reach the output only once every input is done (a failed input's rows
//! are dropped with it, and the output keeps input order).

use crate::detect::Row;
use crate::error::CliError;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Rows being written as CSV to a temporary file ([`SpillWriter::finish`] closes it).
pub struct SpillWriter {
    spill: Spill,
    writer: csv::Writer<BufWriter<File>>,
}

impl SpillWriter {
    /// An empty spill in the system's temporary directory.
    pub fn new() -> Result<Self, CliError> {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let name = format!(
            "sonar-landmarks-{}-{}.rows.csv",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        );
        let path = std::env::temp_dir().join(name);
        let file = File::create_new(&path).map_err(|source| CliError::Write {
            path: path.clone(),
            source,
        })?;
        Ok(Self {
            writer: csv::Writer::from_writer(BufWriter::new(file)),
            spill: Spill {
                path,
                rows: 0,
                landmarks: 0,
            },
        })
    }

    /// Appends `row`.
    pub fn push(&mut self, row: &Row) -> Result<(), CliError> {
        self.writer
            .serialize(row)
            .map_err(|e| csv_error(&self.spill.path, e))?;
        self.spill.rows += 1;
        self.spill.landmarks += usize::from(row.landmark);
        Ok(())
    }

    /// Flushes and closes the file (a batch of thousands of inputs must not hold thousands of
    /// files open), leaving the rows to read back.
    pub fn finish(mut self) -> Result<Spill, CliError> {
        self.writer.flush().map_err(|source| CliError::Write {
            path: self.spill.path.clone(),
            source,
        })?;
        Ok(self.spill)
    }
}

/// One input's rows on disk; the file is removed when the spill is dropped.
pub struct Spill {
    path: PathBuf,
    rows: usize,
    landmarks: usize,
}

impl Spill {
    /// Rows written.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Rows written that are reported as detections.
    pub fn landmarks(&self) -> usize {
        self.landmarks
    }

    /// Every row, in order, read back one at a time; the file is opened when the first is
    /// asked for, and a file that cannot be read is one error item.
    pub fn rows(&self) -> impl Iterator<Item = Result<Row, CliError>> + '_ {
        let path: &Path = &self.path;
        let (reader, error) = match csv::Reader::from_path(path) {
            Ok(reader) => (Some(reader.into_deserialize()), None),
            Err(e) => (None, Some(Err(csv_error(path, e)))),
        };
        error.into_iter().chain(
            reader
                .into_iter()
                .flatten()
                .map(move |row| row.map_err(|source| csv_error(path, source))),
        )
    }
}

fn csv_error(path: &Path, source: csv::Error) -> CliError {
    CliError::Csv {
        path: path.to_path_buf(),
        source,
    }
}

impl Drop for Spill {
    fn drop(&mut self) {
        // A leftover temporary file is harmless; nothing to report if it is already gone.
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(area: u64, landmark: bool, ping: Option<u32>) -> Row {
        Row {
            file: "a, \"b\".xtf".into(),
            source: "port".into(),
            area,
            centroid_x: 0.1 + 0.2,
            centroid_y: 1e-300,
            bbox_x: 3,
            bbox_y: 4,
            bbox_w: 5,
            bbox_h: 6,
            landmark,
            water_column: !landmark,
            contrast: Some(-0.1 - 0.2),
            level: 0.5,
            method: "recommended".into(),
            preset: "fls".into(),
            x: 40,
            t: Some(0.25),
            n_x: Some(12),
            limit: None,
            fired: Some(true),
            t_star_j: None,
            t_star: Some(1.0 / 3.0),
            gamma: None,
            ping,
            across_track_m: Some(-12.5),
            latitude: None,
            longitude: Some(-68.8),
            range_extent_m: Some(1.25),
            cross_range_extent_m: None,
        }
    }

    #[test]
    fn rows_come_back_exactly_and_the_file_goes() {
        let rows = [row(7, true, Some(9)), row(u64::MAX, false, None)];
        let mut writer = SpillWriter::new().unwrap();
        for r in &rows {
            writer.push(r).unwrap();
        }
        let spill = writer.finish().unwrap();
        assert_eq!((spill.len(), spill.landmarks()), (2, 1));
        let back: Vec<Row> = spill.rows().map(Result::unwrap).collect();
        assert_eq!(back, rows);
        let path = spill.path.clone();
        assert!(path.exists());
        drop(spill);
        assert!(!path.exists());
    }

    #[test]
    fn an_unfinished_spill_is_removed_too() {
        let mut writer = SpillWriter::new().unwrap();
        writer.push(&row(1, false, None)).unwrap();
        let path = writer.spill.path.clone();
        drop(writer);
        assert!(!path.exists());
    }

    #[test]
    fn a_missing_file_is_one_error_naming_it() {
        let spill = SpillWriter::new().unwrap().finish().unwrap();
        std::fs::remove_file(&spill.path).unwrap();
        let rows: Vec<_> = spill.rows().collect();
        assert_eq!(rows.len(), 1);
        let message = rows[0].as_ref().unwrap_err().to_string();
        assert!(message.contains("sonar-landmarks-"), "{message}");
    }
}
