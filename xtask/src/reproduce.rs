//! `reproduce-paper`: the paper's segmentation steps on each input, and their tables.
//!
//! Inputs: the synthetic ship, branch and body scenes (`sim_world::scene`, seed 1; ground truth
//! = their part label images), the Scotsman wreck (starboard waterfall read from the XTF with
//! the default 8-bit mapping; high-resolution preset; ground truth = OpenSidescan's labelled hit
//! point) and the ten SDVDs mannequin side-scan tiles (low-resolution preset; ground truth =
//! their masks).
//!
//! Counting rule (spec §8, DECISION): every region left by Algorithm 2 gives one centroid. It is
//! "real object" when it lies inside a ground-truth mask (for the Scotsman's single hit point:
//! when the hit lies inside the region's bounding box, OpenSidescan's own rule), at most one per
//! part, a detected one when any lies on the part (so the counts do not depend on the order the
//! regions are listed in); "detected as object" when the region's area is at least `4·x`.
//! Missing parts are FN.
//! The true positives are the landmarks handed to the SLAM step (`crate::slam`).

use crate::paper::{PAPER, PaperImage};
use edge_morph::{Algorithm2Output, Algorithm2Params, Mask, MaskView, Region, landmark_centroids};
use image::GrayImage;
use seg_baselines::{BradleyRoth, Iterative, LocalThreshold, MaxEntropy};
use seg_otsu::{
    GlobalThreshold, Histogram, ImprovedOtsuParams, ImprovedOtsuReport, Otsu, improved_otsu,
};
use sim_world::scene::{Scene, ScenePreset};
use sonar_detect::{LandmarkRule, Method, Preset};
use sonar_io::xtf::{SampleOrder, read_waterfalls};
use sonar_io::{Gray8Mapping, Raster, load_raster};
use std::path::{Path, PathBuf};

/// What an input's objects are known by.
pub enum Truth {
    /// One labelled point `(x, y)` (column, row).
    Point(f64, f64),
    /// One mask per object part.
    Parts(Vec<Mask>),
}

impl Truth {
    /// One mask per part of a label image, `labels` holding each pixel's part id (0 for
    /// none), for each of `ids`: a synthetic scene's ground truth.
    pub fn of_labels(labels: &GrayImage, ids: impl IntoIterator<Item = u8>) -> Self {
        Truth::Parts(class_masks(labels, ids))
    }

    /// How many ground-truth parts there are.
    pub fn parts(&self) -> usize {
        match self {
            Truth::Point(..) => 1,
            Truth::Parts(masks) => masks.len(),
        }
    }
}

/// The mask of each of `ids` in the label image `labels` (a pixel is in it when its value is
/// the id): a scene's parts, or a class mask's classes.
pub fn class_masks(labels: &GrayImage, ids: impl IntoIterator<Item = u8>) -> Vec<Mask> {
    let (w, h) = (labels.width() as usize, labels.height() as usize);
    let raw = labels.as_raw();
    ids.into_iter()
        .map(|id| Mask::from_fn(w, h, |x, y| raw[y * w + x] == id))
        .collect()
}

/// One image to reproduce the paper's steps on.
pub struct Input {
    /// Name in the tables.
    pub name: String,
    /// The paper image it stands in for.
    pub paper: &'static PaperImage,
    /// Improved-Otsu preset.
    pub preset: Preset,
    /// The 8-bit image.
    pub image: GrayImage,
    /// Ground truth.
    pub truth: Truth,
}

/// The Scotsman wreck's starboard waterfall in 8 bits (default mapping), and OpenSidescan's
/// labelled hit `(x, y)` on it.
pub fn scotsman_starboard(
    fixtures: &Path,
) -> Result<(GrayImage, (f64, f64)), Box<dyn std::error::Error>> {
    let waterfalls = read_waterfalls(fixtures.join("xtf/scotsman-iver2.xtf"), SampleOrder::Stored)?;
    let stbd = waterfalls
        .channels
        .iter()
        .find(|c| c.channel_number == 1)
        .ok_or("no starboard channel")?;
    let hit = std::fs::read_to_string(fixtures.join("xtf/scotsman-iver2.xtf.hits"))?;
    let fields: Vec<f64> = hit
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let [_, x, y] = fields[..] else {
        return Err("hits file: expected `channel x y`".into());
    };
    Ok((stbd.image.to_gray8(&Gray8Mapping::default())?, (x, y)))
}

