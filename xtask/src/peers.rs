//! `bench-peers`: our pipeline against OpenCV and scikit-image, on the same images, in the
//! same run, one process per (library, image), single thread.
//!
//! Each side runs the same three stages (see `xtask/peers/peers.py` for the peers' closest
//! functions and where they differ): `otsu` (histogram, level, binary), `improved` (the whole
//! improved-Otsu rule, its Otsu included) and `algorithm2` (area opening, [bridge: ours only],
//! 3×3 dilation, hole filling, regions with centroids). The pipeline is `improved` +
//! `algorithm2`. Each process reports every timed run (after one warm-up), its results (so a
//! reader sees that the jobs agree) and its peak resident memory (`VmHWM`). Then the job runs
//! as whole processes, three times each, ours (the release CLI) and OpenCV's (the script with
//! its interpreter and imports) in turn, timed from start to exit by `peers.py whole`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

type BoxError = Box<dyn std::error::Error>;

/// Rounds per image of our worker process and OpenCV's, in turn, whose runs are pooled
/// ([`Measurement::pooled`]): this VM's speed drifted by 20 % within minutes, and with one
/// process each the two libraries were timed in different phases of it. scikit-image runs
/// once (no target depends on it).
pub const ROUNDS: usize = 3;

/// The stages, in order.
pub const STAGES: [&str; 3] = ["otsu", "improved", "algorithm2"];

/// What one process measured on one image.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Measurement {
    /// Library versions (`opencv`, `scikit-image`, `numpy`, …); ours: `sonar-landmarks`.
    pub versions: BTreeMap<String, String>,
    /// `otsu` (grey level), `n_x`, `t_star` (grey level on the J scale), `regions`.
    pub results: BTreeMap<String, f64>,
    /// Seconds of each timed run, per stage.
    pub seconds: BTreeMap<String, Vec<f64>>,
    /// Peak resident set size of the process, bytes.
    pub peak_rss_bytes: Option<u64>,
    /// Ours only: seconds for the pipeline on two copies of the image at once (rayon), per run.
    #[serde(default)]
    pub two_at_once: Vec<f64>,
    /// Ours only: seconds for the whole pipeline on one image with its row bands on two
    /// threads, each run right after one of [`Measurement::one_thread`].
    #[serde(default)]
    pub two_threads: Vec<f64>,
    /// Ours only: seconds for the whole pipeline on one image on one thread, timed as
    /// [`Measurement::two_threads`] is (one call of both stages, their buffers allocated
    /// afresh), and in turn with it, so that the host's load falls on both alike.
    #[serde(default)]
    pub one_thread: Vec<f64>,
    /// Ours only: the share of the machine's CPU time that its host took (steal) while
    /// [`Measurement::one_thread`] and [`Measurement::two_threads`] ran, where the kernel
    /// reports it: a virtual machine whose host runs its second core part time cannot show a
    /// two-thread speed-up, whatever the code does.
    #[serde(default)]
    pub steal_during_threads: Option<f64>,
}

/// One whole process, timed from its start to its exit by `peers.py whole`.
#[derive(Clone, Copy, Debug, Deserialize)]
pub struct WholeRun {
    /// Wall seconds.
    pub seconds: f64,
    /// Peak resident memory, bytes.
    pub peak_rss_bytes: u64,
}

/// The job as whole processes, run alternately: our CLI and the OpenCV script.
#[derive(Clone, Debug, Default)]
pub struct WholeProcesses {
    /// `sonar-landmarks detect` with the paper's method, one thread.
    pub ours: Vec<WholeRun>,
    /// `peers.py opencv IMAGE 0 …`: the interpreter, its imports, the image read, one run.
    pub opencv: Vec<WholeRun>,
}

/// Median and range of `v` (sorted copy).
pub fn summary(v: &[f64]) -> Option<(f64, f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    Some((s[s.len() / 2], s[0], s[s.len() - 1]))
}

impl Measurement {
    /// The runs of several rounds of one job, as one measurement: every timed run of every
    /// round, the largest peak and the rounds' mean steal. Fails if the rounds' results (Otsu
    /// level, N_x, T*, regions) or versions differ, or if there is no round.
    pub fn pooled(rounds: Vec<Measurement>) -> Result<Measurement, String> {
        let mut rounds = rounds.into_iter();
        let mut pooled = rounds.next().ok_or("no round to pool")?;
        let mut steals: Vec<f64> = pooled.steal_during_threads.into_iter().collect();
        for round in rounds {
            if round.results != pooled.results || round.versions != pooled.versions {
                return Err(format!(
                    "the rounds disagree: {:?} ({:?}) against {:?} ({:?})",
                    round.results, round.versions, pooled.results, pooled.versions
                ));
            }
            for (stage, seconds) in round.seconds {
                pooled.seconds.entry(stage).or_default().extend(seconds);
            }
            pooled.peak_rss_bytes = pooled.peak_rss_bytes.max(round.peak_rss_bytes);
            pooled.two_at_once.extend(round.two_at_once);
            pooled.two_threads.extend(round.two_threads);
            pooled.one_thread.extend(round.one_thread);
            steals.extend(round.steal_during_threads);
        }
        pooled.steal_during_threads =
            (!steals.is_empty()).then(|| steals.iter().sum::<f64>() / steals.len() as f64);
        Ok(pooled)
    }

