//! Objects on the seabed as height fields: each shape gives a height in metres at a ground
//! point (0 outside it), and a part is the union (pointwise maximum) of its shapes.

/// One solid shape standing on the seabed. Coordinates are ground metres in the scene's frame
/// (see [`super::Sonar`]): `x` across (away from the sonar for side-scan, to the right for a
/// forward-looking fan), `y` along-track or forward.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Shape {
    /// A superellipsoid mound: plan view `|u/a|^p + |v/b|^p ≤ 1` in the frame rotated by
    /// `heading_deg` (counter-clockwise from the `x` axis), height `h·(1 − ρ^p)^(1/p)` with
    /// `ρ^p` the plan-view expression. `p = 2` is a half-ellipsoid; large `p` a box with
    /// rounded edges (a hull, a deck house).
    Mound {
        /// Centre `[x, y]`, metres.
        centre: [f64; 2],
        /// Half-lengths `[a, b]` along the rotated axes, metres.
        half_lengths: [f64; 2],
        /// Rotation of the `a` axis from `x`, degrees.
        heading_deg: f64,
        /// Height at the centre, metres.
        height: f64,
        /// Squareness exponent `p ≥ 2`.
        squareness: f64,
    },
    /// A lying cylinder with rounded ends (a branch segment, a limb): height
    /// `h·√(1 − (d/radius)²)` at distance `d` from the segment `from`–`to`.
    Capsule {
        /// One end `[x, y]`, metres.
        from: [f64; 2],
        /// The other end, metres.
        to: [f64; 2],
        /// Radius in plan view, metres.
        radius: f64,
        /// Height on the axis, metres.
        height: f64,
    },
}

impl Shape {
    /// Height above the seabed at ground point `(x, y)`; 0 outside the shape.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        match *self {
            Shape::Mound {
                centre,
                half_lengths: [a, b],
                heading_deg,
                height,
                squareness: p,
            } => {
                let (s, c) = heading_deg.to_radians().sin_cos();
                let (dx, dy) = (x - centre[0], y - centre[1]);
                let u = (c * dx + s * dy) / a;
                let v = (-s * dx + c * dy) / b;
                if u.abs() >= 1.0 || v.abs() >= 1.0 {
                    return 0.0; // outside the bounding rectangle: skip the powers
                }
                let rho = u.abs().powf(p) + v.abs().powf(p);
                if rho >= 1.0 {
                    0.0
                } else {
                    height * (1.0 - rho).powf(1.0 / p)
                }
            }
            Shape::Capsule {
                from,
                to,
                radius,
                height,
            } => {
                let (ex, ey) = (to[0] - from[0], to[1] - from[1]);
                let len2 = ex * ex + ey * ey;
                let t = if len2 > 0.0 {
                    (((x - from[0]) * ex + (y - from[1]) * ey) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (dx, dy) = (x - from[0] - t * ex, y - from[1] - t * ey);
                let d2 = (dx * dx + dy * dy) / (radius * radius);
                if d2 >= 1.0 {
                    0.0
                } else {
                    height * (1.0 - d2).sqrt()
                }
            }
        }
    }

    /// The plan-view bounding box `[min_x, min_y, max_x, max_y]`, metres.
    pub fn bounds(&self) -> [f64; 4] {
        match *self {
            Shape::Mound {
                centre,
                half_lengths: [a, b],
                ..
            } => {
                let r = a.max(b);
                [centre[0] - r, centre[1] - r, centre[0] + r, centre[1] + r]
            }
            Shape::Capsule {
                from, to, radius, ..
            } => [
                from[0].min(to[0]) - radius,
                from[1].min(to[1]) - radius,
                from[0].max(to[0]) + radius,
                from[1].max(to[1]) + radius,
            ],
        }
    }

    /// Whether every dimension is finite and positive, so that [`Shape::height_at`] is defined.
    pub(crate) fn is_valid(&self) -> bool {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Shape::Mound {
                centre,
                half_lengths,
                heading_deg,
                height,
                squareness,
            } => {
                finite(centre)
                    && finite(&[*heading_deg, *height, *squareness])
                    && half_lengths.iter().all(|&h| h.is_finite() && h > 0.0)
                    && *height > 0.0
                    && *squareness >= 2.0
            }
            Shape::Capsule {
                from,
                to,
                radius,
                height,
            } => {
                finite(from)
                    && finite(to)
                    && radius.is_finite()
                    && *radius > 0.0
                    && height.is_finite()
                    && *height > 0.0
            }
        }
    }
}

/// A named object: a ground-truth part when `is_part`, otherwise clutter (a rock, debris) that
/// is imaged the same way but carries no label.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Object {
    /// Name in the parts table ("bow section", "head").
    pub name: String,
    /// Whether it is a ground-truth part (labelled) or clutter.
    pub is_part: bool,
    /// Backscatter coefficient relative to the mean seabed (1.0).
    pub reflectivity: f64,
    /// The shapes whose union is the object.
    pub shapes: Vec<Shape>,
}

impl Object {
    /// Height of the object at `(x, y)`: the maximum over its shapes.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.shapes
            .iter()
            .map(|s| s.height_at(x, y))
            .fold(0.0, f64::max)
    }

    /// The union of the shapes' bounding boxes.
    pub fn bounds(&self) -> [f64; 4] {
        self.shapes.iter().map(Shape::bounds).fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |a, b| {
                [
                    a[0].min(b[0]),
                    a[1].min(b[1]),
                    a[2].max(b[2]),
                    a[3].max(b[3]),
                ]
            },
        )
    }
}
