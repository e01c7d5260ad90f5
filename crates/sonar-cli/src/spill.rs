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

/// Rows written as CSV to a temporary file, removed when the spill is dropped.
pub struct Spill {
    path: PathBuf,
    writer: csv::Writer<BufWriter<File>>,
    rows: usize,
    landmarks: usize,
}

impl Spill {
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
            path,
            rows: 0,
            landmarks: 0,
        })
    }

    /// Appends `row`.
    pub fn push(&mut self, row: &Row) -> Result<(), CliError> {
        self.writer.serialize(row).map_err(|e| self.csv_error(e))?;
        self.rows += 1;
        self.landmarks += usize::from(row.landmark);
        Ok(())
    }

    /// Rows pushed.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Rows pushed that are reported as detections.
    pub fn landmarks(&self) -> usize {
        self.landmarks
    }

    /// Every row pushed, in order, read back one at a time.
    pub fn rows(&mut self) -> Result<impl Iterator<Item = Result<Row, CliError>> + '_, CliError> {
        self.writer.flush().map_err(|source| CliError::Write {
            path: self.path.clone(),
            source,
        })?;
        let reader = csv::Reader::from_path(&self.path).map_err(|e| self.csv_error(e))?;
        let path: &Path = &self.path;
        Ok(reader
            .into_deserialize()
            .map(move |row| row.map_err(|source| csv_error(path, source))))
    }

    fn csv_error(&self, source: csv::Error) -> CliError {
        csv_error(&self.path, source)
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
        }
    }

    #[test]
    fn rows_come_back_exactly_and_the_file_goes() {
        let rows = [row(7, true, Some(9)), row(u64::MAX, false, None)];
        let mut spill = Spill::new().unwrap();
        for r in &rows {
            spill.push(r).unwrap();
        }
        assert_eq!((spill.len(), spill.landmarks()), (2, 1));
        let back: Vec<Row> = spill.rows().unwrap().map(Result::unwrap).collect();
        assert_eq!(back, rows);
        let path = spill.path.clone();
        assert!(path.exists());
        drop(spill);
        assert!(!path.exists());
    }
}