    /// Median seconds of `stage`; `pipeline` is the sum of the medians of `improved` and
    /// `algorithm2`.
    pub fn median(&self, stage: &str) -> Option<f64> {
        if stage == "pipeline" {
            return Some(self.median("improved")? + self.median("algorithm2")?);
        }
        summary(self.seconds.get(stage)?).map(|s| s.0)
    }
}

/// The peak resident memory of this process (`VmHWM` of `/proc/self/status`), bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// `(steal, total)` jiffies over all CPUs since boot, from the first line of `/proc/stat`
/// (`cpu user nice system idle iowait irq softirq steal …`).
pub fn cpu_steal_and_total() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let fields: Vec<u64> = stat
        .lines()
        .next()?
        .strip_prefix("cpu ")?
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    // Guest time (fields 9 and 10) is already counted in user and nice.
    Some((*fields.get(7)?, fields.iter().take(8).sum()))
}

/// The share of CPU time stolen between two [`cpu_steal_and_total`] readings.
pub fn steal_share(before: Option<(u64, u64)>, after: Option<(u64, u64)>) -> Option<f64> {
    let ((steal0, total0), (steal1, total1)) = (before?, after?);
    let total = total1.checked_sub(total0).filter(|&t| t > 0)?;
    Some(steal1.saturating_sub(steal0) as f64 / total as f64)
}

/// Our side, in this process: the three stages on `image`, `repeats` timed runs each. The
/// improved stage keeps its buffers in a [`seg_otsu::Workspace`] from run to run (one per
/// thread), as a batch does; OpenCV's side reuses its freed arrays through its allocator.
pub fn measure_ours(image: &Path, repeats: usize) -> Result<Measurement, BoxError> {
    use edge_morph::{Algorithm2Params, landmark_centroids};
    use seg_otsu::{
        GlobalThreshold, ImprovedOtsuParams, Otsu, Preset, Workspace, improved_otsu,
        improved_otsu_with,
    };
    use std::sync::Mutex;
    let image = sonar_io::load_gray8(image, &sonar_io::Gray8Mapping::default())?;
    let params = ImprovedOtsuParams::preset(Preset::HighResSss);
    let alg2 = Algorithm2Params::with_min_area(params.small_contour_size);
    let report = improved_otsu(&image, &params)?;
    let regions = landmark_centroids(report.binary.view(), &alg2)?
        .regions
        .len();
    let once = |f: &dyn Fn() -> Result<(), BoxError>| -> Result<f64, BoxError> {
        let start = std::time::Instant::now();
        f()?;
        Ok(start.elapsed().as_secs_f64())
    };
    let timed = |f: &dyn Fn() -> Result<(), BoxError>| -> Result<Vec<f64>, BoxError> {
        f()?;
        (0..repeats).map(|_| once(f)).collect()
    };
    // Both stages on `params.threads` threads (the row bands of Canny, N_x and Algorithm 2's
    // labelling).
    let workspaces = [(); 2].map(|_| Mutex::new(Workspace::default()));
    let pipeline_on = |params: &ImprovedOtsuParams, workspace: &Mutex<Workspace>| {
        let mut workspace = workspace.lock().map_err(|e| e.to_string())?;
        let r = improved_otsu_with(&image, params, &mut workspace).map_err(|e| e.to_string())?;
        let alg2 = Algorithm2Params {
            threads: params.threads,
            ..alg2
        };
        std::hint::black_box(
            landmark_centroids(r.binary.view(), &alg2).map_err(|e| e.to_string())?,
        );
        Ok::<(), String>(())
    };
    let pipeline_with = |params: &ImprovedOtsuParams| pipeline_on(params, &workspaces[0]);
    let mut seconds = BTreeMap::new();
    seconds.insert(
        "otsu".into(),
        timed(&|| {
            let level = Otsu::default().level_of(&image)?;
            std::hint::black_box(level.binarize(&image));
            Ok(())
        })?,
    );
    seconds.insert(
        "improved".into(),
        timed(&|| {
            let mut workspace = workspaces[0].lock().map_err(|e| e.to_string())?;
            std::hint::black_box(improved_otsu_with(&image, &params, &mut workspace)?);
            Ok(())
        })?,
    );
    seconds.insert(
        "algorithm2".into(),
        timed(&|| {
            std::hint::black_box(landmark_centroids(report.binary.view(), &alg2)?);
            Ok(())
        })?,
    );
    // The single-image peak, before two pipelines run at once.
    let peak_rss_bytes = peak_rss_bytes();
    let two_at_once = timed(&|| {
        let (a, b) = rayon::join(
            || pipeline_on(&params, &workspaces[0]),
            || pipeline_on(&params, &workspaces[1]),
        );
        Ok(a.and(b)?)
    })?;
    let banded = ImprovedOtsuParams {
        threads: 2,
        ..params
    };
    // One thread and two in turn, each the whole pipeline from the image.
    let (one, two) = (
        || Ok(pipeline_with(&params)?),
        || Ok(pipeline_with(&banded)?),
    );
    one()?;
    two()?;
    let (mut one_thread, mut two_threads) = (Vec::new(), Vec::new());
    let before = cpu_steal_and_total();
    for _ in 0..repeats {
        one_thread.push(once(&one)?);
        two_threads.push(once(&two)?);
    }
    let steal_during_threads = steal_share(before, cpu_steal_and_total());
    let results = BTreeMap::from([
        ("otsu".to_string(), report.otsu.level.grey()),
        ("n_x".to_string(), report.small_contours as f64),
        ("t_star".to_string(), report.refined.grey()),
        ("regions".to_string(), regions as f64),
    ]);
    Ok(Measurement {
        versions: BTreeMap::from([(
            "sonar-landmarks".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        )]),
        results,
        seconds,
        peak_rss_bytes,
        two_at_once,
        two_threads,
        one_thread,
        steal_during_threads,
    })
}

