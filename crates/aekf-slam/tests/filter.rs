//! Filter behaviour: batch versus sequential updates, long-run covariance health, association
//! and errors.

use aekf_slam::{
    Associator, CovarianceUpdate, Error, FrontSteered, Gates, Jacobians, MotionModel, Observation,
    ObservationNoise, Options, Outcome, Pose, Slam, SpeedSteer, UpdateMode, models::observe,
};
use proptest::prelude::*;

/// splitmix64 → uniform (0, 1), and standard normals by Box–Muller.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 + 1e-300
    }

    fn normal(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * self.uniform()).cos()
    }
}

/// The landmark id each observation was associated with, `None` for the others.
fn associated_ids(outcomes: &[Outcome]) -> Vec<Option<u64>> {
    outcomes
        .iter()
        .map(|o| match o {
            Outcome::Associated { id, .. } => Some(*id),
            _ => None,
        })
        .collect()
}

const ORIGIN: Pose = Pose {
    x: 0.0,
    y: 0.0,
    phi: 0.0,
};

/// Bailey's vehicle at the origin, with no landmarks.
fn at_origin(options: Options) -> Slam<FrontSteered> {
    Slam::new(FrontSteered::default(), ORIGIN, options).unwrap()
}

fn filter(mode: UpdateMode) -> Slam<FrontSteered> {
    Slam::new(
        FrontSteered::default(),
        Pose {
            x: 0.0,
            y: 0.0,
            phi: 0.3,
        },
        Options {
            mode,
            ..Default::default()
        },
    )
    .unwrap()
}

/// A filter with `landmarks` known landmarks and some pose uncertainty.
fn mapped(seed: u64, landmarks: usize, mode: UpdateMode) -> (Slam<FrontSteered>, Rng) {
    let mut rng = Rng(seed);
    let mut slam = filter(mode);
    let obs: Vec<(u64, Observation)> = (0..landmarks as u64)
        .map(|id| {
            (
                id,
                Observation {
                    range: 5.0 + 20.0 * rng.uniform(),
                    bearing: 2.0 * rng.uniform() - 1.0,
                },
            )
        })
        .collect();
    slam.observe_known(&obs).unwrap();
    for _ in 0..20 {
        slam.predict(
            &SpeedSteer {
                speed: 3.0,
                steer: 0.2 * rng.normal(),
            },
            0.025,
        )
        .unwrap();
    }
    (slam, rng)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn sequential_at_the_batch_linearisation_equals_batch(seed in any::<u64>(), k in 1usize..6, consistent in any::<bool>()) {
        let (mut batch, mut rng) = mapped(seed, 6, UpdateMode::Batch);
        if consistent {
            batch.set_options(Options { jacobians: Jacobians::FirstEstimates, second_order: true, ..batch.options() }).expect("valid options");
        }
        let mut fixed = with_mode(batch.clone(), UpdateMode::SequentialFixedLinearisation);
        let obs = noisy_observations(&batch, k, &mut rng);
        batch.observe_known(&obs).unwrap();
        fixed.observe_known(&obs).unwrap();
        let ((xb, pb), (xs, ps)) = (batch.state(), fixed.state());
        for (a, b) in xb.iter().zip(xs) {
            prop_assert!((a - b).abs() < 1e-9, "{} vs {}", a, b);
        }
        prop_assert!((pb - ps).abs().max() < 1e-9);
    }
}

/// Noisy readings of the first `count` landmarks from the current estimate.
fn noisy_observations(
    slam: &Slam<FrontSteered>,
    count: usize,
    rng: &mut Rng,
) -> Vec<(u64, Observation)> {
    (0..count as u64)
        .map(|id| {
            let m = slam.landmarks().find(|(i, _)| *i == id).unwrap().1;
            let z = observe(&slam.pose(), m).0;
            (
                id,
                Observation {
                    range: z.range + 0.1 * rng.normal(),
                    bearing: z.bearing + 0.01 * rng.normal(),
                },
            )
        })
        .collect()
}

fn with_mode(slam: Slam<FrontSteered>, mode: UpdateMode) -> Slam<FrontSteered> {
    let mut s = slam;
    s.set_options(Options {
        mode,
        ..s.options()
    })
    .expect("valid options");
    s
}

