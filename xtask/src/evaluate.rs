//! `evaluate`: every requested method scored side by side on a folder of images with
//! ground-truth masks, by the counting rule of spec §8 (`crate::reproduce::classify`).
//!
//! A part is one 8-connected component of a binary mask (values 0 and one other), or one class
//! value of a class mask (0 background, 1, 2, … classes); `--ignore-class` drops classes (e.g.
//! a tank wall) from the truth. A centroid is a real object when it lies on a part (one per
//! part: a detected one when any lies on it, so that the order of the regions does not
//! matter), detected as object when its region passes the landmark rule; parts no centroid
//! lies on are false negatives, also in an image with no detections.

use crate::bootstrap::{Interval, Target, resample_totals, share_at_least, spread};
use crate::reproduce::{Counts, Truth, class_masks, classify, classify_centroids};
use crate::table::Table;
use edge_morph::{Connectivity, Mask, MaskView, label};
use image::GrayImage;
use seg_otsu::Histogram;
use sonar_detect::{Detector, Method, Preset, Segmentation};
use std::path::{Path, PathBuf};

type BoxError = Box<dyn std::error::Error>;

/// One image and its ground truth.
pub struct Scored {
    /// The image file's name.
    pub name: String,
    /// The 8-bit image.
    pub image: GrayImage,
    /// Its parts.
    pub parts: Vec<Mask>,
}

/// How a mask's values become parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaskKind {
    /// Values 0 and one other: each 8-connected component is a part.
    Binary,
    /// Class ids: each class value present is a part.
    Classes,
}

impl MaskKind {
    /// Binary when the mask holds at most one non-zero value and it is 255 (or 1), else classes.
    pub fn of(mask: &GrayImage) -> Self {
        Self::of_values(&Histogram::of(mask))
    }

    fn of_values(values: &Histogram) -> Self {
        let present: Vec<usize> = (1..256).filter(|&v| values.counts()[v] > 0).collect();
        match present[..] {
            [] | [255] | [1] => MaskKind::Binary,
            _ => MaskKind::Classes,
        }
    }
}

/// The parts of `mask`, read as `kind` (`None`: [`MaskKind::of`]), with `ignore`d classes left
/// out.
pub fn parts_of(mask: &GrayImage, kind: Option<MaskKind>, ignore: &[u8]) -> Vec<Mask> {
    let (w, h) = (mask.width() as usize, mask.height() as usize);
    let values = Histogram::of(mask);
    match kind.unwrap_or_else(|| MaskKind::of_values(&values)) {
        MaskKind::Binary => {
            let labels = label(MaskView::from_gray(mask), Connectivity::Eight);
            (1..=labels.regions.len() as u32)
                .map(|k| Mask::from_fn(w, h, |x, y| labels.labels[y * w + x] == k))
                .collect()
        }
        MaskKind::Classes => class_masks(
            mask,
            (1..=255u8).filter(|&c| values.count(c) > 0 && !ignore.contains(&c)),
        ),
    }
}

/// Loads every image of `images` with its mask from `masks` (`name.png` or `name_mask.png`, else
/// the same with the image's own extension, as datasets that ship JPEG masks do),
/// checking all of them before anything is scored: a missing mask, a size mismatch or a mask
/// that is not 8-bit grey is one error naming the file.
pub fn load(
    images: &Path,
    masks: &Path,
    kind: Option<MaskKind>,
    ignore: &[u8],
) -> Result<Vec<Scored>, BoxError> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(images)
        .map_err(|e| format!("{}: {e}", images.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && sonar_io::InputKind::is_supported(p))
        .filter(|p| {
            !p.file_stem()
                .and_then(|s| s.to_str())
                .is_some_and(|s| s.ends_with("_mask"))
        })
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(format!("{}: no images", images.display()).into());
    }
    names
        .iter()
        .map(|path| {
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default();
            let own = path.extension().and_then(|e| e.to_str()).unwrap_or("png");
            let mask_path = [
                format!("{stem}.png"),
                format!("{stem}_mask.png"),
                format!("{stem}.{own}"),
                format!("{stem}_mask.{own}"),
            ]
            .iter()
            .map(|n| masks.join(n))
            .find(|p| p.is_file())
            .ok_or_else(|| {
                format!(
                    "{}: no mask {stem}.png, {stem}_mask.png, {stem}.{own} or {stem}_mask.{own} in {}",
                    path.display(),
                    masks.display()
                )
            })?;
            let image = sonar_io::load_gray8(path, &sonar_io::Gray8Mapping::default())?;
            let mask = grey_mask(&mask_path)?;
            if mask.dimensions() != image.dimensions() {
                return Err(format!(
                    "{}: mask is {} x {}, the image is {} x {}",
                    mask_path.display(),
                    mask.width(),
                    mask.height(),
                    image.width(),
                    image.height()
                )
                .into());
            }
            Ok(Scored {
                name: path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or_default()
                    .to_string(),
                parts: parts_of(&mask, kind, ignore),
                image,
            })
        })
        .collect()
}