/// The Python virtual environment with the peers, created (or reused) under `target/`.
pub struct PythonPeers {
    python: PathBuf,
    script: PathBuf,
}

impl PythonPeers {
    /// Creates `venv` if needed and installs the peers from PyPI if they do not import.
    pub fn prepare(venv: &Path) -> Result<Self, String> {
        let python = venv.join("bin/python");
        let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("peers/peers.py");
        let imports = |python: &Path| {
            Command::new(python)
                .args(["-c", "import cv2, skimage, scipy, numpy"])
                .output()
                .is_ok_and(|o| o.status.success())
        };
        if !python.exists() {
            eprintln!(
                "  creating a Python virtual environment in {}",
                venv.display()
            );
            let out = Command::new("python3")
                .args(["-m", "venv"])
                .arg(venv)
                .output()
                .map_err(|e| format!("cannot run python3 ({e})"))?;
            if !out.status.success() {
                return Err(format!(
                    "python3 -m venv failed: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                ));
            }
        }
        if !imports(&python) {
            eprintln!("  installing opencv-python-headless, scikit-image, numpy from PyPI");
            let out = Command::new(&python)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "opencv-python-headless",
                    "scikit-image",
                    "numpy",
                ])
                .output()
                .map_err(|e| format!("cannot run pip ({e})"))?;
            if !out.status.success() || !imports(&python) {
                return Err(format!(
                    "pip could not install the peers: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                ));
            }
        }
        Ok(Self { python, script })
    }

    /// The command line of `library`'s job on `image` (`repeats` 0: one untimed run).
    pub fn job(
        &self,
        library: &str,
        image: &Path,
        repeats: usize,
        x: u64,
        canny_high: f64,
    ) -> Vec<OsString> {
        let numbers = [repeats.to_string(), x.to_string(), canny_high.to_string()];
        [
            self.python.as_os_str(),
            self.script.as_os_str(),
            library.as_ref(),
            image.as_os_str(),
        ]
        .into_iter()
        .map(OsString::from)
        .chain(numbers.map(OsString::from))
        .collect()
    }

    /// Runs a [`PythonPeers::job`] in a single-threaded process.
    pub fn measure(&self, job: &[OsString]) -> Result<Measurement, BoxError> {
        run_json(
            Command::new(&job[0])
                .args(&job[1..])
                .envs(single_thread_env()),
        )
    }

    /// Runs `command` once as a single-threaded process of its own and returns its wall time
    /// and peak memory (`peers.py whole`).
    pub fn whole(&self, command: &[OsString]) -> Result<WholeRun, BoxError> {
        run_json(
            Command::new(&self.python)
                .arg(&self.script)
                .arg("whole")
                .args(command)
                .envs(single_thread_env()),
        )
    }
}

/// Runs `command` and parses what it prints as JSON; a failure is its standard error.
pub fn run_json<T: serde::de::DeserializeOwned>(command: &mut Command) -> Result<T, BoxError> {
    let out = command.output()?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr)
            .trim()
            .to_string()
            .into());
    }
    Ok(serde_json::from_slice(&out.stdout)?)
}

