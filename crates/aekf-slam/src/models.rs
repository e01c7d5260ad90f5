//! Motion and observation models with their exact Jacobians.

use crate::error::{Error, Result};
use nalgebra::{Matrix2, Matrix3, Matrix3x2, SMatrix, SVector, Vector2};
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
pub fn wrap(angle: f64) -> f64 {
    let a = (angle + PI).rem_euclid(2.0 * PI) - PI;
    if a <= -PI { a + 2.0 * PI } else { a }
}

/// The vehicle pose: position in metres, heading φ in radians (x east, y north, φ from +x,
/// counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad, in (−π, π].
    pub phi: f64,
}

/// One step of a motion model: the new pose and its Jacobians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<const C: usize> {
    /// `pose' = f(pose, u, dt)`.
    pub pose: Pose,
    /// `G_v = ∂pose'/∂pose`.
    pub wrt_pose: Matrix3<f64>,
    /// `G_u = ∂pose'/∂u`, one column per control component.
    pub wrt_control: SMatrix<f64, 3, C>,
}

/// A motion model driven by `C` control components: the new pose, its Jacobians with respect
/// to pose and control, and the control noise, all in fixed-size matrices (a prediction
/// allocates nothing for the vehicle). Plugged into the filter by [`crate::Slam::new`].
///
/// [`crate::Jacobians::FirstEstimates`] assumes the position advances by a displacement that
/// depends on the heading and the control but not on the position (`∂(x', y')/∂(x, y) = I`,
/// `∂(x', y')/∂φ = J·(x' − x, y' − y)`), as in both models here.
pub trait MotionModel<const C: usize> {
    /// The control input.
    type Control: Copy;

    /// The control's components (checked for finiteness by the filter).
    fn components(control: &Self::Control) -> SVector<f64, C>;

    /// The control with these components: the inverse of [`MotionModel::components`], for the
    /// unscented prediction ([`crate::Jacobians::Unscented`]), which perturbs the control.
    fn from_components(components: &SVector<f64, C>) -> Self::Control;

    /// One step of `dt` seconds from `pose` under `control`.
    fn step(&self, pose: &Pose, control: &Self::Control, dt: f64) -> Motion<C>;

    /// Control noise covariance `Q` (C × C).
    fn noise(&self, control: &Self::Control) -> SMatrix<f64, C, C>;
}

/// Bailey's front-steered vehicle: speed `V`, steering angle `G`, wheelbase `B`:
/// `x' = x + V dt cos(φ + G)`, `y' = y + V dt sin(φ + G)`, `φ' = wrap(φ + V dt sin(G) / B)`;
/// `Q = diag(σ_V², σ_G²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontSteered {
    /// Wheelbase `B`, m (Bailey: 4).
    pub wheelbase: f64,
    /// Speed noise σ_V, m/s (Bailey: 0.3).
    pub sigma_speed: f64,
    /// Steering noise σ_G, rad (Bailey: 3°).
    pub sigma_steer: f64,
}

impl Default for FrontSteered {
    /// Bailey's simulator: B = 4 m, σ_V = 0.3 m/s, σ_G = 3°.
    fn default() -> Self {
        Self {
            wheelbase: 4.0,
            sigma_speed: 0.3,
            sigma_steer: 3f64.to_radians(),
        }
    }
}

/// Control of [`FrontSteered`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSteer {
    /// Speed `V`, m/s.
    pub speed: f64,
    /// Steering angle `G`, rad.
    pub steer: f64,
}

impl MotionModel<2> for FrontSteered {
    type Control = SpeedSteer;

    fn components(c: &SpeedSteer) -> Vector2<f64> {
        Vector2::new(c.speed, c.steer)
    }

    fn from_components(c: &Vector2<f64>) -> SpeedSteer {
        SpeedSteer {
            speed: c[0],
            steer: c[1],
        }
    }

    fn step(&self, p: &Pose, c: &SpeedSteer, dt: f64) -> Motion<2> {
        let (v, g, b) = (c.speed, c.steer, self.wheelbase);
        let (s, co) = (p.phi + g).sin_cos();
        let pose = Pose {
            x: p.x + v * dt * co,
            y: p.y + v * dt * s,
            phi: wrap(p.phi + v * dt * g.sin() / b),
        };
        let d_speed = [dt * co, dt * s, dt * g.sin() / b];
        let d_steer = [-v * dt * s, v * dt * co, v * dt * g.cos() / b];
        Motion {
            pose,
            wrt_pose: heading_jacobian(v * dt, s, co),
            wrt_control: Matrix3x2::from_columns(&[d_speed.into(), d_steer.into()]),
        }
    }

    fn noise(&self, _: &SpeedSteer) -> Matrix2<f64> {
        Matrix2::from_diagonal(&Vector2::new(
            self.sigma_speed.powi(2),
            self.sigma_steer.powi(2),
        ))
    }
}

/// A unicycle: speed `v` and turn rate `ω`: `x' = x + v dt cos φ`, `y' = y + v dt sin φ`,
/// `φ' = wrap(φ + ω dt)`; `Q = diag(σ_v², σ_ω²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unicycle {
    /// Speed noise, m/s.
    pub sigma_speed: f64,
    /// Turn-rate noise, rad/s.
    pub sigma_turn: f64,
}

