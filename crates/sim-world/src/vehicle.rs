//! The vehicle world: configuration, the run loop, metrics and Monte-Carlo runs.

use crate::matching::{dist2, hungarian};
use crate::rng::{Noise, substream};
use aekf_slam::models::{MotionModel, observe};
use aekf_slam::{
    Associator, FrontSteered, Gates, Jacobians, Observation, ObservationNoise, Options, Outcome,
    Pose, Slam, SpeedSteer, wrap,
};
use rayon::prelude::*;
use std::path::Path;

/// What can go wrong setting up or running a world.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// A world's CSV file could not be read.
    #[error("{path}: {detail}")]
    File {
        /// The file.
        path: String,
        /// What was wrong.
        detail: String,
    },
    /// The world has no waypoints.
    #[error("the world has no waypoints")]
    NoWaypoints,
    /// The filter refused a step.
    #[error(transparent)]
    Filter(#[from] aekf_slam::Error),
    /// The particle filter refused a step.
    #[error(transparent)]
    ParticleFilter(#[from] fastslam::Error),
    /// A configuration that no filter implements.
    #[error("{0}")]
    Unsupported(&'static str),
}

/// Landmarks and the waypoint loop, in metres. The vehicle starts at (0, 0) heading 0.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct World {
    /// Point landmarks.
    pub landmarks: Vec<[f64; 2]>,
    /// Waypoints in order; the loop returns to the first after the last.
    pub waypoints: Vec<[f64; 2]>,
}

impl World {
    /// Reads `landmarks.csv` and `waypoints.csv` (columns `id,x_m,y_m`) from a directory.
    pub fn from_csv_dir(dir: &Path) -> Result<Self, WorldError> {
        let read = |name: &str| -> Result<Vec<[f64; 2]>, WorldError> {
            let path = dir.join(name);
            let err = |detail: String| WorldError::File {
                path: path.display().to_string(),
                detail,
            };
            let mut reader = csv::Reader::from_path(&path).map_err(|e| err(e.to_string()))?;
            reader
                .records()
                .map(|r| {
                    let r = r.map_err(|e| err(e.to_string()))?;
                    let f = |i: usize| {
                        r.get(i)
                            .ok_or_else(|| err(format!("row {r:?}: missing column {i}")))?
                            .trim()
                            .parse::<f64>()
                            .map_err(|e| err(e.to_string()))
                    };
                    Ok([f(1)?, f(2)?])
                })
                .collect()
        };
        Ok(Self {
            landmarks: read("landmarks.csv")?,
            waypoints: read("waypoints.csv")?,
        })
    }
}

/// Every parameter of a run. `Default` is Bailey's simulator configuration.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    /// Speed, m/s.
    pub speed: f64,
    /// Maximum steering angle, rad.
    pub max_steer: f64,
    /// Maximum steering rate, rad/s.
    pub steer_rate: f64,
    /// Wheelbase, m.
    pub wheelbase: f64,
    /// Control period, s.
    pub dt: f64,
    /// Speed noise σ_V, m/s (true and assumed).
    pub sigma_speed: f64,
    /// Steering noise σ_G, rad.
    pub sigma_steer: f64,
    /// Observation period, s.
    pub observe_every: f64,
    /// Sensor range, m (forward half-plane).
    pub max_range: f64,
    /// Range noise σ_r, m.
    pub sigma_range: f64,
    /// Bearing noise σ_θ, rad.
    pub sigma_bearing: f64,
    /// A waypoint is reached within this distance, m.
    pub arrival: f64,
    /// Loops of the waypoint list.
    pub loops: usize,
    /// Safety bound on control steps.
    pub max_steps: usize,
    /// The filter assumes every noise σ (control and observation) times this factor; 1.0
    /// (Bailey) tells it the truth. Above 1 it absorbs linearisation error, at the price of a
    /// looser map (docs/SLAM.md).
    #[serde(default = "one")]
    pub assumed_noise_scale: f64,
    /// The filter's Jacobians at first estimates ([`Jacobians::FirstEstimates`]); Bailey: off.
    #[serde(default)]
    pub first_estimate_jacobians: bool,
    /// The second-order observation terms ([`Options::second_order`]); Bailey: off.
    #[serde(default)]
    pub second_order: bool,
    /// The new-landmark test also in the vehicle-frame point form
    /// ([`Gates::new_landmark_as_point`]); Bailey: off.
    #[serde(default)]
    pub new_landmark_as_point: bool,
    /// The NIS above which an unpaired observation starts a landmark ([`Gates::new_landmark`];
    /// Bailey: 25). Between the acceptance gate and this one, an observation is dropped.
    #[serde(default = "bailey_new_landmark_gate")]
    pub new_landmark_gate: f64,
    /// The filter (Bailey's `ekfslam`: the EKF).
    #[serde(default)]
    pub filter: Filter,
}