/// Environment that pins the peers' numeric libraries to one thread.
pub fn single_thread_env() -> [(&'static str, &'static str); 3] {
    [
        ("OMP_NUM_THREADS", "1"),
        ("OPENBLAS_NUM_THREADS", "1"),
        ("MKL_NUM_THREADS", "1"),
    ]
}

/// One benchmark image, written as an 8-bit PNG for all three sides to read.
pub struct BenchImage {
    /// Short name.
    pub name: String,
    /// The PNG.
    pub path: PathBuf,
    /// `(width, height)`.
    pub size: (u32, u32),
}

impl BenchImage {
    /// Millions of pixels.
    pub fn megapixels(&self) -> f64 {
        f64::from(self.size.0) * f64::from(self.size.1) / 1e6
    }
}

/// A side-scan mosaic of `width × height` tiled from the synthetic ship scene (seeds 1–8;
/// every other pass over the seeds mirrored, so no two tiles are alike).
fn ship_mosaic(width: u32, height: u32) -> Result<image::GrayImage, BoxError> {
    let tiles: Vec<image::GrayImage> = (1..=8)
        .map(|seed| {
            sim_world::scene::ScenePreset::Ship
                .generate(seed)
                .map(|s| s.image)
        })
        .collect::<Result<_, _>>()?;
    let (tw, th) = tiles[0].dimensions();
    let mut mosaic = image::GrayImage::new(width, height);
    let mut k = 0usize;
    for top in (0..height).step_by(th as usize) {
        for left in (0..width).step_by(tw as usize) {
            let tile = &tiles[k % tiles.len()];
            let tile = if (k / tiles.len()) % 2 == 1 {
                image::imageops::flip_horizontal(tile)
            } else {
                tile.clone()
            };
            image::imageops::replace(&mut mosaic, &tile, i64::from(left), i64::from(top));
            k += 1;
        }
    }
    Ok(mosaic)
}

/// The default images (the Scotsman waterfall, the 1 Mpx synthetic ship scene, 8 and 40 Mpx
/// mosaics of ship scenes), written into `dir`.
pub fn default_images(dir: &Path) -> Result<Vec<BenchImage>, BoxError> {
    std::fs::create_dir_all(dir)?;
    let (scotsman, _) = crate::reproduce::scotsman_starboard(&crate::fixtures_dir())?;
    let ship = sim_world::scene::ScenePreset::Ship.generate(1)?.image;
    let mut images = vec![
        write_image(dir, "Scotsman waterfall (XTF)", "scotsman", scotsman)?,
        write_image(dir, "synthetic ship, 1 Mpx", "ship_1mpx", ship)?,
    ];
    images.extend(large_mosaics(dir)?);
    Ok(images)
}

/// The 8 and 40 Mpx ship mosaics, written into `dir`.
pub fn large_mosaics(dir: &Path) -> Result<Vec<BenchImage>, BoxError> {
    std::fs::create_dir_all(dir)?;
    [
        ("ship mosaic, 8 Mpx", "mosaic_8mpx", 4096, 2048),
        ("ship mosaic, 40 Mpx", "mosaic_40mpx", 8192, 5120),
    ]
    .into_iter()
    .map(|(name, stem, w, h)| write_image(dir, name, stem, ship_mosaic(w, h)?))
    .collect()
}

/// Writes `image` as `dir/stem.png`.
fn write_image(
    dir: &Path,
    name: &str,
    stem: &str,
    image: image::GrayImage,
) -> Result<BenchImage, BoxError> {
    let path = dir.join(format!("{stem}.png"));
    sonar_io::save_gray_png(&image, &path)?;
    Ok(BenchImage {
        name: name.into(),
        path,
        size: image.dimensions(),
    })
}

/// Images given on the command line.
pub fn given_images(paths: &[PathBuf]) -> Result<Vec<BenchImage>, BoxError> {
    paths
        .iter()
        .map(|p| {
            let image = sonar_io::load_gray8(p, &sonar_io::Gray8Mapping::default())?;
            Ok(BenchImage {
                name: p.file_name().map_or_else(
                    || p.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                ),
                path: p.clone(),
                size: image.dimensions(),
            })
        })
        .collect()
}

/// Everything measured on one image: ours, and each peer that ran.
pub struct ImageRun {
    /// The image.
    pub image: BenchImage,
    /// Ours.
    pub ours: Measurement,
    /// OpenCV, if it ran.
    pub opencv: Option<Measurement>,
    /// scikit-image, if it ran.
    pub skimage: Option<Measurement>,
    /// The job as whole processes, ours and OpenCV's, if they ran.
    pub whole: Option<WholeProcesses>,
}

fn ms(s: f64) -> String {
    if s < 0.01 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{:.1} ms", s * 1e3)
    }
}