/// A mask as 8-bit values: grey as stored, or colour whose every pixel is grey (R = G = B, as
/// masks are often saved); colour classes, 16-bit or float masks are an error naming the file.
fn grey_mask(path: &Path) -> Result<GrayImage, BoxError> {
    let decoded = image::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let unexpected = |what: &str| -> BoxError {
        format!(
            "{}: a mask must be 8-bit grey (binary, or class ids); this one is {what}",
            path.display()
        )
        .into()
    };
    match decoded {
        image::DynamicImage::ImageLuma8(mask) => Ok(mask),
        image::DynamicImage::ImageLumaA8(_)
        | image::DynamicImage::ImageRgb8(_)
        | image::DynamicImage::ImageRgba8(_) => {
            let rgb = decoded.to_rgb8();
            if rgb.pixels().all(|p| p.0[0] == p.0[1] && p.0[1] == p.0[2]) {
                Ok(decoded.to_luma8())
            } else {
                Err(unexpected("in colour, with pixels that are not grey"))
            }
        }
        other => Err(unexpected(&format!("{:?}", other.color()))),
    }
}

/// A table of detections already made, one scored entry: its label and, per input image
/// in order, each row's centroid `(x, y)` and whether it is a landmark.
pub struct Rows {
    /// The entry's name in the tables: the rows' `method`, else the file's stem.
    pub label: String,
    /// Per input image, its rows' centroids and `landmark` values, in the file's order.
    pub images: Vec<Vec<(f64, f64, bool)>>,
}

/// The detections of the CSV `path` on `inputs`: the columns `file`, `centroid_x`,
/// `centroid_y` and `landmark` (`true` or `false`), as `sonar-landmarks detect` writes them;
/// a row's image is the input of the same file name. With a `method` column, one [`Rows`]
/// per method, in the order they first appear; with a `source` column, every row must be a
/// still image's (`image`). A missing column, a value that does not parse, a centroid off the
/// image or a file that is not among `inputs` is one error naming the file and line; images
/// with no rows have no detections.
pub fn read_rows(path: &Path, inputs: &[Scored]) -> Result<Vec<Rows>, BoxError> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    rows_from(std::io::BufReader::new(file), path, inputs)
}