/// Loads the bundled real inputs from `fixtures`.
pub fn real_inputs(fixtures: &Path) -> Result<Vec<Input>, Box<dyn std::error::Error>> {
    let (image, (x, y)) = scotsman_starboard(fixtures)?;
    let mut inputs = vec![Input {
        name: "Scotsman wreck, starboard (XTF)".into(),
        paper: &PAPER[0],
        preset: Preset::HighResSss,
        image,
        truth: Truth::Point(x, y),
    }];
    let dir = fixtures.join("reference/inputs");
    let mut tiles: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            n.starts_with("sdvds_") && !n.ends_with("_mask.png")
        })
        .collect();
    tiles.sort();
    for tile in tiles {
        let stem = tile
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or("tile name")?
            .to_string();
        let mask_path = dir.join(format!("{stem}_mask.png"));
        let (Raster::Gray8(image), Raster::Gray8(mask)) =
            (load_raster(&tile)?, load_raster(&mask_path)?)
        else {
            return Err(format!("{stem}: 8-bit tile and mask expected").into());
        };
        inputs.push(Input {
            name: format!("mannequin {}", stem.trim_start_matches("sdvds_")),
            paper: &PAPER[1],
            preset: Preset::LowResSss,
            image,
            truth: Truth::Parts(vec![MaskView::from_gray(&mask).to_mask()]),
        });
    }
    Ok(inputs)
}

/// The synthetic ship, branch and body scenes (`sim_world::scene`) for `seed`, with their
/// ground-truth parts.
pub fn synthetic_inputs(seed: u64) -> Result<Vec<(Input, Scene)>, Box<dyn std::error::Error>> {
    let presets = [Preset::HighResSss, Preset::LowResSss, Preset::Fls];
    ScenePreset::ALL
        .iter()
        .zip(presets)
        .zip(&PAPER)
        .map(|((scene_preset, preset), paper)| {
            let scene = scene_preset.generate(seed)?;
            let input = Input {
                name: format!("synthetic {} (seed {seed})", scene_preset.name()),
                paper,
                preset,
                image: scene.image.clone(),
                truth: Truth::of_labels(&scene.labels, scene.parts.iter().map(|p| p.id)),
            };
            Ok((input, scene))
        })
        .collect()
}

/// Real-versus-detected counts (the paper's 2×2 tables).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Real object detected as object.
    pub true_positives: u32,
    /// Real object detected as non-object, or missed.
    pub false_negatives: u32,
    /// Real non-object detected as object.
    pub false_positives: u32,
    /// Real non-object detected as non-object.
    pub true_negatives: u32,
}

/// Counts summed cell by cell.
impl<'a> std::iter::Sum<&'a Counts> for Counts {
    fn sum<I: Iterator<Item = &'a Counts>>(counts: I) -> Self {
        counts.fold(Counts::default(), |mut total, c| {
            total.add(c);
            total
        })
    }
}

impl Counts {
    /// All four counts.
    pub fn total(&self) -> u32 {
        self.true_positives + self.false_negatives + self.false_positives + self.true_negatives
    }

    /// Adds `o` cell by cell.
    pub fn add(&mut self, o: &Counts) {
        self.true_positives += o.true_positives;
        self.false_negatives += o.false_negatives;
        self.false_positives += o.false_positives;
        self.true_negatives += o.true_negatives;
    }

    fn ratio(a: u32, b: u32) -> String {
        if b == 0 {
            "—".into()
        } else {
            format!("{:.1} %", 100.0 * f64::from(a) / f64::from(b))
        }
    }

    /// PPV as a fraction; `None` when nothing was detected as object.
    pub fn ppv_value(&self) -> Option<f64> {
        (self.true_positives + self.false_positives > 0).then(|| {
            f64::from(self.true_positives) / f64::from(self.true_positives + self.false_positives)
        })
    }

    /// Recall = TP / (TP + FN); `None` when there is no real object.
    pub fn recall(&self) -> Option<f64> {
        let real = self.true_positives + self.false_negatives;
        (real > 0).then(|| f64::from(self.true_positives) / f64::from(real))
    }

    /// F1, the harmonic mean of PPV and recall; `None` when either is undefined or both 0.
    pub fn f1(&self) -> Option<f64> {
        let (p, r) = (self.ppv_value()?, self.recall()?);
        (p + r > 0.0).then(|| 2.0 * p * r / (p + r))
    }