fn cell(m: Option<&Measurement>, stage: &str) -> String {
    let Some(m) = m else { return "—".into() };
    if stage == "pipeline" {
        return m.median("pipeline").map_or("—".into(), ms);
    }
    match m.seconds.get(stage).and_then(|v| summary(v)) {
        Some((median, lo, hi)) => format!("{} [{}–{}]", ms(median), ms(lo), ms(hi)),
        None => "—".into(),
    }
}

fn ratio(ours: &Measurement, peer: Option<&Measurement>, stage: &str) -> String {
    match (ours.median(stage), peer.and_then(|p| p.median(stage))) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
        _ => "—".into(),
    }
}

/// A short description of this machine: CPU model, logical cores, memory.
pub fn machine() -> String {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = cpu(&cpuinfo);
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let memory = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemTotal:"))?.to_string();
            let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(format!("{:.0} GiB", kib / (1024.0 * 1024.0)))
        })
        .unwrap_or_else(|| "unknown memory".into());
    format!("{model}, {cores} logical cores, {memory}")
}

/// The first CPU of `/proc/cpuinfo`: its model name, family and model numbers, and the widest
/// vector instructions Canny's loops can dispatch to (the VM's CPU has changed under the same
/// model name, "AMD EPYC", from one without AVX-512 to one with it).
fn cpu(cpuinfo: &str) -> String {
    let field = |name: &str| {
        cpuinfo
            .lines()
            .find(|l| l.split(':').next().is_some_and(|key| key.trim() == name))
            .and_then(|l| l.split_once(':'))
            .map(|(_, value)| value.trim())
    };
    let model = field("model name").unwrap_or("unknown CPU");
    let flags: Vec<&str> = field("flags").unwrap_or("").split_whitespace().collect();
    let has = |all: &[&str]| all.iter().all(|f| flags.contains(f));
    let vectors = if has(&["avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"]) {
        "AVX-512"
    } else if has(&["avx2", "fma"]) {
        "AVX2"
    } else {
        "no AVX2"
    };
    match (field("cpu family"), field("model")) {
        (Some(family), Some(number)) => {
            format!("{model} (family {family}, model {number}, {vectors})")
        }
        _ => format!("{model} ({vectors})"),
    }
}

/// The report: time per stage with ratios, agreement of results, scaling and memory, and the
/// issue's goals checked.
pub fn report(runs: &[ImageRun], repeats: &str, command: &str, peers_note: &str) -> String {
    let mut s = how_measured(runs, repeats, command, peers_note);
    stage_table(runs, &mut s);
    agreement_table(runs, &mut s);
    scaling_table(runs, &mut s);
    whole_table(runs, &mut s);
    goals(runs, &mut s);
    s
}

/// The command, the machine, the versions and how each figure was taken.
fn how_measured(runs: &[ImageRun], repeats: &str, command: &str, peers_note: &str) -> String {
    let mut s = String::new();
    let versions: BTreeMap<String, String> = runs
        .iter()
        .flat_map(|r| [r.opencv.as_ref(), r.skimage.as_ref()])
        .flatten()
        .flat_map(|m| m.versions.clone())
        .collect();
    let versions = if versions.is_empty() {
        "peers not run".to_string()
    } else {
        versions
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let rustc = Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    s.push_str(&format!(
        "Command: `{command}`. Machine: {}. Ours: {rustc}, release profile, one thread per \
         process; peers: {versions}, one thread (`cv2.setNumThreads(1)`, `OMP_NUM_THREADS=1`). \
         Per image, {ROUNDS} rounds of our process and OpenCV's in turn, each {repeats} timed \
         runs per stage after one warm-up, pooled (scikit-image: one process); medians with \
         the range in brackets. Stage definitions and each peer's closest \
         functions: `xtask/peers/peers.py`. {peers_note}\n\n",
        machine()
    ));
    s
}

/// Time per stage, ours beside each peer, with ratios.
fn stage_table(runs: &[ImageRun], s: &mut String) {
    s.push_str(
        "| image | Mpx | stage | ours | OpenCV | scikit-image | ours / OpenCV | ours / scikit-image |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        for stage in STAGES.iter().chain(&["pipeline"]) {
            s.push_str(&format!(
                "| {} | {:.1} | {stage} | {} | {} | {} | {} | {} |\n",
                r.image.name,
                r.image.megapixels(),
                cell(Some(&r.ours), stage),
                cell(r.opencv.as_ref(), stage),
                cell(r.skimage.as_ref(), stage),
                ratio(&r.ours, r.opencv.as_ref(), stage),
                ratio(&r.ours, r.skimage.as_ref(), stage),
            ));
        }
    }
    s.push_str(
        "\nA ratio below 1 means ours is faster. `pipeline` = `improved` + `algorithm2`.\n\n",
    );
}