#[test]
fn twenty_thousand_cycles_keep_p_symmetric_and_positive_definite() {
    for jacobians in [Jacobians::Current, Jacobians::Unscented] {
        cycles_keep_p_symmetric_and_positive_definite(jacobians);
    }
}

#[test]
fn the_unscented_filter_refuses_second_order_terms() {
    let options = Options {
        jacobians: Jacobians::Unscented,
        second_order: true,
        ..Options::default()
    };
    let err = Slam::new(FrontSteered::default(), ORIGIN, options).err();
    assert!(
        matches!(err, Some(Error::IncompatibleOptions(_))),
        "{err:?}"
    );
    let mut slam = at_origin(Options::default());
    assert!(slam.set_options(options).is_err());
    assert_eq!(slam.options(), Options::default());
}

fn cycles_keep_p_symmetric_and_positive_definite(jacobians: Jacobians) {
    let mut rng = Rng(42);
    let landmarks: Vec<[f64; 2]> = (0..12)
        .map(|_| [100.0 * rng.uniform() - 50.0, 100.0 * rng.uniform() - 50.0])
        .collect();
    let mut slam = at_origin(Options {
        jacobians,
        ..Options::default()
    });
    let mut truth = ORIGIN;
    let noise = ObservationNoise::default();
    for step in 0..20_000 {
        let steer = 0.3 * (step as f64 / 400.0).sin();
        let control = SpeedSteer { speed: 3.0, steer };
        truth =
            aekf_slam::MotionModel::step(&FrontSteered::default(), &truth, &control, 0.025).pose;
        let noisy = SpeedSteer {
            speed: 3.0 + 0.3 * rng.normal(),
            steer: steer + 3f64.to_radians() * rng.normal(),
        };
        slam.predict(&noisy, 0.025).unwrap();
        if step % 8 == 0 {
            let obs: Vec<(u64, Observation)> = landmarks
                .iter()
                .enumerate()
                .filter_map(|(id, &m)| {
                    let z = observe(&truth, m).0;
                    (z.range < 30.0).then(|| {
                        (
                            id as u64,
                            Observation {
                                range: z.range + noise.range * rng.normal(),
                                bearing: z.bearing + noise.bearing * rng.normal(),
                            },
                        )
                    })
                })
                .collect();
            slam.observe_known(&obs).unwrap();
        }
    }
    let (x, p) = slam.state();
    assert!(x.iter().all(|v| v.is_finite()) && p.iter().all(|v| v.is_finite()));
    let scale = p.abs().max();
    assert!(
        (&p - p.transpose()).abs().max() <= 1e-12 * scale,
        "asymmetry"
    );
    let eigen = p.clone().symmetric_eigen();
    let min = eigen.eigenvalues.min();
    assert!(min > 0.0, "smallest eigenvalue {min}");
    assert!(!slam.is_empty());
    eprintln!(
        "20000 cycles ({jacobians:?}): {} landmarks, pose ({:.2}, {:.2}), min eigenvalue {min:.3e}, asymmetry {:.1e}",
        slam.len(),
        x[0],
        x[1],
        (&p - p.transpose()).abs().max()
    );
}

