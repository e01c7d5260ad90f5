//! One table of the report: written as Markdown for people and as CSV for tools, from the same
//! cells, so the two never disagree.

use std::path::Path;

/// A titled table with a comment saying where and why our numbers differ from the paper's.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// File stem of its CSV (`thresholds` → `thresholds.csv`).
    pub id: String,
    /// Heading in the report.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Cells, row by row.
    pub rows: Vec<Vec<String>>,
    /// The paragraph under the table.
    pub comment: String,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(id: &str, title: &str, header: &[&str]) -> Self {
        Self {
            id: id.into(),
            title: title.into(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
            comment: String::new(),
        }
    }

    /// Appends a row (as many cells as columns).
    pub fn row(&mut self, cells: Vec<String>) {
        debug_assert_eq!(cells.len(), self.header.len(), "{}: row width", self.id);
        self.rows.push(cells);
    }

    /// The table as a Markdown section: heading, table, comment.
    pub fn markdown(&self) -> String {
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        let mut s = format!("## {}\n\n", self.title);
        s.push_str(&line(&self.header));
        s.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for r in &self.rows {
            s.push_str(&line(r));
        }
        if !self.comment.is_empty() {
            s.push('\n');
            s.push_str(&self.comment);
            s.push('\n');
        }
        s
    }

    /// Writes `{dir}/{id}.csv`.
    pub fn write_csv(&self, dir: &Path) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_path(dir.join(format!("{}.csv", self.id)))?;
        w.write_record(&self.header)?;
        for r in &self.rows {
            w.write_record(r)?;
        }
        w.flush()?;
        Ok(())
    }
}

/// The tables' Markdown, one after another.
pub fn markdown(tables: &[Table]) -> String {
    tables
        .iter()
        .map(Table::markdown)
        .collect::<Vec<_>>()
        .join("\n")
}
