//! Every Jacobian against central finite differences, over random poses, controls and
//! landmarks, including bearings near ±π (angle differences wrapped).

use aekf_slam::models::{
    FrontSteered, MotionModel, Observation, Pose, SpeedSteer, SpeedTurn, Unicycle, inverse_observe,
    observe, observe_point, wrap,
};
use proptest::prelude::*;

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;
/// Just inside ±π, where the bearing wraps.
const NEAR_PI: f64 = std::f64::consts::PI - 1e-5;

fn pose_vec(p: &Pose) -> [f64; 3] {
    [p.x, p.y, p.phi]
}

fn diff3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], wrap(a[2] - b[2])]
}

fn poses() -> impl Strategy<Value = Pose> {
    (
        -100.0..100.0f64,
        -100.0..100.0f64,
        prop_oneof![
            -NEAR_PI..NEAR_PI,
            Just(std::f64::consts::PI - 1e-4),
            Just(-std::f64::consts::PI + 1e-4)
        ],
    )
        .prop_map(|(x, y, phi)| Pose { x, y, phi })
}

fn check_motion<M: MotionModel<2>>(
    model: &M,
    pose: &Pose,
    control: &M::Control,
    dt: f64,
    perturb: impl Fn(&M::Control, usize, f64) -> M::Control,
) -> Result<(), TestCaseError> {
    let motion = model.step(pose, control, dt);
    let (gv, gu) = (motion.wrt_pose, motion.wrt_control);
    for k in 0..3 {
        let mut plus = pose_vec(pose);
        let mut minus = plus;
        plus[k] += H;
        minus[k] -= H;
        let f = |v: [f64; 3]| {
            pose_vec(
                &model
                    .step(
                        &Pose {
                            x: v[0],
                            y: v[1],
                            phi: v[2],
                        },
                        control,
                        dt,
                    )
                    .pose,
            )
        };
        let d = diff3(f(plus), f(minus));
        for r in 0..3 {
            prop_assert!(
                (d[r] / (2.0 * H) - gv[(r, k)]).abs() < TOL,
                "dpose[{}]/dpose[{}]",
                r,
                k
            );
        }
    }
    for (k, column) in gu.column_iter().enumerate() {
        let f = |c: M::Control| pose_vec(&model.step(pose, &c, dt).pose);
        let d = diff3(f(perturb(control, k, H)), f(perturb(control, k, -H)));
        for r in 0..3 {
            prop_assert!(
                (d[r] / (2.0 * H) - column[r]).abs() < TOL,
                "dpose[{}]/du[{}]",
                r,
                k
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn front_steered_jacobians(pose in poses(), speed in -5.0..5.0f64, steer in -0.6..0.6f64, dt in 0.01..0.5f64) {
        let model = FrontSteered::default();
        check_motion(&model, &pose, &SpeedSteer { speed, steer }, dt, |c, k, h| {
            if k == 0 { SpeedSteer { speed: c.speed + h, ..*c } } else { SpeedSteer { steer: c.steer + h, ..*c } }
        })?;
    }

    #[test]
    fn unicycle_jacobians(pose in poses(), speed in -5.0..5.0f64, turn in -1.0..1.0f64, dt in 0.01..0.5f64) {
        let model = Unicycle { sigma_speed: 0.1, sigma_turn: 0.01 };
        check_motion(&model, &pose, &SpeedTurn { speed, turn_rate: turn }, dt, |c, k, h| {
            if k == 0 { SpeedTurn { speed: c.speed + h, ..*c } } else { SpeedTurn { turn_rate: c.turn_rate + h, ..*c } }
        })?;
    }

    #[test]
    fn observation_jacobians(pose in poses(), range in 1.0..50.0f64, bearing in prop_oneof![-3.1..3.1f64, Just(NEAR_PI), Just(-NEAR_PI)]) {
        let (m, ..) = inverse_observe(&pose, &Observation { range, bearing });
        let (_, hp, hm) = observe(&pose, m);
        let z = |p: &Pose, m: [f64; 2]| { let o = observe(p, m).0; [o.range, o.bearing] };
        for k in 0..3 {
            let (mut a, mut b) = (pose_vec(&pose), pose_vec(&pose));
            a[k] += H;
            b[k] -= H;
            let (za, zb) = (z(&Pose { x: a[0], y: a[1], phi: a[2] }, m), z(&Pose { x: b[0], y: b[1], phi: b[2] }, m));
            prop_assert!(((za[0] - zb[0]) / (2.0 * H) - hp[0][k]).abs() < TOL);
            prop_assert!((wrap(za[1] - zb[1]) / (2.0 * H) - hp[1][k]).abs() < TOL);
        }
        for k in 0..2 {
            let (mut a, mut b) = (m, m);
            a[k] += H;
            b[k] -= H;
            let (za, zb) = (z(&pose, a), z(&pose, b));
            prop_assert!(((za[0] - zb[0]) / (2.0 * H) - hm[0][k]).abs() < TOL);
            prop_assert!((wrap(za[1] - zb[1]) / (2.0 * H) - hm[1][k]).abs() < TOL);
        }
    }

    #[test]
    fn point_observation_jacobians(pose in poses(), range in 0.5..50.0f64, bearing in -NEAR_PI..NEAR_PI) {
        let z = Observation { range, bearing };
        let (m, ..) = inverse_observe(&pose, &z);
        let (q, hp, hm) = observe_point(&pose, m);
        // The point is the observation itself, seen from the pose it was taken at.
        let (point, ..) = inverse_observe(&Pose { x: 0.0, y: 0.0, phi: 0.0 }, &z);
        prop_assert!((q[0] - point[0]).abs() < 1e-9 * range.max(1.0) && (q[1] - point[1]).abs() < 1e-9 * range.max(1.0));
        for k in 0..3 {
            let (mut a, mut b) = (pose_vec(&pose), pose_vec(&pose));
            a[k] += H;
            b[k] -= H;
            let qa = observe_point(&Pose { x: a[0], y: a[1], phi: a[2] }, m).0;
            let qb = observe_point(&Pose { x: b[0], y: b[1], phi: b[2] }, m).0;
            for r in 0..2 {
                prop_assert!(((qa[r] - qb[r]) / (2.0 * H) - hp[r][k]).abs() < 1e-5 * range.max(1.0));
            }
        }
        for k in 0..2 {
            let (mut a, mut b) = (m, m);
            a[k] += H;
            b[k] -= H;
            let (qa, qb) = (observe_point(&pose, a).0, observe_point(&pose, b).0);
            for r in 0..2 {
                prop_assert!(((qa[r] - qb[r]) / (2.0 * H) - hm[r][k]).abs() < TOL);
            }
        }
    }

    #[test]
    fn augmentation_jacobians(pose in poses(), range in 1.0..50.0f64, bearing in -NEAR_PI..NEAR_PI) {
        let z = Observation { range, bearing };
        let (_, gv, gz) = inverse_observe(&pose, &z);
        for k in 0..3 {
            let (mut a, mut b) = (pose_vec(&pose), pose_vec(&pose));
            a[k] += H;
            b[k] -= H;
            let ma = inverse_observe(&Pose { x: a[0], y: a[1], phi: a[2] }, &z).0;
            let mb = inverse_observe(&Pose { x: b[0], y: b[1], phi: b[2] }, &z).0;
            for r in 0..2 {
                prop_assert!(((ma[r] - mb[r]) / (2.0 * H) - gv[r][k]).abs() < 1e-5 * range.max(1.0));
            }
        }
        let perturbed = [
            (Observation { range: range + H, bearing }, Observation { range: range - H, bearing }),
            (Observation { range, bearing: bearing + H }, Observation { range, bearing: bearing - H }),
        ];
        for (k, (a, b)) in perturbed.iter().enumerate() {
            let (ma, mb) = (inverse_observe(&pose, a).0, inverse_observe(&pose, b).0);
            for r in 0..2 {
                prop_assert!(((ma[r] - mb[r]) / (2.0 * H) - gz[r][k]).abs() < 1e-5 * range.max(1.0));
            }
        }
    }
}

#[test]
fn wrap_lands_in_minus_pi_to_pi() {
    use std::f64::consts::PI;
    assert_eq!(wrap(PI), PI);
    assert_eq!(wrap(-PI), PI);
    assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
    assert!((wrap(-0.5) + 0.5).abs() < 1e-15);
}