#[test]
fn jcbb_keeps_a_scan_consistent_where_nearest_neighbour_does_not() {
    // Two landmarks 0.5 m apart along x; the vehicle's x is uncertain (σ ≈ 0.45 m) and the
    // estimate is 0.5 m behind the truth. From the truth, landmark 1 reads 9.5 m and landmark 2
    // 10.0 m: nearest neighbour pairs the second reading with landmark 1 (predicted 10.0 m);
    // jointly, one common 0.5 m shift explains both readings only as 1→1, 2→2.
    let options = Options {
        noise: ObservationNoise {
            range: 0.1,
            bearing: 0.01,
        },
        ..Default::default()
    };
    let mut slam = at_origin(options);
    slam.observe_known(&[
        (
            1,
            Observation {
                range: 10.0,
                bearing: 0.0,
            },
        ),
        (
            2,
            Observation {
                range: 10.5,
                bearing: 0.0,
            },
        ),
    ])
    .unwrap();
    // Uncertainty along x only: drive straight with speed noise.
    for _ in 0..60 {
        slam.predict(
            &SpeedSteer {
                speed: 0.0,
                steer: 0.0,
            },
            0.5,
        )
        .unwrap();
    }
    let sx = slam.pose_covariance()[(0, 0)].sqrt();
    assert!(sx > 0.3, "x uncertainty {sx}");
    let scan = [
        Observation {
            range: 9.5,
            bearing: 0.0,
        },
        Observation {
            range: 10.0,
            bearing: 0.0,
        },
    ];
    let nn = slam
        .clone()
        .observe(&scan, &Associator::NearestNeighbour(Gates::default()))
        .unwrap();
    let ids = associated_ids(&nn);
    assert_eq!(
        ids,
        vec![Some(1), Some(1)],
        "nearest neighbour: both readings to landmark 1: {nn:?}"
    );
    let jc = slam.clone().observe(&scan, &Associator::jcbb()).unwrap();
    let ids = associated_ids(&jc);
    assert_eq!(ids, vec![Some(1), Some(2)], "JCBB: {jc:?}");
}

#[test]
fn an_observation_between_the_gates_is_rejected() {
    let mut slam = known_landmark(0);
    // σ_r = 0.1 and a fresh landmark: S_rr ≈ 0.02, so 0.5 m off gives NIS ≈ 12 (between 4 and 25).
    let out = slam
        .observe(
            &[Observation {
                range: 10.5,
                bearing: 0.0,
            }],
            &Associator::NearestNeighbour(Gates::default()),
        )
        .unwrap();
    match out[0] {
        Outcome::Rejected { nis } => assert!(nis > 4.0 && nis < 25.0, "nis {nis}"),
        other => panic!("expected rejection, got {other:?}"),
    }
    assert_eq!(slam.len(), 1);
    // Far beyond the outer gate: a new landmark.
    let out = slam
        .observe(
            &[Observation {
                range: 20.0,
                bearing: 1.0,
            }],
            &Associator::NearestNeighbour(Gates::default()),
        )
        .unwrap();
    assert!(matches!(out[0], Outcome::NewLandmark { id: 1 }), "{out:?}");
}

#[test]
fn bad_input_is_an_error_and_changes_nothing() {
    let mut slam = filter(UpdateMode::Batch);
    slam.observe_known(&[(
        3,
        Observation {
            range: 10.0,
            bearing: 0.2,
        },
    )])
    .unwrap();
    let before = slam.state().1;
    assert!(matches!(
        slam.predict(
            &SpeedSteer {
                speed: f64::NAN,
                steer: 0.0
            },
            0.1
        ),
        Err(Error::NonFiniteControl(_))
    ));
    for dt in [f64::INFINITY, f64::NAN, 0.0, -1.0] {
        let step = slam.predict(
            &SpeedSteer {
                speed: 1.0,
                steer: 0.0,
            },
            dt,
        );
        assert!(matches!(step, Err(Error::InvalidTimeStep(_))), "dt {dt}");
    }
    for z in [
        Observation {
            range: -1.0,
            bearing: 0.0,
        },
        Observation {
            range: 0.0,
            bearing: 0.0,
        },
        Observation {
            range: 5.0,
            bearing: f64::NAN,
        },
    ] {
        let good = Observation {
            range: 10.0,
            bearing: 0.2,
        };
        let err = slam.observe_known(&[(3, good), (3, z)]).unwrap_err();
        assert!(
            matches!(err, Error::InvalidObservation { index: 1, .. }),
            "{err}"
        );
    }
    assert_eq!(slam.state().1, before);
    assert!(matches!(
        slam.landmark_covariance(99),
        Err(Error::UnknownLandmark(99))
    ));
    let bad_noise = Options {
        noise: ObservationNoise {
            range: 0.0,
            bearing: 0.1,
        },
        ..Default::default()
    };
    assert!(matches!(
        Slam::new(FrontSteered::default(), ORIGIN, bad_noise),
        Err(Error::InvalidNoise { .. })
    ));
}