    /// PPV = TP / (TP + FP).
    pub fn ppv(&self) -> String {
        Self::ratio(
            self.true_positives,
            self.true_positives + self.false_positives,
        )
    }

    /// FPR = FP / (FP + TN).
    pub fn fpr(&self) -> String {
        Self::ratio(
            self.false_positives,
            self.false_positives + self.true_negatives,
        )
    }
}

/// Everything computed for one input (no timings: those are never snapshotted).
pub struct InputReport {
    /// Input name.
    pub name: String,
    /// `(width, height)`.
    pub size: (u32, u32),
    /// The five levels in the paper's order (improved Otsu: T* on the original scale).
    pub thresholds: [f64; 5],
    /// The preset's small-contour size `x` (N_x, Algorithm 2's area opening).
    pub small_contour_size: u64,
    /// The improved Otsu's report.
    pub improved: ImprovedOtsuReport,
    /// Algorithm 2 on the improved-Otsu binary, and on the maximum-entropy binary.
    pub algorithm2: [Algorithm2Output; 2],
    /// Each region classified, for improved Otsu, then maximum entropy.
    pub classified: [Vec<Classified>; 2],
    /// Counts for improved Otsu, then maximum entropy.
    pub counts: [Counts; 2],
}

/// Runs every step on one input.
pub fn reproduce(input: &Input) -> Result<InputReport, Box<dyn std::error::Error>> {
    let hist = Histogram::of(&input.image);
    let otsu = Otsu::default().level(&hist)?;
    let local = BradleyRoth::default().surface(&input.image)?.mean_level();
    let iterative = Iterative.level(&hist)?;
    let max_entropy = MaxEntropy.level(&hist)?;
    let params = ImprovedOtsuParams::preset(input.preset);
    let improved = improved_otsu(&input.image, &params)?;
    let alg2 = Algorithm2Params::with_min_area(params.small_contour_size);
    let on_improved = landmark_centroids(improved.binary.view(), &alg2)?;
    let on_max_entropy = landmark_centroids(max_entropy.binarize(&input.image).view(), &alg2)?;
    let rule = LandmarkRule::for_open_area(params.small_contour_size);
    let classified = [
        classify(&on_improved.regions, &input.truth, |k| {
            Some(rule.accepts(&on_improved.regions[k]))
        }),
        classify(&on_max_entropy.regions, &input.truth, |k| {
            Some(rule.accepts(&on_max_entropy.regions[k]))
        }),
    ];
    let counts = [
        Counts::of(&classified[0], input.truth.parts()),
        Counts::of(&classified[1], input.truth.parts()),
    ];
    Ok(InputReport {
        name: input.name.clone(),
        size: input.image.dimensions(),
        thresholds: [
            otsu.value(),
            local,
            iterative.value(),
            max_entropy.value(),
            improved.refined_on_original,
        ],
        small_contour_size: params.small_contour_size,
        improved,
        algorithm2: [on_improved, on_max_entropy],
        classified,
        counts,
    })
}

/// One Algorithm 2 region under the counting rule of the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Classified {
    /// Index into the regions classified.
    pub region: usize,
    /// The ground-truth part it counts for ("real object"), if any.
    pub part: Option<usize>,
    /// Whether it passes the landmark rule (area ≥ 4·x): "detected as object".
    pub detected: bool,
}

/// The counting rule of the module docs, region by region; `detected(k)` says whether region
/// `k` is detected as object (the landmark rule, or a detector's own decision), or `None`
/// when it is no centroid of its own (a fragment merged into another detection), which is
/// left out. A part's one "real object" centroid is a detected one when any lies on it, so the
/// counts do not depend on the order the regions are listed in: a part with a detection on it
/// is found even when a smaller, rejected region on it comes first (as it does, for instance,
/// in the same tile flipped top to bottom).
pub fn classify(
    regions: &[Region],
    truth: &Truth,
    detected: impl Fn(usize) -> Option<bool>,
) -> Vec<Classified> {
    claim(
        regions
            .iter()
            .enumerate()
            .filter_map(|(region, r)| Some((region, part_under(r, truth), detected(region)?))),
        truth.parts(),
    )
}

/// [`classify`] for centroids alone, each `(x, y, detected)`: rows of a detections table.
/// `truth` is a set of part masks, on which each centroid is looked up rounded to the nearest
/// pixel (a centroid outside the masks lies on no part).
pub fn classify_centroids(centroids: &[(f64, f64, bool)], truth: &[Mask]) -> Vec<Classified> {
    claim(
        centroids
            .iter()
            .enumerate()
            .map(|(k, &(x, y, detected))| (k, part_at(truth, x, y), detected)),
        truth.len(),
    )
}