/// Control of [`Unicycle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedTurn {
    /// Speed, m/s.
    pub speed: f64,
    /// Turn rate, rad/s.
    pub turn_rate: f64,
}

impl MotionModel<2> for Unicycle {
    type Control = SpeedTurn;

    fn components(c: &SpeedTurn) -> Vector2<f64> {
        Vector2::new(c.speed, c.turn_rate)
    }

    fn from_components(c: &Vector2<f64>) -> SpeedTurn {
        SpeedTurn {
            speed: c[0],
            turn_rate: c[1],
        }
    }

    fn step(&self, p: &Pose, c: &SpeedTurn, dt: f64) -> Motion<2> {
        let (s, co) = p.phi.sin_cos();
        let v = c.speed;
        let pose = Pose {
            x: p.x + v * dt * co,
            y: p.y + v * dt * s,
            phi: wrap(p.phi + c.turn_rate * dt),
        };
        Motion {
            pose,
            wrt_pose: heading_jacobian(v * dt, s, co),
            wrt_control: Matrix3x2::from_columns(&[
                [dt * co, dt * s, 0.0].into(),
                [0.0, 0.0, dt].into(),
            ]),
        }
    }

    fn noise(&self, _: &SpeedTurn) -> Matrix2<f64> {
        Matrix2::from_diagonal(&Vector2::new(
            self.sigma_speed.powi(2),
            self.sigma_turn.powi(2),
        ))
    }
}

/// `∂pose'/∂pose` of a step of length `step` along the direction `(cos, sin)` that turns with
/// the heading: the identity, plus `∂(x', y')/∂φ = (−step·sin, step·cos)`.
fn heading_jacobian(step: f64, sin: f64, cos: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, -step * sin, 0.0, 1.0, step * cos, 0.0, 0.0, 1.0)
}

/// A range–bearing measurement of a point: range in metres, bearing in radians relative to the
/// vehicle heading (counter-clockwise positive), in (−π, π].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Range, m (> 0).
    pub range: f64,
    /// Bearing, rad.
    pub bearing: f64,
}

impl Observation {
    /// Range finite and positive, bearing finite (any finite bearing is taken modulo 2π);
    /// `index` names the observation in its batch in the error.
    pub fn validate(&self, index: usize) -> Result<()> {
        if self.range.is_finite() && self.range > 0.0 && self.bearing.is_finite() {
            Ok(())
        } else {
            Err(Error::InvalidObservation {
                index,
                range: self.range,
                bearing: self.bearing,
            })
        }
    }
}

/// A time step finite and positive and a control with finite components, as every filter's
/// prediction requires.
pub fn check_step<const C: usize>(dt: f64, components: &SVector<f64, C>) -> Result<()> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidTimeStep(dt));
    }
    if components.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFiniteControl(
            components.iter().copied().collect(),
        ));
    }
    Ok(())
}

/// `h(pose, m)` and its Jacobians: `(z, ∂z/∂pose (2×3), ∂z/∂m (2×2))`.
pub fn observe(pose: &Pose, landmark: [f64; 2]) -> (Observation, [[f64; 3]; 2], [[f64; 2]; 2]) {
    let (dx, dy) = (landmark[0] - pose.x, landmark[1] - pose.y);
    let d2 = dx * dx + dy * dy;
    let d = d2.sqrt();
    let z = Observation {
        range: d,
        bearing: wrap(dy.atan2(dx) - pose.phi),
    };
    let hp = [[-dx / d, -dy / d, 0.0], [dy / d2, -dx / d2, -1.0]];
    let hm = [[dx / d, dy / d], [-dy / d2, dx / d2]];
    (z, hp, hm)
}

/// The landmark in the vehicle frame, `q = R(φ)ᵀ (m − p)`, and its Jacobians
/// `(q, ∂q/∂pose (2×3), ∂q/∂m (2×2))`. Linear in the positions, nonlinear only in the heading:
/// the counterpart of [`observe`], which is linear in the heading and nonlinear in the positions.
pub fn observe_point(pose: &Pose, landmark: [f64; 2]) -> ([f64; 2], [[f64; 3]; 2], [[f64; 2]; 2]) {
    let (dx, dy) = (landmark[0] - pose.x, landmark[1] - pose.y);
    let (s, c) = pose.phi.sin_cos();
    let q = [c * dx + s * dy, -s * dx + c * dy];
    let hp = [[-c, -s, q[1]], [s, -c, -q[0]]];
    let hm = [[c, s], [-s, c]];
    (q, hp, hm)
}

/// The landmark seen at `z` from `pose`, and the Jacobians `(m, ∂m/∂pose (2×3), ∂m/∂z (2×2))`.
pub fn inverse_observe(pose: &Pose, z: &Observation) -> ([f64; 2], [[f64; 3]; 2], [[f64; 2]; 2]) {
    let (s, c) = (pose.phi + z.bearing).sin_cos();
    let r = z.range;
    let m = [pose.x + r * c, pose.y + r * s];
    let gv = [[1.0, 0.0, -r * s], [0.0, 1.0, r * c]];
    let gz = [[c, -r * s], [s, r * c]];
    (m, gv, gz)
}
