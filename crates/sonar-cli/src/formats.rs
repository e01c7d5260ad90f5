//! The row formats `detect` writes: CSV, JSON, and for GIS, GeoJSON and KML placemarks.

use crate::detect::Row;
use crate::error::CliError;
use std::io::Write;
use std::path::Path;

/// How detections are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Comma-separated values with a header row.
    Csv,
    /// A JSON array of rows.
    Json,
    /// An RFC 7946 FeatureCollection of points (WGS 84 longitude, latitude), every row's
    /// fields as properties; rows without a position have a null geometry.
    Geojson,
    /// KML placemarks (rows with a position), every row's fields as extended data.
    Kml,
}

/// What every GIS output says about its positions.
pub const POSITION_NOTE: &str = "Positions: the ping's recorded sensor position, moved astern by \
the XTF layback when the file gives one, then across track by the ground range, which assumes \
a flat seafloor (ground range = sqrt(slant range^2 - altitude^2)).";

impl Format {
    /// The format an output file's extension names (`.csv`, `.json`, `.geojson`, `.kml`).
    pub fn of_path(path: &Path) -> Option<Self> {
        match crate::output::extension(path).as_deref() {
            Some("csv") => Some(Format::Csv),
            Some("json") => Some(Format::Json),
            Some("geojson") => Some(Format::Geojson),
            Some("kml") => Some(Format::Kml),
            _ => None,
        }
    }

    /// Writes every row of `rows` to `sink`, one at a time (memory does not grow with their
    /// number); `path` names the output in errors.
    pub fn write(
        self,
        rows: impl Iterator<Item = Result<Row, CliError>>,
        sink: &mut dyn Write,
        path: &Path,
    ) -> Result<(), CliError> {
        let io = |source| CliError::Write {
            path: path.to_path_buf(),
            source,
        };
        let json = |e: serde_json::Error| io(e.into());
        match self {
            Format::Csv => {
                let csv_error = |source| CliError::Csv {
                    path: path.to_path_buf(),
                    source,
                };
                let mut writer = csv::WriterBuilder::new()
                    .has_headers(false)
                    .from_writer(sink);
                writer.write_record(Row::COLUMNS).map_err(csv_error)?;
                for row in rows {
                    writer.serialize(row?).map_err(csv_error)?;
                }
                writer.flush().map_err(io)
            }
            Format::Json => {
                let mut array = JsonArray::new(sink, path, "");
                for row in rows {
                    array.push(&row?)?;
                }
                array.finish()?;
                writeln!(sink).map_err(io)
            }
            Format::Geojson => {
                let note = serde_json::to_string(POSITION_NOTE).map_err(json)?;
                write!(sink, "{{\n  \"description\": {note},\n  \"features\": ").map_err(io)?;
                let mut features = JsonArray::new(sink, path, "  ");
                for row in rows {
                    features.push(&feature(&row?).map_err(json)?)?;
                }
                features.finish()?;
                writeln!(sink, ",\n  \"type\": \"FeatureCollection\"\n}}").map_err(io)
            }
            Format::Kml => {
                write!(
                    sink,
                    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>sonar-landmarks detections</name>\n<description>{}</description>\n",
                    escape(POSITION_NOTE)
                )
                .map_err(io)?;
                for row in rows {
                    if let Some(placemark) = placemark(&row?) {
                        sink.write_all(placemark.as_bytes()).map_err(io)?;
                    }
                }
                sink.write_all(b"</Document>\n</kml>\n").map_err(io)
            }
        }
    }
}

/// A pretty-printed JSON array written one element at a time, laid out as serde_json's
/// pretty printer lays out a whole array nested `indent` deep.
struct JsonArray<'a> {
    sink: &'a mut dyn Write,
    path: &'a Path,
    indent: &'static str,
    empty: bool,
}

impl<'a> JsonArray<'a> {
    fn new(sink: &'a mut dyn Write, path: &'a Path, indent: &'static str) -> Self {
        Self {
            sink,
            path,
            indent,
            empty: true,
        }
    }

    fn push(&mut self, value: &impl serde::Serialize) -> Result<(), CliError> {
        let text = serde_json::to_string_pretty(value).map_err(|e| self.error(e.into()))?;
        let inner = format!("\n{}  ", self.indent);
        let separator = if self.empty { "[" } else { "," };
        self.empty = false;
        // JSON strings escape their newlines, so every raw newline is layout.
        write!(
            self.sink,
            "{separator}{inner}{}",
            text.replace('\n', &inner)
        )
        .map_err(|e| self.error(e))
    }

    fn finish(self) -> Result<(), CliError> {
        let end = if self.empty {
            "[]".to_string()
        } else {
            format!("\n{}]", self.indent)
        };
        self.sink
            .write_all(end.as_bytes())
            .map_err(|e| self.error(e))
    }

    fn error(&self, source: std::io::Error) -> CliError {
        CliError::Write {
            path: self.path.to_path_buf(),
            source,
        }
    }
}

/// One row as a GeoJSON Feature: a point where the row has a position, else a null geometry.
fn feature(row: &Row) -> serde_json::Result<serde_json::Value> {
    let geometry = match (row.longitude, row.latitude) {
        (Some(lon), Some(lat)) => serde_json::json!({ "type": "Point", "coordinates": [lon, lat] }),
        _ => serde_json::Value::Null,
    };
    let properties = serde_json::to_value(row)?;
    Ok(serde_json::json!({
        "type": "Feature",
        "geometry": geometry,
        "properties": properties,
    }))
}

/// One row with a position as a KML placemark; `None` without one.
fn placemark(row: &Row) -> Option<String> {
    let (Some(lon), Some(lat)) = (row.longitude, row.latitude) else {
        return None;
    };
    let name = format!(
        "{} {}{}",
        row.source,
        row.ping.map_or(String::new(), |p| format!("ping {p} ")),
        if row.landmark { "landmark" } else { "region" }
    );
    let mut out = format!(
        "<Placemark>\n<name>{}</name>\n<ExtendedData>\n",
        escape(&name)
    );
    if let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(row) {
        for (key, value) in fields {
            let text = match value {
                serde_json::Value::String(s) => s,
                serde_json::Value::Null => String::new(),
                other => other.to_string(),
            };
            out.push_str(&format!(
                "<Data name=\"{}\"><value>{}</value></Data>\n",
                escape(&key),
                escape(&text)
            ));
        }
    }
    out.push_str(&format!(
        "</ExtendedData>\n<Point><coordinates>{lon},{lat}</coordinates></Point>\n</Placemark>\n"
    ));
    Some(out)
}

/// `text` with XML's five special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(
            Format::of_path(Path::new("hits.GeoJSON")),
            Some(Format::Geojson)
        );
        assert_eq!(Format::of_path(Path::new("a/b.kml")), Some(Format::Kml));
        assert_eq!(Format::of_path(Path::new("rows.txt")), None);
    }

    #[test]
    fn xml_text_is_escaped() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