/// [`read_rows`] from `source`, the contents of `path` (named in errors).
pub fn rows_from(
    source: impl std::io::Read,
    path: &Path,
    inputs: &[Scored],
) -> Result<Vec<Rows>, BoxError> {
    let at = |line: u64, what: String| -> BoxError {
        format!("{}: line {line}: {what}", path.display()).into()
    };
    let mut reader = csv::Reader::from_reader(source);
    let header = reader
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let column = |name: &str| header.iter().position(|h| h == name);
    let required = |name: &str| {
        column(name).ok_or_else(|| format!("{}: no column \"{name}\"", path.display()))
    };
    let (file, x, y, landmark) = (
        required("file")?,
        required("centroid_x")?,
        required("centroid_y")?,
        required("landmark")?,
    );
    let (method, source) = (column("method"), column("source"));
    let default_label = path
        .file_stem()
        .map_or_else(|| "rows".into(), |s| s.to_string_lossy().into_owned());
    let by_name: std::collections::HashMap<&str, usize> = inputs
        .iter()
        .enumerate()
        .map(|(k, i)| (i.name.as_str(), k))
        .collect();
    let mut entries: Vec<Rows> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
        let line = record.position().map_or(0, |p| p.line());
        let field = |k: usize| record.get(k).unwrap_or_default();
        let name = Path::new(field(file))
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let image = *by_name.get(name).ok_or_else(|| {
            at(
                line,
                format!("{:?} is not one of the images scored", field(file)),
            )
        })?;
        if let Some(k) = source.filter(|&k| field(k) != "image") {
            return Err(at(
                line,
                format!("source {:?}: masks score still images only", field(k)),
            ));
        }
        let (w, h) = inputs[image].image.dimensions();
        let coordinate = |k: usize, size: u32| -> Result<f64, BoxError> {
            let (name, text) = (&header[k], field(k));
            let v: f64 = text
                .parse()
                .map_err(|_| at(line, format!("{name} {text:?} is not a number")))?;
            // A centroid is a mean of pixel positions: within the image's first and last.
            if (0.0..=f64::from(size) - 1.0).contains(&v) {
                Ok(v)
            } else {
                Err(at(line, format!("{name} {v} lies off the {w} x {h} image")))
            }
        };
        let centroid = (coordinate(x, w)?, coordinate(y, h)?);
        let reported = match field(landmark) {
            "true" => true,
            "false" => false,
            other => {
                return Err(at(
                    line,
                    format!("landmark {other:?} is neither true nor false"),
                ));
            }
        };
        let label = method.map_or_else(|| default_label.clone(), |k| field(k).to_string());
        let entry = match entries.iter().position(|e| e.label == label) {
            Some(e) => e,
            None => {
                entries.push(Rows {
                    label,
                    images: vec![Vec::new(); inputs.len()],
                });
                entries.len() - 1
            }
        };
        entries[entry].images[image].push((centroid.0, centroid.1, reported));
    }
    if entries.is_empty() {
        entries.push(Rows {
            label: default_label,
            images: vec![Vec::new(); inputs.len()],
        });
    }
    Ok(entries)
}

/// The scores: one summary row per method, and one row per image and method.
pub struct Evaluation {
    /// TP, FN, FP, TN, PPV, recall and F1 per method.
    pub summary: Table,
    /// The same per image.
    pub per_image: Table,
    /// Each method's counts (or each table of rows', [`evaluate_rows`]), labelled as in the
    /// tables, one per image in the inputs' order.
    pub counts: Vec<(String, Vec<Counts>)>,
}

impl Evaluation {
    /// Each method's bootstrap over whole images ([`crate::bootstrap`]): 95 % intervals of PPV
    /// and recall, and the share of resamples meeting `target`; with `against`, one of the
    /// scored methods, also the share of the same resamples in which each method's PPV and
    /// recall are both at least its (and the target met too, with `target`).
    pub fn bootstrap(
        &self,
        resamples: usize,
        seed: u64,
        target: Option<Target>,
        against: Option<&str>,
    ) -> Table {
        let mut columns = vec![
            "method".to_string(),
            "resamples".into(),
            "PPV 2.5 %".into(),
            "PPV 97.5 %".into(),
            "recall 2.5 %".into(),
            "recall 97.5 %".into(),
            "target met".into(),
        ];
        if let Some(reference) = against {
            columns.push(format!("at least {reference}'s"));
            if target.is_some() {
                columns.push(format!("target and at least {reference}'s"));
            }
        }
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        let mut table = Table::new(
            "bootstrap",
            "How far the images vouch for others like them",
            &columns,
        );
        let totals: Vec<(&str, Vec<Counts>)> = self
            .counts
            .iter()
            .map(|(m, images)| (m.as_str(), resample_totals(images, resamples, seed)))
            .collect();
        let reference = against.and_then(|r| totals.iter().find(|(m, _)| *m == r));
        let share = |m: Option<f64>| m.map_or("—".into(), |m| format!("{:.1} %", 100.0 * m));
        for (method, totals) in &totals {
            let spread = spread(totals, target);
            let bound = |i: Option<Interval>, high: bool| {
                fraction(i.map(|i| if high { i.high } else { i.low }))
            };
            let (ppv, recall) = (spread.and_then(|s| s.ppv), spread.and_then(|s| s.recall));
            let mut row = vec![
                method.to_string(),
                resamples.to_string(),
                bound(ppv, false),
                bound(ppv, true),
                bound(recall, false),
                bound(recall, true),
                share(spread.and_then(|s| s.met)),
            ];
            if let Some((reference, theirs)) = reference {
                let compared = (method != reference)
                    .then(|| share_at_least(totals, theirs, target))
                    .flatten();
                row.push(share(compared.map(|c| c.0)));
                if target.is_some() {
                    row.push(share(compared.and_then(|c| c.1)));
                }
            }
            table.row(row);
        }
        table.comment = format!(
            "{resamples} resamples of the {} images with replacement (seed {seed}; the same draws for every method), each scored on its summed counts; intervals are the 2.5 % and 97.5 % quantiles.{}{}",
            self.counts.first().map_or(0, |(_, c)| c.len()),
            target.map_or(String::new(), |t| format!(
                " \"target met\": resamples with PPV at least {} and recall at least {}.",
                t.ppv, t.recall
            )),
            against.map_or(String::new(), |r| format!(
                " \"at least {r}'s\": resamples in which the method's PPV and recall are both at least {r}'s on the same draw."
            ))
        );
        table
    }
}