fn bailey_new_landmark_gate() -> f64 {
    Gates::default().new_landmark
}

/// Which filter estimates the map. The world, its noise and the observations are the same for
/// every filter at a given seed: the particle filters draw from a stream of their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Filter {
    /// The augmented EKF (`aekf_slam`) with the Jacobian choices of the [`Config`].
    #[default]
    Ekf,
    /// UKF-SLAM: `aekf_slam` with [`Jacobians::Unscented`]. The first-estimates and
    /// second-order switches must be off (there are no Jacobians to place).
    Ukf,
    /// FastSLAM 1.0 (`fastslam`) with this many particles; known or per-particle
    /// nearest-neighbour association.
    FastSlam1 {
        /// Particles (Bailey: 100).
        particles: usize,
    },
    /// FastSLAM 2.0 with this many particles.
    FastSlam2 {
        /// Particles (Bailey: 100).
        particles: usize,
    },
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Ekf => write!(f, "EKF"),
            Self::Ukf => write!(f, "UKF"),
            Self::FastSlam1 { particles } => write!(f, "FastSLAM 1.0 ({particles} particles)"),
            Self::FastSlam2 { particles } => write!(f, "FastSLAM 2.0 ({particles} particles)"),
        }
    }
}

impl Config {
    /// Bailey's world, vehicle, sensor and noise, with the three filter choices of
    /// docs/SLAM.md that keep EKF-SLAM consistent over the webmap's two loops: first-estimates
    /// Jacobians, second-order observation terms, and the new-landmark test in both forms.
    ///
    /// ```
    /// use sim_world::{Association, Config, World, run};
    /// let world = World { landmarks: vec![[10.0, 5.0], [20.0, -5.0]], waypoints: vec![[30.0, 0.0], [0.0, 0.0]] };
    /// let config = Config { loops: 2, ..Config::consistent() };
    /// let result = run(&world, &config, Association::Jcbb, 7)?;
    /// assert_eq!((result.mapped, result.seen), (2, 2));
    /// # Ok::<(), sim_world::WorldError>(())
    /// ```
    pub fn consistent() -> Self {
        Self {
            first_estimate_jacobians: true,
            second_order: true,
            new_landmark_as_point: true,
            ..Self::default()
        }
    }
}

fn one() -> f64 {
    1.0
}

impl Default for Config {
    fn default() -> Self {
        Self {
            speed: 3.0,
            max_steer: 30f64.to_radians(),
            steer_rate: 20f64.to_radians(),
            wheelbase: 4.0,
            dt: 0.025,
            sigma_speed: 0.3,
            sigma_steer: 3f64.to_radians(),
            observe_every: 0.2,
            max_range: 30.0,
            sigma_range: 0.1,
            sigma_bearing: 1f64.to_radians(),
            arrival: 1.0,
            loops: 2,
            max_steps: 1_000_000,
            assumed_noise_scale: 1.0,
            first_estimate_jacobians: false,
            second_order: false,
            new_landmark_as_point: false,
            new_landmark_gate: bailey_new_landmark_gate(),
            filter: Filter::Ekf,
        }
    }
}

/// How observations are associated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Association {
    /// True landmark ids.
    Known,
    /// Bailey's gated nearest neighbour.
    NearestNeighbour,
    /// Joint compatibility branch and bound.
    Jcbb,
}