#[test]
fn augmentation_keeps_the_full_cross_covariance() {
    let mut slam = filter(UpdateMode::Batch);
    for _ in 0..40 {
        slam.predict(
            &SpeedSteer {
                speed: 3.0,
                steer: 0.1,
            },
            0.025,
        )
        .unwrap();
    }
    slam.observe_known(&[(
        0,
        Observation {
            range: 12.0,
            bearing: 0.4,
        },
    )])
    .unwrap();
    let (_, p) = slam.state();
    // The new landmark is correlated with the pose (never P = I).
    assert!(p[(3, 0)].abs() > 1e-6 && p[(0, 3)] == p[(3, 0)]);
    assert!(p.clone().symmetric_eigen().eigenvalues.min() > -1e-12);
}

#[test]
fn sequential_relinearising_is_close_to_batch() {
    let (batch, mut rng) = mapped(7, 5, UpdateMode::Batch);
    let mut seq = with_mode(batch.clone(), UpdateMode::Sequential);
    let mut batch = batch;
    let obs = noisy_observations(&batch, 5, &mut rng);
    batch.observe_known(&obs).unwrap();
    seq.observe_known(&obs).unwrap();
    let (xb, xs) = (batch.state().0.to_vec(), seq.state().0.to_vec());
    // Re-linearisation changes the answer only at second order in the innovations.
    assert!(
        xb.iter().zip(&xs).all(|(a, b)| (a - b).abs() < 0.05),
        "{xb:?}\n{xs:?}"
    );
}

/// A filter that mapped one landmark 20 m away, then dead-reckoned `steps` control steps at
/// steering `steer`, and the observation `(Δr, Δθ)` off the landmark's predicted one.
fn after_dead_reckoning(
    steps: usize,
    steer: f64,
    offset: (f64, f64),
) -> (Slam<FrontSteered>, Observation) {
    let mut slam = at_origin(Options::default());
    let first = Observation {
        range: 20.227,
        bearing: -0.826,
    };
    slam.observe_known(&[(0, first)]).unwrap();
    for _ in 0..steps {
        slam.predict(&SpeedSteer { speed: 3.0, steer }, 0.025)
            .unwrap();
    }
    let (x, _) = slam.state();
    let (predicted, _, _) = observe(&slam.pose(), [x[3], x[4]]);
    let z = Observation {
        range: (predicted.range + offset.0).max(0.5),
        bearing: predicted.bearing + offset.1,
    };
    (slam, z)
}

fn nearest(as_point: bool) -> Associator {
    Associator::NearestNeighbour(Gates {
        new_landmark_as_point: as_point,
        ..Gates::default()
    })
}

