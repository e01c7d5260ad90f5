//! Writing what the commands produce: every file through a temporary file in its own directory
//! and a rename, so that an interrupted or failed write never leaves half a file, and never
//! over an input.

use crate::error::CliError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks, before any work, that `output` can be written: its directory exists, and it is none
/// of `inputs`.
pub fn check_output(output: &Path, inputs: &[PathBuf]) -> Result<(), CliError> {
    let refuse = |why: &'static str| CliError::Output {
        path: output.to_path_buf(),
        why,
    };
    let dir = parent_dir(output);
    if !dir.is_dir() {
        return Err(refuse("its directory does not exist"));
    }
    if output.is_dir() {
        return Err(refuse("is a directory; name a file"));
    }
    if output.exists()
        && std::fs::OpenOptions::new()
            .write(true)
            .open(output)
            .is_err()
    {
        return Err(refuse("exists and cannot be opened for writing"));
    }
    let target = std::fs::canonicalize(output).ok();
    let same = |input: &PathBuf| {
        target.is_some() && std::fs::canonicalize(input).ok() == target || input == output
    };
    if inputs.iter().any(same) {
        return Err(refuse("is also an input; it will not be overwritten"));
    }
    Ok(())
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `path` by `write` into a temporary file beside it, then renames it into place. An
/// existing output that is not a regular file (a device such as `/dev/full`, a pipe) is
/// written directly: renaming over it would replace it.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let io = |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    };
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let mut sink = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        write(&mut sink)?;
        return sink.flush().map_err(io);
    }
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let temporary = parent_dir(path).join(format!(".{name}.{}.partial", std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&temporary).map_err(io)?;
        let mut sink = std::io::BufWriter::new(file);
        write(&mut sink)?;
        let file = sink.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&temporary, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// Writes to `output`, or to standard output when there is none.
pub fn write_to(
    output: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> Result<(), CliError>,
) -> Result<(), CliError> {
    match output {
        Some(path) => write_atomically(path, write),
        None => {
            let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
            write(&mut stdout)?;
            stdout.flush().map_err(|source| CliError::Write {
                path: "<stdout>".into(),
                source,
            })
        }
    }
}

/// `path`'s extension in lower case, which is how every output format is chosen.
pub fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The picture format `path`'s extension names, and its world file's extension.
fn picture_format(path: &Path) -> Result<(image::ImageFormat, &'static str), CliError> {
    match extension(path).as_deref() {
        Some("png") => Ok((image::ImageFormat::Png, "pgw")),
        Some("jpg" | "jpeg") => Ok((image::ImageFormat::Jpeg, "jgw")),
        Some("tif" | "tiff") => Ok((image::ImageFormat::Tiff, "tfw")),
        Some("pgm") => Ok((image::ImageFormat::Pnm, "wld")),
        _ => Err(CliError::Output {
            path: path.to_path_buf(),
            why: "has no picture extension this tool writes (.png, .jpg, .tif, .pgm)",
        }),
    }
}

/// The world file that goes with the picture `path` (`mosaic.png` → `mosaic.pgw`).
pub fn world_file_path(path: &Path) -> Result<std::path::PathBuf, CliError> {
    Ok(path.with_extension(picture_format(path)?.1))
}

/// Saves a picture in the format its extension names (PNG, JPEG, TIFF or PGM), or refuses.
pub fn save_picture(image: &image::DynamicImage, path: &Path) -> Result<(), CliError> {
    let (format, _) = picture_format(path)?;
    write_atomically(path, |sink| {
        let mut buffer = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut buffer, format)
            .map_err(|e| CliError::Encode {
                path: path.to_path_buf(),
                detail: e.to_string(),
            })?;
        sink.write_all(buffer.get_ref())
            .map_err(|source| CliError::Write {
                path: path.to_path_buf(),
                source,
            })
    })
}

/// One overlay name per input: its file stem, with `-2`, `-3`, … for later inputs whose stem
/// an earlier one already has (`a/tile.png` and `b/tile.png` → `tile`, `tile-2`).
pub fn unique_stems(inputs: &[PathBuf]) -> Vec<String> {
    let mut taken = std::collections::BTreeSet::new();
    inputs
        .iter()
        .map(|input| {
            let stem = input
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("input")
                .to_string();
            let mut candidate = stem.clone();
            let mut k = 2;
            while !taken.insert(candidate.clone()) {
                candidate = format!("{stem}-{k}");
                k += 1;
            }
            candidate
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_stems_get_distinct_overlay_names() {
        let inputs: Vec<PathBuf> = ["a/tile.png", "b/tile.png", "tile-2.png", "c/tile.tif"]
            .iter()
            .map(PathBuf::from)
            .collect();
        assert_eq!(
            unique_stems(&inputs),
            ["tile", "tile-2", "tile-2-2", "tile-3"]
        );
    }
}