/// One observation step of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StepLog {
    /// Time, s.
    pub time: f64,
    /// True pose `[x, y, φ]`.
    pub truth: [f64; 3],
    /// Estimated pose.
    pub estimate: [f64; 3],
    /// Pose covariance, upper triangle `[xx, xy, xφ, yy, yφ, φφ]`.
    pub pose_covariance: [f64; 6],
    /// Pose NEES (3 dof), when the pose covariance is positive definite.
    pub nees: Option<f64>,
    /// Landmarks in view.
    pub visible: usize,
    /// NIS of each associated observation (2 dof).
    pub nis: Vec<f64>,
    /// Observations that started landmarks.
    pub new_landmarks: usize,
    /// Observations rejected by the gates.
    pub rejected: usize,
}

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunResult {
    /// Per observation step.
    pub log: Vec<StepLog>,
    /// Landmarks in the final map.
    pub mapped: usize,
    /// True landmarks ever seen.
    pub seen: usize,
    /// Final position error, m.
    pub final_pose_error: f64,
    /// RMS position error over the observation steps, m.
    pub rms_pose_error: f64,
    /// RMS landmark error after an optimal one-to-one matching of estimated to true landmarks
    /// (Hungarian algorithm on distances), m.
    pub landmark_rms: f64,
    /// RMS over the estimated landmarks of the distance to the nearest true landmark, m:
    /// Bailey's metric. It does not penalise a duplicate (both twins lie near a true landmark);
    /// with no more estimates than true landmarks (every estimate matched) it is never above
    /// `landmark_rms`.
    pub landmark_rms_nearest: f64,
    /// Estimated landmark positions, and the true landmark each was matched to.
    pub landmarks: Vec<([f64; 2], Option<usize>)>,
    /// The 2×2 covariance of each estimated landmark, in the same order.
    pub landmark_covariances: Vec<[[f64; 2]; 2]>,
}

impl RunResult {
    /// Writes the per-step log as CSV: time, true and estimated pose, the pose covariance's
    /// upper triangle, NEES, landmarks in view, associated / new / rejected observations and
    /// their mean NIS.
    pub fn write_log_csv<W: std::io::Write>(&self, out: W) -> csv::Result<()> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record([
            "time",
            "true_x",
            "true_y",
            "true_phi",
            "est_x",
            "est_y",
            "est_phi",
            "p_xx",
            "p_xy",
            "p_xphi",
            "p_yy",
            "p_yphi",
            "p_phiphi",
            "nees",
            "visible",
            "associated",
            "new",
            "rejected",
            "mean_nis",
        ])?;
        for s in &self.log {
            let mean_nis = if s.nis.is_empty() {
                String::new()
            } else {
                (s.nis.iter().sum::<f64>() / s.nis.len() as f64).to_string()
            };
            let mut row: Vec<String> = vec![s.time.to_string()];
            row.extend(
                s.truth
                    .iter()
                    .chain(&s.estimate)
                    .chain(&s.pose_covariance)
                    .map(f64::to_string),
            );
            row.push(s.nees.map_or(String::new(), |v| v.to_string()));
            row.extend(
                [s.visible, s.nis.len(), s.new_landmarks, s.rejected].map(|v| v.to_string()),
            );
            row.push(mean_nis);
            w.write_record(&row)?;
        }
        w.flush()?;
        Ok(())
    }
}

