//! Minimum-curvature trajectory: from survey stations (MD, inclination,
//! azimuth) to TVD, north, east and dogleg severity, and the hole's
//! direction and position at any measured depth, interpolated along the
//! circular arc the method assumes between stations.
//!
//! Directions are unit vectors in (north, east, down); between two stations
//! the hole turns at constant curvature through the dogleg angle β in the
//! plane of the two directions.

use bitbounce_model::{Model, Station};

/// Below this dogleg (rad) a segment is straight: the ratio factor is 1 and
/// directions interpolate linearly (the arc formulas divide by sin β).
const STRAIGHT: f64 = 1e-9;

/// Below this horizontal component of the direction the hole is vertical and
/// its azimuth is undefined.
const VERTICAL: f64 = 1e-12;

/// The hole at one measured depth, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPoint {
    /// Measured depth, m.
    pub md: f64,
    /// rad from vertical.
    pub inclination: f64,
    /// rad clockwise from north (of the nearest non-vertical direction when
    /// the hole is vertical here).
    pub azimuth: f64,
    /// True vertical depth below the top of the string, m.
    pub tvd: f64,
    /// m
    pub north: f64,
    /// m
    pub east: f64,
    /// Dogleg severity of the survey interval this point lies in, rad/m.
    pub dogleg_severity: f64,
}

impl TrajectoryPoint {
    /// Whether the hole is vertical here (its azimuth means nothing).
    pub fn is_vertical(&self) -> bool {
        self.inclination.sin().abs() < VERTICAL
    }
}

/// The trajectory through the survey stations.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// At the stations, MD increasing; `dogleg_severity` of station k is that
    /// of the interval below it (the last repeats the one above).
    stations: Vec<TrajectoryPoint>,
}

/// Unit direction (north, east, down) of inclination `i`, azimuth `a`.
fn direction(i: f64, a: f64) -> [f64; 3] {
    [i.sin() * a.cos(), i.sin() * a.sin(), i.cos()]
}

/// Minimum curvature: the dogleg angle between two directions, rad,
/// `β = 2 asin(|t₂ − t₁|/2)` (the same angle as `acos(cos ΔI − sin I₁ sin I₂
/// (1 − cos ΔA))`, without its rounding near 0).
pub fn dogleg(t1: [f64; 3], t2: [f64; 3]) -> f64 {
    let chord = ((t2[0] - t1[0]).powi(2) + (t2[1] - t1[1]).powi(2) + (t2[2] - t1[2]).powi(2)).sqrt();
    2.0 * (chord / 2.0).min(1.0).asin()
}

/// Minimum curvature ratio factor `RF = (2/β) tan(β/2)`, 1 for a straight
/// segment (dimensionless).
pub fn ratio_factor(dogleg: f64) -> f64 {
    if dogleg < STRAIGHT {
        1.0
    } else {
        2.0 / dogleg * (dogleg / 2.0).tan()
    }
}

/// Minimum curvature step over `length` (m) from direction `t1` to `t2`:
/// `Δ(N, E, TVD) = length/2 · (t₁ + t₂) · RF`, m.
pub fn minimum_curvature_step(length: f64, t1: [f64; 3], t2: [f64; 3]) -> [f64; 3] {
    let rf = ratio_factor(dogleg(t1, t2));
    [0, 1, 2].map(|k| length / 2.0 * (t1[k] + t2[k]) * rf)
}

/// The direction a fraction `f` of the way along the arc from `t1` to `t2`
/// (spherical interpolation through the dogleg `beta`).
fn along_arc(t1: [f64; 3], t2: [f64; 3], beta: f64, f: f64) -> [f64; 3] {
    let (w1, w2) = if beta < STRAIGHT {
        (1.0 - f, f)
    } else {
        (((1.0 - f) * beta).sin() / beta.sin(), (f * beta).sin() / beta.sin())
    };
    let t = [0, 1, 2].map(|k| w1 * t1[k] + w2 * t2[k]);
    let norm = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
    t.map(|c| c / norm)
}

/// Inclination and azimuth of a unit direction; `fallback` azimuth when it
/// is vertical.
fn angles(t: [f64; 3], fallback: f64) -> (f64, f64) {
    let horizontal = t[0].hypot(t[1]);
    let inclination = horizontal.atan2(t[2]);
    let azimuth = if horizontal < VERTICAL { fallback } else { t[1].atan2(t[0]).rem_euclid(std::f64::consts::TAU) };
    (inclination, azimuth)
}

