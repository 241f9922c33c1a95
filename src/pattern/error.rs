//! Why a pattern cannot be inferred.

/// Why a pattern cannot be inferred.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PatternError {
    /// No demonstrated unit.
    #[error("the demonstration has no unit")]
    NoDemonstration,
    /// A demonstrated unit with a non-finite position or rotation, or a scale that is not > 0.
    #[error("demonstrated unit {unit}: its {what} is {value}, which is not valid")]
    InvalidDemonstration {
        /// Which unit (0-based).
        unit: usize,
        /// `uv`, `rotation` or `scale`.
        what: &'static str,
        /// The value (for `uv`, its first non-finite coordinate).
        value: f64,
    },
    /// The first axis given for a single unit is not a non-zero finite vector.
    #[error("the first axis {x}, {y} is not a non-zero direction")]
    InvalidFirstAxis {
        /// Its u.
        x: f64,
        /// Its v.
        y: f64,
    },
    /// The pattern needs more demonstrated units.
    #[error("pattern \"{pattern}\" needs at least {needed} demonstrated units, there are {got}")]
    TooFewUnits {
        /// The pattern.
        pattern: &'static str,
        /// How many it needs.
        needed: usize,
        /// How many there are.
        got: usize,
    },
    /// Two demonstrated units that define the pattern's steps are at the same place.
    #[error(
        "demonstrated units {first} and {second} are {distance} apart: they cannot give a step"
    )]
    CoincidentUnits {
        /// One unit.
        first: usize,
        /// The other.
        second: usize,
        /// Their distance in UV.
        distance: f64,
    },
    /// `pattern: stroke` without a usable stroke.
    #[error("pattern \"stroke\" needs a stroke of at least two distinct points")]
    NoStroke,
    /// A stroke point is not finite.
    #[error("stroke point {point} is not finite")]
    NonFiniteStroke {
        /// Which point (0-based).
        point: usize,
    },
    /// The count is smaller than the demonstrated units along an axis.
    #[error(
        "count {count} along axis {axis} is below the {needed} demonstrated units it must include"
    )]
    CountBelowDemonstrated {
        /// 0 the first axis, 1 the second.
        axis: usize,
        /// The count.
        count: u32,
        /// The units demonstrated along it.
        needed: u32,
    },
    /// A count that does not apply to the pattern.
    #[error("a count of {given} does not apply to pattern \"{pattern}\"")]
    CountNotApplicable {
        /// The pattern.
        pattern: &'static str,
        /// The count as written.
        given: String,
    },
    /// The shape has no polygon with an outer ring.
    #[error("the unit's shape has no polygon")]
    EmptyShape,
    /// The chart has no face, or its UV list does not match its faces.
    #[error("the chart has {faces} faces and {uvs} UV triangles")]
    EmptyChart {
        /// Its faces.
        faces: usize,
        /// Its UV triangles.
        uvs: usize,
    },
    /// A chart face is not a face of the mesh.
    #[error("chart face {face} is not a face of the mesh")]
    ChartMismatch {
        /// The face.
        face: u32,
    },
    /// A demonstrated unit does not lie in the region (wholly, with `edge: whole`).
    #[error(
        "demonstrated unit {unit} does not fit in the region{}",
        if *whole { " (edge: whole keeps only units wholly inside; try edge: clip)" } else { "" }
    )]
    DemonstratedOutside {
        /// Which unit (0-based).
        unit: usize,
        /// Whether `edge` is `whole`.
        whole: bool,
    },
    /// The pattern would visit more units than [`super::PatternOptions::max_units`].
    #[error("the pattern would visit {estimated} units, more than the limit of {limit}")]
    TooManyUnits {
        /// The estimate.
        estimated: u64,
        /// The limit.
        limit: usize,
    },
}