/// One run of `world` under `config` with `association`, seeded by `seed`.
pub fn run(
    world: &World,
    config: &Config,
    association: Association,
    seed: u64,
) -> Result<RunResult, WorldError> {
    if world.waypoints.is_empty() {
        return Err(WorldError::NoWaypoints);
    }
    let mut noise = Noise::new(seed);
    let start = Pose {
        x: 0.0,
        y: 0.0,
        phi: 0.0,
    };
    let mut slam = estimator(config, association, start, substream(seed, FILTER_STREAM))?;
    let model = FrontSteered {
        wheelbase: config.wheelbase,
        ..FrontSteered::default()
    };
    let mut truth = start;
    let mut driver = Driver {
        waypoint: 0,
        loops_left: config.loops,
        steer: 0.0,
    };
    let (mut since_observe, mut time) = (0.0, 0.0);
    let mut seen = vec![false; world.landmarks.len()];
    let mut log = Vec::new();
    for _ in 0..config.max_steps {
        let Some(steer) = driver.steer(&truth, world, config) else {
            break;
        };
        let control = SpeedSteer {
            speed: config.speed,
            steer,
        };
        truth = model.step(&truth, &control, config.dt).pose;
        let noisy = SpeedSteer {
            speed: config.speed + config.sigma_speed * noise.normal(),
            steer: steer + config.sigma_steer * noise.normal(),
        };
        slam.predict(&noisy, config.dt)?;
        time += config.dt;
        since_observe += config.dt;
        if since_observe + 1e-9 < config.observe_every {
            continue;
        }
        since_observe = 0.0;
        let visible = sense(world, &truth, config, &mut noise);
        for (id, _) in &visible {
            seen[*id] = true;
        }
        let outcomes = slam.observe(&visible)?;
        log.push(step_log(
            time,
            &truth,
            slam.as_ref(),
            visible.len(),
            &outcomes,
        ));
    }
    Ok(summarise(world, log, slam.as_ref(), &truth, &seen))
}

/// The particle filters' random stream, apart from the world's.
const FILTER_STREAM: u64 = 0xfa57;

/// What the run loop needs of a filter.
trait Estimator {
    fn predict(&mut self, control: &SpeedSteer, dt: f64) -> Result<(), WorldError>;
    /// Observations with their true ids (used only by known association).
    fn observe(&mut self, visible: &[(usize, Observation)]) -> Result<Vec<Outcome>, WorldError>;
    fn pose(&self) -> Pose;
    fn pose_covariance(&self) -> aekf_slam::nalgebra::Matrix3<f64>;
    /// The map: positions and 2 × 2 covariances.
    fn map(&self) -> Vec<([f64; 2], [[f64; 2]; 2])>;
}

fn with_ids(visible: &[(usize, Observation)]) -> Vec<(u64, Observation)> {
    visible.iter().map(|(id, z)| (*id as u64, *z)).collect()
}

fn without_ids(visible: &[(usize, Observation)]) -> Vec<Observation> {
    visible.iter().map(|(_, z)| *z).collect()
}

/// Each mapped landmark's position with its 2 × 2 covariance.
fn with_covariances<E: std::fmt::Debug>(
    landmarks: impl Iterator<Item = (u64, [f64; 2])>,
    covariance: impl Fn(u64) -> Result<aekf_slam::nalgebra::Matrix2<f64>, E>,
) -> Vec<([f64; 2], [[f64; 2]; 2])> {
    landmarks
        .map(|(id, m)| {
            let c = covariance(id).expect("a mapped id");
            (m, [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]])
        })
        .collect()
}