/// Seven seconds of dead reckoning bring the vehicle within 4 m of the landmark with metres of
/// position uncertainty: the range–bearing NIS of an observation 0.3 m and 14° off exceeds 25
/// and would map the landmark twice; as a point in the vehicle frame it is within the gate,
/// and the observation is rejected instead.
#[test]
fn the_point_form_recognises_a_landmark_passed_close_by() {
    let (slam, z) = after_dead_reckoning(280, -0.287, (-0.295, -0.245));
    assert!(z.range < 4.5, "a close pass: {z:?}");
    let polar = slam.clone().observe(&[z], &nearest(false)).unwrap();
    assert!(
        matches!(polar[0], Outcome::NewLandmark { id: 1 }),
        "{polar:?}"
    );
    let mut b = slam.clone();
    match b.observe(&[z], &nearest(true)).unwrap()[0] {
        Outcome::Rejected { nis } => assert!(nis > 4.0 && nis <= 25.0, "point nis {nis}"),
        other => panic!("expected a rejection, got {other:?}"),
    }
    assert_eq!(b.len(), 1);
    let jcbb = Associator::JointCompatibility {
        gates: Gates {
            new_landmark_as_point: true,
            ..Gates::default()
        },
        confidence: 0.95,
        max_nodes: 1000,
    };
    assert!(matches!(
        slam.clone().observe(&[z], &jcbb).unwrap()[0],
        Outcome::Rejected { .. }
    ));
    let a = Associator::JointCompatibility {
        gates: Gates::default(),
        confidence: 1.5,
        max_nodes: 10,
    };
    assert!(matches!(
        slam.clone().observe(&[z], &a),
        Err(Error::InvalidAssociator {
            name: "confidence",
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The point-form test only ever turns a new landmark into a rejection: associations and
    /// rejections are the same with and without it.
    #[test]
    fn the_point_form_only_withholds_new_landmarks(
        steps in 0usize..400,
        steer in -0.3..0.3f64,
        dr in -3.0..3.0f64,
        db in -1.0..1.0f64,
    ) {
        let (slam, z) = after_dead_reckoning(steps, steer, (dr, db));
        let polar = slam.clone().observe(&[z], &nearest(false)).unwrap()[0];
        let point = slam.clone().observe(&[z], &nearest(true)).unwrap()[0];
        match (polar, point) {
            (Outcome::NewLandmark { .. }, _) | (Outcome::Rejected { .. }, Outcome::Rejected { .. }) => {}
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

/// The global heading is unobservable: once landmarks are mapped from a pose whose heading
/// variance is `v₀`, no observation of them can bring the heading variance below `v₀`
/// (Huang & Dissanayake 2007). The textbook EKF, whose Jacobians are taken at estimates that
/// move between updates, "learns" heading it cannot know even from a vehicle standing still;
/// first-estimates Jacobians keep the bound.
#[test]
fn first_estimates_jacobians_gain_no_heading_information() {
    let lowest = |jacobians| {
        let model = FrontSteered::default();
        let mut slam = at_origin(Options {
            jacobians,
            ..Options::default()
        });
        let mut rng = Rng(7);
        let mut truth = ORIGIN;
        // Drive for ten seconds, so that the pose is uncertain, then stand still.
        let drive = SpeedSteer {
            speed: 3.0,
            steer: 0.1,
        };
        for _ in 0..400 {
            truth = model.step(&truth, &drive, 0.025).pose;
            let noisy = SpeedSteer {
                speed: drive.speed + 0.3 * rng.normal(),
                steer: drive.steer + 3f64.to_radians() * rng.normal(),
            };
            slam.predict(&noisy, 0.025).unwrap();
        }
        let v0 = slam.pose_covariance()[(2, 2)];
        let landmarks = [[6.0, 3.0], [4.0, -5.0]].map(|[a, b]| [truth.x + a, truth.y + b]);
        let mut lowest = f64::INFINITY;
        for _ in 0..300 {
            let z: Vec<(u64, Observation)> = landmarks
                .iter()
                .enumerate()
                .map(|(id, &m)| {
                    let o = observe(&truth, m).0;
                    let z = Observation {
                        range: o.range + 0.1 * rng.normal(),
                        bearing: o.bearing + 1f64.to_radians() * rng.normal(),
                    };
                    (id as u64, z)
                })
                .collect();
            slam.observe_known(&z).unwrap();
            lowest = lowest.min(slam.pose_covariance()[(2, 2)] / v0);
        }
        lowest
    };
    let textbook = lowest(Jacobians::Current);
    let first_estimates = lowest(Jacobians::FirstEstimates);
    // Measured: textbook 0.995 v₀ after 300 updates, first estimates v₀ to rounding.
    assert!(textbook < 0.999, "textbook: {textbook} of v₀");
    assert!(
        first_estimates > 1.0 - 1e-9,
        "first estimates: {first_estimates} of v₀"
    );
}

/// One landmark `id` at (10, 0) mapped by known association, seen from the origin.
fn known_landmark(id: u64) -> Slam<FrontSteered> {
    let mut slam = filter(UpdateMode::Batch);
    slam.observe_known(&[(
        id,
        Observation {
            range: 10.0,
            bearing: 0.0,
        },
    )])
    .unwrap();
    slam
}

#[test]
fn gates_out_of_order_or_non_positive_are_refused() {
    let z = Observation {
        range: 10.0,
        bearing: 0.0,
    };
    for gates in [
        Gates {
            accept: 30.0,
            new_landmark: 4.0,
            ..Gates::default()
        },
        Gates {
            accept: 0.0,
            ..Gates::default()
        },
        Gates {
            accept: 4.0,
            new_landmark: -1.0,
            ..Gates::default()
        },
        Gates {
            accept: f64::NAN,
            ..Gates::default()
        },
    ] {
        let mut slam = filter(UpdateMode::Batch);
        let err = slam
            .observe(&[z], &Associator::NearestNeighbour(gates))
            .unwrap_err();
        assert!(
            matches!(err, Error::InvalidAssociator { .. }),
            "{gates:?}: {err}"
        );
        assert!(slam.is_empty());
    }
}

#[test]
fn a_wrong_known_id_is_gated_with_its_nis_and_changes_nothing() {
    let mut slam = known_landmark(7);
    let before = slam.state().1;
    // Landmark 7 is at (10, 0); this observation is of something 14 m away at 90°.
    let wrong = Observation {
        range: 14.0,
        bearing: std::f64::consts::FRAC_PI_2,
    };
    let out = slam.observe_known_gated(&[(7, wrong)], 13.8).unwrap();
    let Outcome::Rejected { nis } = out[0] else {
        panic!("{out:?}")
    };
    assert!(nis > 1000.0, "NIS {nis}");
    assert_eq!(slam.state().1, before);
    // Without a gate the same pairing is applied and its NIS reported.
    let out = slam.observe_known(&[(7, wrong)]).unwrap();
    assert!(matches!(out[0], Outcome::Associated { id: 7, nis } if nis > 1000.0));
    assert!(slam.observe_known_gated(&[(7, wrong)], 0.0).is_err());
}

#[test]
fn known_ids_never_collide_with_ids_the_filter_assigned() {
    let mut slam = known_landmark(7);
    let z = Observation {
        range: 20.0,
        bearing: 1.0,
    };
    let out = slam
        .observe(&[z], &Associator::NearestNeighbour(Gates::default()))
        .unwrap();
    // The filter's id is above every id in use ...
    let Outcome::NewLandmark { id } = out[0] else {
        panic!("{out:?}")
    };
    assert_eq!(id, 8);
    // ... and naming it as a known id is refused, not silently an update of that landmark.
    let before = slam.state().1;
    let err = slam.observe_known(&[(id, z)]).unwrap_err();
    assert!(matches!(err, Error::IdCollision(8)), "{err}");
    assert_eq!(slam.state().1, before);
    // The caller's own ids still work.
    assert!(slam.observe_known(&[(7, z)]).is_ok());
}

#[test]
fn bearings_are_taken_modulo_two_pi() {
    let (mut a, mut b) = (known_landmark(7), known_landmark(7));
    let z = Observation {
        range: 10.1,
        bearing: 0.05,
    };
    let wrapped = Observation {
        bearing: 0.05 + 2.0 * std::f64::consts::PI,
        ..z
    };
    let (oa, ob) = (
        a.observe_known(&[(7, z)]).unwrap(),
        b.observe_known(&[(7, wrapped)]).unwrap(),
    );
    let (Outcome::Associated { nis: na, .. }, Outcome::Associated { nis: nb, .. }) = (oa[0], ob[0])
    else {
        panic!("{oa:?} {ob:?}")
    };
    assert!((na - nb).abs() < 1e-9, "{na} vs {nb}");
    let (xa, xb) = (a.state().0.to_vec(), b.state().0.to_vec());
    assert!(xa.iter().zip(&xb).all(|(p, q)| (p - q).abs() < 1e-9));
}

#[test]
fn joseph_form_agrees_with_the_downdate_and_stays_symmetric() {
    let (downdate, mut rng) = mapped(5, 6, UpdateMode::Batch);
    let mut joseph = downdate.clone();
    joseph
        .set_options(Options {
            covariance_update: CovarianceUpdate::Joseph,
            ..downdate.options()
        })
        .expect("valid options");
    let mut downdate = downdate;
    let obs = noisy_observations(&downdate, 6, &mut rng);
    downdate.observe_known(&obs).unwrap();
    joseph.observe_known(&obs).unwrap();
    let (pd, pj) = (downdate.state().1, joseph.state().1);
    assert!(
        (&pd - &pj).amax() < 1e-9 * pd.amax(),
        "{}",
        (&pd - &pj).amax()
    );
    assert_eq!(pj, pj.transpose());
    assert!(pj.symmetric_eigen().eigenvalues.min() > -1e-12);
}