/// Each side's results, to show that the jobs agree.
fn agreement_table(runs: &[ImageRun], s: &mut String) {
    s.push_str("The jobs agree (results on each image; grey levels, T* on the J = I^1.415 scale):\n\n| image | side | Otsu level | N_x | T* | regions |\n|---|---|---|---|---|---|\n");
    for r in runs {
        for (side, m) in [
            ("ours", Some(&r.ours)),
            ("OpenCV", r.opencv.as_ref()),
            ("scikit-image", r.skimage.as_ref()),
        ] {
            let Some(m) = m else { continue };
            let get = |k: &str| m.results.get(k).map_or("—".into(), |v| format!("{v}"));
            s.push_str(&format!(
                "| {} | {side} | {} | {} | {} | {} |\n",
                r.image.name,
                get("otsu"),
                get("n_x"),
                get("t_star"),
                get("regions")
            ));
        }
    }
}

/// Pipeline time and peak memory per megapixel, and two images at once.
fn scaling_table(runs: &[ImageRun], s: &mut String) {
    s.push_str("\nScaling (pipeline time and peak resident memory of each process, per Mpx):\n\n| image | Mpx | ours ms/Mpx | OpenCV ms/Mpx | scikit-image ms/Mpx | ours peak MiB | ours MiB/Mpx | OpenCV peak MiB | scikit-image peak MiB | ours, two images at once (2 threads) / one | ours, one image on 2 threads: speed-up |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    let per_mpx = |m: Option<&Measurement>, mpx: f64| {
        m.and_then(|m| m.median("pipeline"))
            .map_or("—".into(), |t| format!("{:.1}", t * 1e3 / mpx))
    };
    let peak = |m: Option<&Measurement>| mib(m.and_then(|m| m.peak_rss_bytes));
    for r in runs {
        let mpx = r.image.megapixels();
        let two = summary(&r.ours.two_at_once)
            .zip(r.ours.median("pipeline"))
            .map_or("—".into(), |((t, _, _), one)| format!("{:.2}", t / one));
        let banded = banded_speedup(&r.ours).map_or("—".into(), |x| format!("{x:.2}×"));
        s.push_str(&format!(
            "| {} | {mpx:.1} | {} | {} | {} | {} | {} | {} | {} | {two} | {banded} |\n",
            r.image.name,
            per_mpx(Some(&r.ours), mpx),
            per_mpx(r.opencv.as_ref(), mpx),
            per_mpx(r.skimage.as_ref(), mpx),
            peak(Some(&r.ours)),
            r.ours.peak_rss_bytes.map_or("—".into(), |b| format!(
                "{:.1}",
                b as f64 / 1048576.0 / mpx
            )),
            peak(r.opencv.as_ref()),
            peak(r.skimage.as_ref()),
        ));
    }
    s.push_str(
        "\n\"Two images at once\" is the time for the pipeline on two copies of the image at \
         once (`rayon::join`) over the time for one: 1.0 would be perfect use of both cores, as \
         `sonar-landmarks detect` uses them on a batch. \"One image on 2 threads\" is the \
         whole pipeline's median time on one thread over its median with the row bands on two \
         threads (Canny's and N_x's, `ImprovedOtsuParams::threads`, and Algorithm 2's \
         labelling and bridge, `Algorithm2Params::threads`; the same output), the two timed \
         alike and in turn: what `detect` does with one input.\n\n",
    );
}

/// The job as whole processes: wall time and peak memory, ours beside OpenCV's.
fn whole_table(runs: &[ImageRun], s: &mut String) {
    if runs.iter().all(|r| r.whole.is_none()) {
        return;
    }
    s.push_str(
        "Whole processes, each run started afresh, timed from start to exit (medians, range \
         in brackets) with its peak resident memory. Ours: `sonar-landmarks detect --method \
         improved-otsu --preset high-res-sss --image-threads 1 IMAGE -o rows.csv` (decoding, \
         the pipeline, region statistics, the CSV rows); OpenCV: `peers.py opencv IMAGE 0 …` \
         (the interpreter and its imports, decoding, one run of the job).\n\n\
         | image | Mpx | ours | OpenCV | ours / OpenCV | ours peak MiB | OpenCV peak MiB |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let Some(whole) = &r.whole else { continue };
        let time = |v: &[WholeRun]| {
            whole_summary(v).map_or("—".into(), |(m, lo, hi)| {
                format!("{} [{}–{}]", ms(m), ms(lo), ms(hi))
            })
        };
        s.push_str(&format!(
            "| {} | {:.1} | {} | {} | {} | {} | {} |\n",
            r.image.name,
            r.image.megapixels(),
            time(&whole.ours),
            time(&whole.opencv),
            whole_speedup(whole).map_or("—".into(), |x| format!("{:.2}", 1.0 / x)),
            mib(whole_peak(&whole.ours)),
            mib(whole_peak(&whole.opencv)),
        ));
    }
    s.push('\n');
}