/// An [`Estimator`] for a filter type whose methods have the same names and shapes as the
/// others' (`Slam` and `FastSlam`), holding what it associates by (`None`: known ids).
macro_rules! estimator {
    ($(#[$doc:meta])* $name:ident($filter:ty, $association:ty)) => {
        $(#[$doc])*
        struct $name($filter, Option<$association>);

        impl Estimator for $name {
            fn predict(&mut self, control: &SpeedSteer, dt: f64) -> Result<(), WorldError> {
                Ok(self.0.predict(control, dt)?)
            }
            fn observe(
                &mut self,
                visible: &[(usize, Observation)],
            ) -> Result<Vec<Outcome>, WorldError> {
                Ok(match &self.1 {
                    None => self.0.observe_known(&with_ids(visible))?,
                    Some(association) => self.0.observe(&without_ids(visible), association)?,
                })
            }
            fn pose(&self) -> Pose {
                self.0.pose()
            }
            fn pose_covariance(&self) -> aekf_slam::nalgebra::Matrix3<f64> {
                self.0.pose_covariance()
            }
            fn map(&self) -> Vec<([f64; 2], [[f64; 2]; 2])> {
                with_covariances(self.0.landmarks(), |id| self.0.landmark_covariance(id))
            }
        }
    };
}

estimator!(
    /// The EKF or UKF with its associator.
    Augmented(Slam<FrontSteered>, Associator)
);
estimator!(
    /// FastSLAM with its gates.
    Particles(fastslam::FastSlam<FrontSteered>, Gates)
);

/// The filter of `config` at `start`, associating by `association`; `seed` drives the
/// particle filters' own randomness.
fn estimator(
    config: &Config,
    association: Association,
    start: Pose,
    seed: u64,
) -> Result<Box<dyn Estimator>, WorldError> {
    let (model, mut options, gates) = filter_setup(config);
    let particles = match config.filter {
        Filter::Ekf => None,
        Filter::Ukf => {
            if config.first_estimate_jacobians || config.second_order {
                return Err(WorldError::Unsupported(
                    "the UKF has no Jacobians: turn first_estimate_jacobians and second_order off",
                ));
            }
            options.jacobians = Jacobians::Unscented;
            None
        }
        Filter::FastSlam1 { particles } => Some((fastslam::Version::One, particles)),
        Filter::FastSlam2 { particles } => Some((fastslam::Version::Two, particles)),
    };
    let Some((version, particles)) = particles else {
        let slam = Slam::new(model, start, options)?;
        return Ok(Box::new(Augmented(slam, associator(association, gates))));
    };
    let gates = match association {
        Association::Known => None,
        Association::NearestNeighbour => Some(gates),
        Association::Jcbb => {
            return Err(WorldError::Unsupported(
                "FastSLAM associates per particle by nearest neighbour or known ids, not JCBB",
            ));
        }
    };
    let options = fastslam::Options {
        version,
        particles,
        noise: options.noise,
        seed,
        ..fastslam::Options::default()
    };
    let slam = fastslam::FastSlam::new(model, start, options)?;
    Ok(Box::new(Particles(slam, gates)))
}

/// The filter's motion model, options and gates: the true noise scaled by
/// `assumed_noise_scale`, and the consistency switches of `config`.
fn filter_setup(config: &Config) -> (FrontSteered, Options, Gates) {
    let assumed = config.assumed_noise_scale;
    let model = FrontSteered {
        wheelbase: config.wheelbase,
        sigma_speed: assumed * config.sigma_speed,
        sigma_steer: assumed * config.sigma_steer,
    };
    let options = Options {
        noise: ObservationNoise {
            range: assumed * config.sigma_range,
            bearing: assumed * config.sigma_bearing,
        },
        jacobians: if config.first_estimate_jacobians {
            Jacobians::FirstEstimates
        } else {
            Jacobians::Current
        },
        second_order: config.second_order,
        ..Options::default()
    };
    let gates = Gates {
        new_landmark_as_point: config.new_landmark_as_point,
        new_landmark: config.new_landmark_gate,
        ..Gates::default()
    };
    (model, options, gates)
}

/// The filter's associator for `association` (`None`: the true ids are given).
fn associator(association: Association, gates: Gates) -> Option<Associator> {
    match association {
        Association::Jcbb => Some(Associator::JointCompatibility {
            gates,
            confidence: 0.95,
            max_nodes: 100_000,
        }),
        Association::NearestNeighbour => Some(Associator::NearestNeighbour(gates)),
        Association::Known => None,
    }
}

/// Bailey's waypoint follower: steers toward the current waypoint at a bounded rate.
struct Driver {
    waypoint: usize,
    loops_left: usize,
    steer: f64,
}

impl Driver {
    /// The steering angle for the next step from the true pose, switching waypoints within the
    /// arrival distance; `None` once the last loop is done.
    fn steer(&mut self, truth: &Pose, world: &World, config: &Config) -> Option<f64> {
        let mut target = world.waypoints[self.waypoint];
        if (target[0] - truth.x).hypot(target[1] - truth.y) < config.arrival {
            self.waypoint += 1;
            if self.waypoint == world.waypoints.len() {
                self.waypoint = 0;
                self.loops_left -= 1;
                if self.loops_left == 0 {
                    return None;
                }
            }
            target = world.waypoints[self.waypoint];
        }
        let wanted =
            wrap((target[1] - truth.y).atan2(target[0] - truth.x) - truth.phi - self.steer);
        let max_delta = config.steer_rate * config.dt;
        self.steer = (self.steer + wanted.clamp(-max_delta, max_delta))
            .clamp(-config.max_steer, config.max_steer);
        Some(self.steer)
    }
}

/// Noisy range–bearing observations of the landmarks ahead of `truth` and within range, with
/// their true ids.
fn sense(
    world: &World,
    truth: &Pose,
    config: &Config,
    noise: &mut Noise,
) -> Vec<(usize, Observation)> {
    world
        .landmarks
        .iter()
        .enumerate()
        .filter_map(|(id, &m)| {
            let (dx, dy) = (m[0] - truth.x, m[1] - truth.y);
            let ahead = dx * truth.phi.cos() + dy * truth.phi.sin() > 0.0;
            if !ahead || dx * dx + dy * dy >= config.max_range * config.max_range {
                return None;
            }
            let z = observe(truth, m).0;
            let range = (z.range + config.sigma_range * noise.normal()).max(1e-6);
            Some((
                id,
                Observation {
                    range,
                    bearing: wrap(z.bearing + config.sigma_bearing * noise.normal()),
                },
            ))
        })
        .collect()
}

fn step_log(
    time: f64,
    truth: &Pose,
    slam: &dyn Estimator,
    visible: usize,
    outcomes: &[Outcome],
) -> StepLog {
    let est = slam.pose();
    let e = [est.x - truth.x, est.y - truth.y, wrap(est.phi - truth.phi)];
    let p = slam.pose_covariance();
    let nees = p.cholesky().map(|c| {
        let v = aekf_slam::nalgebra::Vector3::new(e[0], e[1], e[2]);
        c.l()
            .solve_lower_triangular(&v)
            .expect("positive diagonal")
            .norm_squared()
    });
    let nis = outcomes
        .iter()
        .filter_map(|o| {
            if let Outcome::Associated { nis, .. } = o {
                Some(*nis)
            } else {
                None
            }
        })
        .collect();
    StepLog {
        time,
        truth: [truth.x, truth.y, truth.phi],
        estimate: [est.x, est.y, est.phi],
        pose_covariance: [
            p[(0, 0)],
            p[(0, 1)],
            p[(0, 2)],
            p[(1, 1)],
            p[(1, 2)],
            p[(2, 2)],
        ],
        nees,
        visible,
        nis,
        new_landmarks: outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::NewLandmark { .. }))
            .count(),
        rejected: outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Rejected { .. }))
            .count(),
    }
}

