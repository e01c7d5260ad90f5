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

    /// Writes `rows` to `sink`; `path` names the output in errors.
    pub fn write(self, rows: &[Row], sink: &mut dyn Write, path: &Path) -> Result<(), CliError> {
        let io = |source| CliError::Write {
            path: path.to_path_buf(),
            source,
        };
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
                    writer.serialize(row).map_err(csv_error)?;
                }
                writer.flush().map_err(io)
            }
            Format::Json => {
                serde_json::to_writer_pretty(&mut *sink, rows).map_err(|e| io(e.into()))?;
                writeln!(sink).map_err(io)
            }
            Format::Geojson => {
                serde_json::to_writer_pretty(&mut *sink, &geojson(rows))
                    .map_err(|e| io(e.into()))?;
                writeln!(sink).map_err(io)
            }
            Format::Kml => sink.write_all(kml(rows).as_bytes()).map_err(io),
        }
    }
}

/// The rows as a GeoJSON FeatureCollection.
fn geojson(rows: &[Row]) -> serde_json::Value {
    let features: Vec<serde_json::Value> = rows
        .iter()
        .map(|row| {
            let geometry = match (row.longitude, row.latitude) {
                (Some(lon), Some(lat)) => {
                    serde_json::json!({ "type": "Point", "coordinates": [lon, lat] })
                }
                _ => serde_json::Value::Null,
            };
            serde_json::json!({
                "type": "Feature",
                "geometry": geometry,
                "properties": serde_json::to_value(row).unwrap_or_default(),
            })
        })
        .collect();
    serde_json::json!({
        "type": "FeatureCollection",
        "description": POSITION_NOTE,
        "features": features,
    })
}

/// The rows with a position as KML placemarks.
fn kml(rows: &[Row]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>sonar-landmarks detections</name>\n",
    );
    out.push_str(&format!(
        "<description>{}</description>\n",
        escape(POSITION_NOTE)
    ));
    for row in rows {
        let (Some(lon), Some(lat)) = (row.longitude, row.latitude) else {
            continue;
        };
        let name = format!(
            "{} {}{}",
            row.source,
            row.ping.map_or(String::new(), |p| format!("ping {p} ")),
            if row.landmark { "landmark" } else { "region" }
        );
        out.push_str(&format!(
            "<Placemark>\n<name>{}</name>\n<ExtendedData>\n",
            escape(&name)
        ));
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
    }
    out.push_str("</Document>\n</kml>\n");
    out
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