/// The claims of [`classify`]: each `(index, part under it, detected)`, a detected centroid
/// taking its part before a rejected one, then the first in order.
fn claim(
    located: impl Iterator<Item = (usize, Option<usize>, bool)>,
    parts: usize,
) -> Vec<Classified> {
    let located: Vec<(usize, Option<usize>, bool)> = located.collect();
    let mut claimant = vec![None; parts];
    for detections_first in [true, false] {
        for (i, &(_, on, detected)) in located.iter().enumerate() {
            if let Some(part) = on.filter(|_| detected == detections_first) {
                claimant[part].get_or_insert(i);
            }
        }
    }
    located
        .iter()
        .enumerate()
        .map(|(i, &(region, on, detected))| Classified {
            region,
            part: on.filter(|&p| claimant[p] == Some(i)),
            detected,
        })
        .collect()
}

/// The part whose mask holds `(x, y)` rounded to the nearest pixel, if any.
fn part_at(masks: &[Mask], x: f64, y: f64) -> Option<usize> {
    let (x, y) = (x.round(), y.round());
    if !(x >= 0.0 && y >= 0.0) {
        return None;
    }
    masks.iter().position(|m| m.get(x as usize, y as usize))
}

/// The ground-truth part region `r` lies on, if any: its centroid (rounded to the nearest
/// pixel) on a part's mask, or, for a single hit point, the point inside its bounding box.
fn part_under(r: &Region, truth: &Truth) -> Option<usize> {
    match truth {
        Truth::Point(x, y) => {
            let inside = *x >= r.min_x as f64
                && *x <= r.max_x as f64
                && *y >= r.min_y as f64
                && *y <= r.max_y as f64;
            inside.then_some(0)
        }
        Truth::Parts(masks) => {
            let (cx, cy) = r.centroid();
            part_at(masks, cx, cy)
        }
    }
}

impl Counts {
    /// The 2×2 counts of `classified` regions against `parts` ground-truth parts.
    pub fn of(classified: &[Classified], parts: usize) -> Self {
        let mut c = Counts::default();
        for k in classified {
            match (k.part.is_some(), k.detected) {
                (true, true) => c.true_positives += 1,
                (true, false) => c.false_negatives += 1,
                (false, true) => c.false_positives += 1,
                (false, false) => c.true_negatives += 1,
            }
        }
        let found = classified.iter().filter(|k| k.part.is_some()).count();
        c.false_negatives += (parts - found) as u32;
        c
    }
}

/// The paper's five methods, in its order (Tables 1–3).
pub const TIMED_METHODS: [Method; 5] = [
    Method::Otsu,
    Method::Local,
    Method::Iterative,
    Method::MaxEntropy,
    Method::ImprovedOtsu,
];

/// Median seconds of `repeats` runs of each of [`TIMED_METHODS`]' whole segmentation of
/// `image` (the binary and its level).
pub fn timings(input: &Input, repeats: usize) -> Result<[f64; 5], Box<dyn std::error::Error>> {
    let image = &input.image;
    let params = ImprovedOtsuParams::preset(input.preset);
    let median = |f: &dyn Fn() -> Result<(), Box<dyn std::error::Error>>| -> Result<f64, Box<dyn std::error::Error>> {
        f()?; // warm-up
        let mut t = Vec::with_capacity(repeats);
        for _ in 0..repeats.max(1) {
            let start = std::time::Instant::now();
            f()?;
            t.push(start.elapsed().as_secs_f64());
        }
        t.sort_by(f64::total_cmp);
        Ok(t[t.len() / 2])
    };
    let mut medians = [0.0; 5];
    for (median_of, method) in medians.iter_mut().zip(TIMED_METHODS) {
        *median_of = median(&|| {
            std::hint::black_box(method.threshold(image, input.preset, &params)?);
            Ok(())
        })?;
    }
    Ok(medians)
}