fn summarise(
    world: &World,
    log: Vec<StepLog>,
    slam: &dyn Estimator,
    truth: &Pose,
    seen: &[bool],
) -> RunResult {
    let est = slam.pose();
    let final_pose_error = (est.x - truth.x).hypot(est.y - truth.y);
    let rms_pose_error = if log.is_empty() {
        0.0
    } else {
        (log.iter()
            .map(|s| (s.estimate[0] - s.truth[0]).powi(2) + (s.estimate[1] - s.truth[1]).powi(2))
            .sum::<f64>()
            / log.len() as f64)
            .sqrt()
    };
    let (estimated, landmark_covariances): (Vec<[f64; 2]>, Vec<[[f64; 2]; 2]>) =
        slam.map().into_iter().unzip();
    let assignment = hungarian(&estimated, &world.landmarks);
    let matched: Vec<f64> = assignment
        .iter()
        .enumerate()
        .filter_map(|(i, a)| a.map(|j| dist2(estimated[i], world.landmarks[j])))
        .collect();
    let landmark_rms = if matched.is_empty() {
        0.0
    } else {
        (matched.iter().sum::<f64>() / matched.len() as f64).sqrt()
    };
    let nearest: Vec<f64> = estimated
        .iter()
        .map(|&m| {
            world
                .landmarks
                .iter()
                .map(|&t| dist2(m, t))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let landmark_rms_nearest = if nearest.is_empty() || world.landmarks.is_empty() {
        0.0
    } else {
        (nearest.iter().sum::<f64>() / nearest.len() as f64).sqrt()
    };
    RunResult {
        log,
        mapped: estimated.len(),
        seen: seen.iter().filter(|&&s| s).count(),
        final_pose_error,
        rms_pose_error,
        landmark_rms,
        landmark_rms_nearest,
        landmarks: estimated.into_iter().zip(assignment).collect(),
        landmark_covariances,
    }
}

/// Summary of runs over seeds.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MonteCarlo {
    /// Results in seed order.
    pub runs: Vec<RunResult>,
}

impl MonteCarlo {
    /// Runs that mapped duplicates: more landmarks than the true ones they ever saw.
    pub fn runs_with_duplicates(&self) -> usize {
        self.runs.iter().filter(|r| r.mapped > r.seen).count()
    }

    /// Runs that mapped fewer landmarks than the true ones they saw.
    pub fn runs_missing_landmarks(&self) -> usize {
        self.runs.iter().filter(|r| r.mapped < r.seen).count()
    }

    /// Runs that end more than `metres` from the true position.
    pub fn runs_lost(&self, metres: f64) -> usize {
        self.runs
            .iter()
            .filter(|r| r.final_pose_error > metres)
            .count()
    }

    /// The final position error over the runs.
    pub fn final_pose_error(&self) -> MedianMax {
        MedianMax::of(self.runs.iter().map(|r| r.final_pose_error).collect())
    }

    /// The landmark RMS error over the runs (one-to-one matching).
    pub fn landmark_rms(&self) -> MedianMax {
        MedianMax::of(self.runs.iter().map(|r| r.landmark_rms).collect())
    }

    /// The nearest-true landmark RMS error over the runs (Bailey's metric).
    pub fn landmark_rms_nearest(&self) -> MedianMax {
        MedianMax::of(self.runs.iter().map(|r| r.landmark_rms_nearest).collect())
    }

    /// Mean over runs of the pose NEES at observation step `k` (runs that reached it), and the
    /// number of runs averaged.
    pub fn mean_nees(&self, k: usize) -> Option<(f64, usize)> {
        let v: Vec<f64> = self
            .runs
            .iter()
            .filter_map(|r| r.log.get(k).and_then(|s| s.nees))
            .collect();
        (!v.is_empty()).then(|| (v.iter().sum::<f64>() / v.len() as f64, v.len()))
    }

    /// Mean NIS over every associated observation of every run up to step `k`, and the count.
    pub fn mean_nis(&self, up_to: usize) -> (f64, usize) {
        let v: Vec<f64> = self
            .runs
            .iter()
            .flat_map(|r| r.log.iter().take(up_to).flat_map(|s| s.nis.iter().copied()))
            .collect();
        (v.iter().sum::<f64>() / v.len().max(1) as f64, v.len())
    }
}

/// The median and the largest of one figure over runs; NaN for no runs. Displays as
/// `median m (max m)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MedianMax {
    /// The upper median (the larger middle value for an even count).
    pub median: f64,
    /// The largest value.
    pub max: f64,
}