/// Spec §8's counts of the segmentation `s` against `truth`, as `evaluate` scores it: every
/// region that stands alone is a centroid, detected as object when the detector reports it;
/// a fragment merged into another detection is no centroid of its own.
pub fn counts_of(s: &Segmentation, truth: &Truth) -> Counts {
    let classified = classify(&s.regions.regions, truth, |k| {
        s.stands_alone(k).then(|| s.is_detection(k))
    });
    Counts::of(&classified, truth.parts())
}

/// What a detector is set to, beyond its method and preset.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Settings {
    /// The improved Otsu's limit on N_x, replacing the preset's.
    pub limit: Option<usize>,
    /// The opening, landmark rule, flattening and rejection steps, replacing the method's own.
    pub overrides: sonar_detect::Overrides,
}

/// Scores `methods` with `preset` and `settings` on `inputs`.
pub fn evaluate(
    inputs: &[Scored],
    preset: Preset,
    settings: Settings,
    methods: &[Method],
) -> Result<Evaluation, BoxError> {
    let truths: Vec<Truth> = inputs
        .iter()
        .map(|i| Truth::Parts(i.parts.clone()))
        .collect();
    let mut entries = Vec::with_capacity(methods.len());
    for &method in methods {
        let mut params = sonar_detect::ImprovedOtsuParams::preset(preset);
        params.limit = settings.limit.unwrap_or(params.limit);
        let detector = Detector::new(method, preset)
            .with_params(params)
            .with_overrides(&settings.overrides)?;
        let (mut fired, mut has_rule) = (0, false);
        let mut images = Vec::with_capacity(inputs.len());
        for (input, truth) in inputs.iter().zip(&truths) {
            let s = detector.segment(&input.image)?;
            fired += usize::from(s.rule.is_some_and(|r| r.fired));
            has_rule |= s.rule.is_some();
            images.push(counts_of(&s, truth));
        }
        entries.push(Entry {
            label: method.to_string(),
            images,
            fired: has_rule.then_some(fired),
        });
    }
    Ok(tabulate(
        &format!("Detection scores, preset {preset}"),
        "a region that passes the landmark rule (at least 4·x pixels; x for recommended on fls) and is not rejected as clutter is detected as object; a fragment merged into a stronger one of its echo is no centroid of its own",
        inputs,
        entries,
    ))
}