impl Trajectory {
    /// A vertical hole from MD 0 to `length` (m).
    pub fn vertical(length: f64) -> Self {
        let station = |md| Station { md, inclination: 0.0, azimuth: 0.0 };
        Self::from_stations(&[station(0.0), station(length)])
    }

    /// The model's survey, or a vertical hole down to the bit.
    pub fn from_model(model: &Model) -> Self {
        match &model.well.survey {
            Some(survey) => Self::from_stations(&survey.stations),
            None => Self::vertical(model.string_length()),
        }
    }

    /// Minimum curvature through `stations` (at least two, MD increasing, as
    /// the model checks), starting at the origin.
    pub fn from_stations(stations: &[Station]) -> Self {
        let mut points: Vec<TrajectoryPoint> = Vec::with_capacity(stations.len());
        for (k, s) in stations.iter().enumerate() {
            let point = match points.last() {
                None => TrajectoryPoint {
                    md: s.md,
                    inclination: s.inclination,
                    azimuth: s.azimuth,
                    tvd: s.md * s.inclination.cos(),
                    north: s.md * s.inclination.sin() * s.azimuth.cos(),
                    east: s.md * s.inclination.sin() * s.azimuth.sin(),
                    dogleg_severity: 0.0,
                },
                Some(above) => {
                    let prev = stations[k - 1];
                    let (t1, t2) = (direction(prev.inclination, prev.azimuth), direction(s.inclination, s.azimuth));
                    let [dn, de, dz] = minimum_curvature_step(s.md - prev.md, t1, t2);
                    TrajectoryPoint {
                        md: s.md,
                        inclination: s.inclination,
                        azimuth: s.azimuth,
                        tvd: above.tvd + dz,
                        north: above.north + dn,
                        east: above.east + de,
                        dogleg_severity: dogleg(t1, t2) / (s.md - prev.md),
                    }
                }
            };
            points.push(point);
        }
        // Each station carries the severity of the interval below it.
        for k in 0..points.len().saturating_sub(1) {
            points[k].dogleg_severity = points[k + 1].dogleg_severity;
        }
        Trajectory { stations: points }
    }

    /// The stations with their positions.
    pub fn stations(&self) -> &[TrajectoryPoint] {
        &self.stations
    }

    /// Largest dogleg severity of any survey interval, rad/m.
    pub fn max_dogleg_severity(&self) -> f64 {
        self.stations.iter().map(|p| p.dogleg_severity).fold(0.0, f64::max)
    }

    /// The hole at measured depth `md` (m), on the arc of the survey interval
    /// that holds it (a station belongs to the interval below it); above the
    /// first or below the last station the hole runs straight on.
    pub fn at(&self, md: f64) -> TrajectoryPoint {
        let n = self.stations.len();
        let k = self.stations[..n - 1].partition_point(|p| p.md <= md).saturating_sub(1).min(n - 2);
        let (a, b) = (self.stations[k], self.stations[k + 1]);
        let (t1, t2) = (direction(a.inclination, a.azimuth), direction(b.inclination, b.azimuth));
        let span = b.md - a.md;
        let fallback = if b.inclination.sin().abs() >= VERTICAL { b.azimuth } else { a.azimuth };
        if md < a.md || md > b.md {
            // Straight on from the nearest station.
            let (from, t) = if md < a.md { (a, t1) } else { (b, t2) };
            let ds = md - from.md;
            return TrajectoryPoint {
                md,
                tvd: from.tvd + ds * t[2],
                north: from.north + ds * t[0],
                east: from.east + ds * t[1],
                dogleg_severity: 0.0,
                ..from
            };
        }
        let beta = dogleg(t1, t2);
        let f = (md - a.md) / span;
        let t = along_arc(t1, t2, beta, f);
        let (inclination, azimuth) = angles(t, fallback);
        let [dn, de, dz] = minimum_curvature_step(md - a.md, t1, t);
        TrajectoryPoint {
            md,
            inclination,
            azimuth,
            tvd: a.tvd + dz,
            north: a.north + dn,
            east: a.east + de,
            dogleg_severity: a.dogleg_severity,
        }
    }
}