/// Median and range of whole-process runs' seconds.
fn whole_summary(runs: &[WholeRun]) -> Option<(f64, f64, f64)> {
    summary(&runs.iter().map(|w| w.seconds).collect::<Vec<_>>())
}

/// OpenCV's median whole-process time over ours.
fn whole_speedup(whole: &WholeProcesses) -> Option<f64> {
    Some(whole_summary(&whole.opencv)?.0 / whole_summary(&whole.ours)?.0)
}

/// The largest peak of a side's whole-process runs.
fn whole_peak(runs: &[WholeRun]) -> Option<u64> {
    runs.iter().map(|w| w.peak_rss_bytes).max()
}

/// Bytes as whole MiB, or a dash when unknown.
fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("—".into(), |b| format!("{:.0}", b as f64 / 1048576.0))
}

/// Whether our peak memory is at or below OpenCV's, with both figures.
fn memory_verdict(ours: Option<u64>, theirs: Option<u64>) -> String {
    match (ours, theirs) {
        (Some(ours), Some(theirs)) => format!(
            "{} MiB against {}: {}",
            mib(Some(ours)),
            mib(Some(theirs)),
            if ours <= theirs { "met" } else { "missed" }
        ),
        _ => "not measured".into(),
    }
}

/// The whole pipeline's median time on one thread over its median with the row bands on two.
fn banded_speedup(ours: &Measurement) -> Option<f64> {
    let (two, _, _) = summary(&ours.two_threads)?;
    let (one, _, _) = summary(&ours.one_thread)?;
    Some(one / two)
}

/// Issue 21's targets, each met or missed, with by how much.
fn goals(runs: &[ImageRun], s: &mut String) {
    s.push_str("Targets (issue 21; one thread unless said, the whole pipeline, every image):\n\n");
    let verdict = |x: Option<f64>, goal: f64| match x {
        Some(x) if x >= goal => format!("{x:.2}× faster: met"),
        Some(x) if x >= 1.0 => format!("{x:.2}× faster: missed"),
        Some(x) => format!("{:.2}× slower: missed", 1.0 / x),
        None => "not measured".into(),
    };
    for r in runs {
        let speedup = |peer: Option<&Measurement>| {
            peer.and_then(|p| p.median("pipeline"))
                .zip(r.ours.median("pipeline"))
                .map(|(p, o)| p / o)
        };
        let memory = memory_verdict(
            r.ours.peak_rss_bytes,
            r.opencv.as_ref().and_then(|m| m.peak_rss_bytes),
        );
        s.push_str(&format!(
            "- {}: at least 2× faster than OpenCV: {}; peak memory at or below OpenCV's: {memory}; \
             20× faster than scikit-image (an earlier goal): {}.\n",
            r.image.name,
            verdict(speedup(r.opencv.as_ref()), 2.0),
            verdict(speedup(r.skimage.as_ref()), 20.0)
        ));
    }
    for r in runs
        .iter()
        .filter(|r| (7.0..10.0).contains(&r.image.megapixels()))
    {
        let banded = banded_speedup(&r.ours);
        let mut line = match banded {
            Some(x) if x >= 1.7 => format!("{x:.2}×: met"),
            Some(x) => format!("{x:.2}×: missed"),
            None => "not measured".into(),
        };
        if let Some(steal) = r.ours.steal_during_threads {
            line.push_str(&steal_remark(steal));
        }
        s.push_str(&format!(
            "- {}: at least 1.7× on 2 threads (row bands): {line}.\n",
            r.image.name
        ));
    }
    for r in runs {
        let line = match &r.whole {
            Some(whole) => format!(
                "at least 2× faster than OpenCV's: {}; peak memory at or below OpenCV's: {}",
                verdict(whole_speedup(whole), 2.0),
                memory_verdict(whole_peak(&whole.ours), whole_peak(&whole.opencv))
            ),
            None => "not timed".into(),
        };
        s.push_str(&format!("- {}, the whole process: {line}.\n", r.image.name));
    }
}

/// What the host's steal during the thread runs means for their figure.
fn steal_remark(steal: f64) -> String {
    let share = format!("{:.0} %", 100.0 * steal);
    if steal < STEAL_NOTED {
        format!(" (the host took {share} of this machine's CPU time meanwhile)")
    } else {
        format!(
            " (the host took {share} of this machine's CPU time meanwhile: with a second core \
             that runs part time, this figure measures the host more than the code)"
        )
    }
}

/// Steal above which a two-thread figure is flagged as the host's.
const STEAL_NOTED: f64 = 0.05;