/// Writes the binaries and Algorithm 2 overlays of `report` as PNGs into `dir`, and returns the
/// two centroid overlays (improved Otsu, maximum entropy) with their file stems.
pub fn pictures(
    report: &InputReport,
    input: &Input,
    dir: &Path,
) -> Result<Vec<(String, image::RgbImage)>, Box<dyn std::error::Error>> {
    let stem = file_stem(&report.name);
    let mut overlays = Vec::new();
    for (k, method) in ["improved_otsu", "max_entropy"].iter().enumerate() {
        let out = &report.algorithm2[k];
        sonar_io::save_gray_png(
            &out.filled.to_gray(),
            dir.join(format!("{stem}_{method}_algorithm2.png")),
        )?;
        let marks: Vec<sonar_io::Annotation> = out.regions.iter().map(Into::into).collect();
        let overlay = sonar_io::draw_overlay(&input.image, &marks);
        let name = format!("{stem}_{method}_centroids");
        sonar_io::save_rgb_png(&overlay, dir.join(format!("{name}.png")))?;
        overlays.push((name, overlay));
    }
    sonar_io::save_gray_png(
        &report.improved.binary.to_gray(),
        dir.join(format!("{stem}_improved_otsu_binary.png")),
    )?;
    Ok(overlays)
}

/// `name` with every character but ASCII letters and digits replaced by `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A region of one pixel at `(x, y)`.
    fn pixel(x: usize, y: usize) -> Region {
        Region {
            area: 1,
            sum_x: x as u64,
            sum_y: y as u64,
            min_x: x,
            min_y: y,
            max_x: x,
            max_y: y,
            first_pixel_column_major: (x, y),
        }
    }

    #[test]
    fn a_detection_on_a_part_finds_it_whichever_region_comes_first() {
        let part = Mask::from_fn(8, 8, |x, _| x < 4);
        let truth = Truth::Parts(vec![part]);
        // A rejected fragment and a detection on the part, a detection off it.
        let regions = [pixel(1, 1), pixel(2, 5), pixel(6, 6)];
        let detected = [false, true, true];
        let forward = classify(&regions, &truth, |k| Some(detected[k]));
        let reversed: Vec<Region> = regions.iter().rev().copied().collect();
        let backward = classify(&reversed, &truth, |k| Some(detected[2 - k]));
        for c in [Counts::of(&forward, 1), Counts::of(&backward, 1)] {
            assert_eq!(
                (
                    c.true_positives,
                    c.false_negatives,
                    c.false_positives,
                    c.true_negatives
                ),
                (1, 0, 1, 1)
            );
        }
        assert_eq!(forward[1].part, Some(0));
        assert_eq!(forward[0].part, None);
    }

    #[test]
    fn a_part_with_only_rejected_regions_on_it_is_one_false_negative() {
        let truth = Truth::Parts(vec![Mask::from_fn(8, 8, |_, y| y < 4)]);
        let regions = [pixel(1, 1), pixel(5, 2), pixel(3, 7)];
        let c = Counts::of(&classify(&regions, &truth, |_| Some(false)), 1);
        assert_eq!((c.false_negatives, c.true_negatives), (1, 2));
        // A merged fragment (no centroid of its own) is left out.
        let c = Counts::of(
            &classify(&regions, &truth, |k| (k != 0).then_some(false)),
            1,
        );
        assert_eq!((c.false_negatives, c.true_negatives), (1, 1));
    }

    proptest::proptest! {
        /// Centroids in any order count alike; every part is a true positive or a false
        /// negative, and every detected centroid not a true positive is a false one.
        #[test]
        fn centroids_count_alike_in_any_order(
            centroids in proptest::collection::vec(
                (0.0..12.0f64, 0.0..9.0f64, proptest::bool::ANY),
                0..24,
            ),
            rotation in 0usize..24,
        ) {
            let parts = [
                Mask::from_fn(12, 9, |x, y| x < 5 && y < 4),
                Mask::from_fn(12, 9, |x, _| x == 8),
            ];
            let counts = |c: &[(f64, f64, bool)]| Counts::of(&classify_centroids(c, &parts), 2);
            let forward = counts(&centroids);
            let mut turned = centroids.clone();
            let shift = rotation.min(turned.len());
            turned.rotate_left(shift);
            let backward: Vec<_> = centroids.iter().rev().copied().collect();
            proptest::prop_assert_eq!(counts(&turned), forward);
            proptest::prop_assert_eq!(counts(&backward), forward);
            proptest::prop_assert_eq!(forward.true_positives + forward.false_negatives, 2);
            let detected = centroids.iter().filter(|c| c.2).count() as u32;
            proptest::prop_assert_eq!(forward.false_positives, detected - forward.true_positives);
        }
    }
}