/// Scores tables of detections already made (`rows`, from [`read_rows`]) on `inputs`, by the
/// same rule as [`evaluate`]: each row is a centroid, detected as object when its `landmark`
/// is true. Each of `rows` must hold one list per input, as [`read_rows`] gives them.
pub fn evaluate_rows(inputs: &[Scored], rows: Vec<Rows>) -> Result<Evaluation, BoxError> {
    if let Some(r) = rows.iter().find(|r| r.images.len() != inputs.len()) {
        return Err(format!(
            "rows {:?}: {} lists of centroids for {} images",
            r.label,
            r.images.len(),
            inputs.len()
        )
        .into());
    }
    let entries = rows
        .into_iter()
        .map(|r| Entry {
            images: inputs
                .iter()
                .zip(&r.images)
                .map(|(input, centroids)| {
                    Counts::of(
                        &classify_centroids(centroids, &input.parts),
                        input.parts.len(),
                    )
                })
                .collect(),
            label: r.label,
            fired: None,
        })
        .collect();
    Ok(tabulate(
        "Detection scores of the rows given",
        "a row whose landmark is true is detected as object (a fragment that `detect` merged into its echo's strongest is a row, not detected)",
        inputs,
        entries,
    ))
}

/// One scored method or table of rows: its per-image counts.
struct Entry {
    label: String,
    images: Vec<Counts>,
    /// Images on which the improved Otsu's rule fired, for methods that have it.
    fired: Option<usize>,
}

/// The summary and per-image tables of `entries` on `inputs`; `detected` says, for the
/// summary's comment, what counts as detected as object.
fn tabulate(title: &str, detected: &str, inputs: &[Scored], entries: Vec<Entry>) -> Evaluation {
    const COLUMNS: [&str; 10] = [
        "method",
        "images",
        "TP",
        "FN",
        "FP",
        "TN",
        "PPV",
        "recall",
        "F1",
        "rule fired",
    ];
    let mut summary = Table::new("evaluation", title, &COLUMNS);
    let mut per_image = Table::new(
        "evaluation_per_image",
        "Detection scores per image",
        &["image", "parts", "method", "TP", "FN", "FP", "TN"],
    );
    let mut counts = Vec::with_capacity(entries.len());
    for entry in entries {
        for (input, c) in inputs.iter().zip(&entry.images) {
            per_image.row(vec![
                input.name.clone(),
                input.parts.len().to_string(),
                entry.label.clone(),
                c.true_positives.to_string(),
                c.false_negatives.to_string(),
                c.false_positives.to_string(),
                c.true_negatives.to_string(),
            ]);
        }
        let total: Counts = entry.images.iter().sum();
        summary.row(vec![
            entry.label.clone(),
            inputs.len().to_string(),
            total.true_positives.to_string(),
            total.false_negatives.to_string(),
            total.false_positives.to_string(),
            total.true_negatives.to_string(),
            fraction(total.ppv_value()),
            fraction(total.recall()),
            fraction(total.f1()),
            entry
                .fired
                .map_or("—".into(), |fired| format!("{fired} of {}", inputs.len())),
        ]);
        counts.push((entry.label, entry.images));
    }
    summary.comment = format!(
        "{} images, {} parts. Counting rule of spec §8: a centroid on a part is a real object (one per part: a detected one when any lies on it), {detected}; parts without a centroid are FN. \"rule fired\": images where the improved Otsu's N_x exceeded its limit, so that it refined Otsu's threshold.",
        inputs.len(),
        inputs.iter().map(|i| i.parts.len()).sum::<usize>()
    );
    Evaluation {
        summary,
        per_image,
        counts,
    }
}

fn fraction(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{v:.3}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_masks_split_into_components_and_class_masks_into_classes() {
        let binary = GrayImage::from_fn(10, 4, |x, _| {
            image::Luma([if x == 1 || x == 7 { 255 } else { 0 }])
        });
        assert_eq!(MaskKind::of(&binary), MaskKind::Binary);
        assert_eq!(parts_of(&binary, None, &[]).len(), 2);
        // Two objects of class 3 and a wall of class 11: two parts, one with the wall ignored.
        let classes = GrayImage::from_fn(10, 4, |x, _| {
            image::Luma([match x {
                1 | 7 => 3,
                9 => 11,
                _ => 0,
            }])
        });
        assert_eq!(MaskKind::of(&classes), MaskKind::Classes);
        assert_eq!(parts_of(&classes, None, &[]).len(), 2);
        assert_eq!(parts_of(&classes, None, &[11]).len(), 1);
        // One class read as classes is one part, however many components it has.
        assert_eq!(parts_of(&binary, Some(MaskKind::Classes), &[]).len(), 1);
    }
}