impl MedianMax {
    /// Of `values`, in any order.
    pub fn of(mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        Self {
            median: values.get(values.len() / 2).copied().unwrap_or(f64::NAN),
            max: values.last().copied().unwrap_or(f64::NAN),
        }
    }
}

impl std::fmt::Display for MedianMax {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.2} m ({:.2} m)", self.median, self.max)
    }
}

/// Runs `seeds` in parallel; the result is in seed order and does not depend on the number of
/// threads (each run owns its generator).
pub fn monte_carlo(
    world: &World,
    config: &Config,
    association: Association,
    seeds: &[u64],
) -> Result<MonteCarlo, WorldError> {
    let runs = seeds
        .par_iter()
        .map(|&s| run(world, config, association, s))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MonteCarlo { runs })
}

/// The two-sided 95 % band of the average of `runs` χ²(`dof`) variables: the 2.5 % and 97.5 %
/// quantiles of χ²(runs·dof) divided by `runs`, from the Wilson–Hilferty approximation
/// (within 0.01 of the exact band for runs·dof ≥ 40).
pub fn chi2_band(dof: usize, runs: usize) -> (f64, f64) {
    let k = (dof * runs) as f64;
    let q =
        |z: f64| k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3) / runs as f64;
    (q(-1.959_963_984_540_054), q(1.959_963_984_540_054))
}