/// Replaces the text between the bench-peers markers of `doc` (appending the section when
/// the markers are missing).
pub fn splice(doc: &str, section: &str) -> String {
    const BEGIN: &str = "<!-- bench-peers:begin -->";
    const END: &str = "<!-- bench-peers:end -->";
    let body = format!("{BEGIN}\n{section}{END}");
    match (doc.find(BEGIN), doc.find(END)) {
        (Some(b), Some(e)) if b < e => format!("{}{body}{}", &doc[..b], &doc[e + END.len()..]),
        _ => format!(
            "{}\n\n## Against OpenCV and scikit-image (`cargo run -p xtask --release -- bench-peers`)\n\n{body}\n",
            doc.trim_end()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_line_names_family_model_and_vector_width() {
        let zen4 = "processor\t: 0\ncpu family\t: 25\nmodel\t\t: 17\nmodel name\t: AMD EPYC\n\
                    flags\t\t: fpu avx2 fma avx512f avx512dq avx512cd avx512bw avx512vl\n";
        assert_eq!(cpu(zen4), "AMD EPYC (family 25, model 17, AVX-512)");
        let zen3 = "cpu family\t: 25\nmodel\t\t: 1\nmodel name\t: AMD EPYC\nflags\t\t: avx2 fma\n";
        assert_eq!(cpu(zen3), "AMD EPYC (family 25, model 1, AVX2)");
        assert_eq!(cpu(""), "unknown CPU (no AVX2)");
    }

    #[test]
    fn the_section_between_the_markers_is_replaced_and_the_rest_kept() {
        let doc =
            "# P\n\nintro\n<!-- bench-peers:begin -->\nold\n<!-- bench-peers:end -->\nnotes\n";
        let new = splice(doc, "new table\n");
        assert_eq!(
            new,
            "# P\n\nintro\n<!-- bench-peers:begin -->\nnew table\n<!-- bench-peers:end -->\nnotes\n"
        );
        assert_eq!(splice(&new, "new table\n"), new, "idempotent");
        let appended = splice("# P\n", "t\n");
        assert!(appended.starts_with("# P\n\n## Against OpenCV"));
        assert!(appended.contains("<!-- bench-peers:begin -->\nt\n<!-- bench-peers:end -->"));
    }

    #[test]
    fn medians_ranges_and_the_pipeline_sum() {
        assert_eq!(summary(&[3.0, 1.0, 2.0]), Some((2.0, 1.0, 3.0)));
        assert_eq!(summary(&[]), None);
        let m = Measurement {
            versions: BTreeMap::new(),
            results: BTreeMap::new(),
            seconds: BTreeMap::from([
                ("improved".to_string(), vec![0.3, 0.1, 0.2]),
                ("algorithm2".to_string(), vec![0.05]),
            ]),
            peak_rss_bytes: None,
            two_at_once: Vec::new(),
            two_threads: Vec::new(),
            one_thread: Vec::new(),
            steal_during_threads: None,
        };
        assert_eq!(m.median("pipeline"), Some(0.25));
        assert_eq!(m.median("otsu"), None);
    }

    #[test]
    fn pooled_rounds_keep_every_run_the_largest_peak_and_the_mean_steal() {
        let round = |improved: Vec<f64>, peak, steal, regions| Measurement {
            versions: BTreeMap::new(),
            results: BTreeMap::from([("regions".to_string(), regions)]),
            seconds: BTreeMap::from([("improved".to_string(), improved)]),
            peak_rss_bytes: Some(peak),
            two_at_once: Vec::new(),
            two_threads: vec![1.0],
            one_thread: vec![2.0],
            steal_during_threads: Some(steal),
        };
        let pooled = Measurement::pooled(vec![
            round(vec![0.3, 0.1], 10, 0.0, 5.0),
            round(vec![0.2], 30, 0.5, 5.0),
            round(vec![0.5, 0.4], 20, 0.25, 5.0),
        ])
        .unwrap();
        assert_eq!(pooled.seconds["improved"], vec![0.3, 0.1, 0.2, 0.5, 0.4]);
        assert_eq!(pooled.median("improved"), Some(0.3));
        assert_eq!(pooled.peak_rss_bytes, Some(30));
        assert_eq!(pooled.steal_during_threads, Some(0.25));
        assert_eq!((pooled.two_threads.len(), pooled.one_thread.len()), (3, 3));
        let disagree = Measurement::pooled(vec![
            round(vec![0.1], 1, 0.0, 5.0),
            round(vec![0.1], 1, 0.0, 6.0),
        ]);
        assert!(disagree.unwrap_err().contains("disagree"));
        assert!(Measurement::pooled(Vec::new()).is_err());
    }

    #[test]
    fn steal_is_the_stolen_share_of_the_time_between_readings() {
        assert_eq!(steal_share(Some((10, 1000)), Some((60, 1200))), Some(0.25));
        assert_eq!(steal_share(Some((10, 1000)), Some((10, 1000))), None);
        assert_eq!(steal_share(None, Some((10, 1000))), None);
        assert!(steal_remark(0.33).contains("33 %") && steal_remark(0.33).contains("host more"));
        assert!(!steal_remark(0.01).contains("host more"));
    }
}
