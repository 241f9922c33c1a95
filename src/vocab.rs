//! The texture vocabulary: the small closed sets of names a texture is described with (how a
//! unit meets the surface, its walls, how a demonstration continues, what happens at the
//! region's border, how the region is chosen).
//!
//! These types sit below every algorithm and below the hints reader, so that `pattern` and
//! `texture` speak of an [`Edge`] or a [`Profile`] without importing the file format, and the
//! hints format maps onto them (lyon keeps `FillRule` and `LineCap` in its lowest crate the
//! same way). Each enum has **one spelling table**, [`Vocabulary::ALL`]: the hints reader
//! parses with it, the JSON Schema lists it, the report serializes with it, and messages quote
//! it; no name is spelled anywhere else.

/// A closed set of names with one spelling each.
pub trait Vocabulary: Copy + PartialEq + 'static {
    /// Every value, with its spelling (in hints files, the schema and reports), in the order
    /// the schema and messages list them.
    const ALL: &'static [(Self, &'static str)];

    /// The spelling.
    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(v, _)| *v == self)
            .map_or("", |(_, n)| n)
    }

    /// The value spelled `name`, if any.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(v, _)| *v)
    }
}

/// Implements `Serialize` (as the spelling) and `Display` for vocabulary enums.
macro_rules! spelled {
    ($($t:ty),*) => {$(
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str($crate::vocab::Vocabulary::name(*self))
            }
        }

        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::vocab::Vocabulary::name(*self))
            }
        }
    )*};
}
pub(crate) use spelled;

spelled!(Kind, Profile, Pattern, Edge, RegionMethod, ImageOutline);

/// How a unit meets the surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Kind {
    /// Raised by `depth`.
    #[default]
    Bump,
    /// Sunk by `depth`.
    Emboss,
    /// Cut through the wall.
    Hole,
}

impl Vocabulary for Kind {
    const ALL: &'static [(Kind, &'static str)] = &[
        (Kind::Bump, "bump"),
        (Kind::Emboss, "emboss"),
        (Kind::Hole, "hole"),
    ];
}

/// The walls of a raised or sunk unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Profile {
    /// Straight walls.
    #[default]
    Flat,
    /// A rounded top.
    Dome,
    /// Walls meeting at a point or ridge.
    Cone,
    /// Walls sloped at 45°.
    Chamfer,
}

impl Vocabulary for Profile {
    const ALL: &'static [(Profile, &'static str)] = &[
        (Profile::Flat, "flat"),
        (Profile::Dome, "dome"),
        (Profile::Cone, "cone"),
        (Profile::Chamfer, "chamfer"),
    ];
}

/// How the demonstration is continued. As asked for, [`Pattern::Auto`] lets the demonstration
/// decide; as made (in a pattern report), a pattern is never `Auto`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Pattern {
    /// Chosen from the demonstration.
    #[default]
    Auto,
    /// Only the demonstrated units.
    Single,
    /// Along the line through the first two.
    Line,
    /// The lattice of the first three.
    Grid,
    /// Along the stroke.
    Stroke,
    /// A blue-noise fill at the demonstrated spacing.
    Scatter,
    /// An image element tiled over the whole region ([`crate::texture::height`]'s fill).
    Fill,
}

impl Vocabulary for Pattern {
    const ALL: &'static [(Pattern, &'static str)] = &[
        (Pattern::Auto, "auto"),
        (Pattern::Single, "single"),
        (Pattern::Line, "line"),
        (Pattern::Grid, "grid"),
        (Pattern::Stroke, "stroke"),
        (Pattern::Scatter, "scatter"),
        (Pattern::Fill, "fill"),
    ];
}

/// What happens to units at the region's border.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Edge {
    /// Only units wholly inside are kept.
    #[default]
    Whole,
    /// Units are cut at the border.
    Clip,
}

impl Vocabulary for Edge {
    const ALL: &'static [(Edge, &'static str)] = &[(Edge::Whole, "whole"), (Edge::Clip, "clip")];
}

/// How a texture's region is chosen: the names of the region methods, without their
/// parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RegionMethod {
    /// The semantic region around the first unit.
    #[default]
    Auto,
    /// Every face.
    All,
    /// Faces listed by index.
    Faces,
    /// Faces within a distance along the surface.
    Within,
    /// Faces grown across edges under a dihedral angle.
    Smooth,
    /// Brush strokes included in and excluded from another method's faces.
    Paint,
}

impl Vocabulary for RegionMethod {
    const ALL: &'static [(RegionMethod, &'static str)] = &[
        (RegionMethod::Auto, "auto"),
        (RegionMethod::All, "all"),
        (RegionMethod::Faces, "faces"),
        (RegionMethod::Within, "within"),
        (RegionMethod::Smooth, "smooth"),
        (RegionMethod::Paint, "paint"),
    ];
}

/// Which pixels of an image unit make its outline ([`crate::shape::image`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ImageOutline {
    /// The pixels with a non-zero alpha, or (without alpha) the non-black ones.
    #[default]
    Auto,
    /// Every pixel: the image's whole rectangle.
    Rect,
}

impl Vocabulary for ImageOutline {
    const ALL: &'static [(ImageOutline, &'static str)] =
        &[(ImageOutline::Auto, "auto"), (ImageOutline::Rect, "rect")];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value is spelled once, every spelling names one value, and the names round-trip.
    fn check<T: Vocabulary + std::fmt::Debug>() {
        for (i, (v, n)) in T::ALL.iter().enumerate() {
            assert_eq!(v.name(), *n);
            assert_eq!(T::from_name(n), Some(*v));
            for (w, m) in &T::ALL[i + 1..] {
                assert!(v != w && n != m, "{v:?} or {n} listed twice");
            }
        }
        assert_eq!(T::from_name("no-such-name"), None);
    }

    #[test]
    fn every_table_spells_each_value_once() {
        check::<Kind>();
        check::<Profile>();
        check::<Pattern>();
        check::<Edge>();
        check::<RegionMethod>();
        check::<ImageOutline>();
    }

    #[test]
    fn serializes_as_its_spelling() {
        let json = serde_json::to_string(&(Kind::Emboss, Profile::Chamfer, Pattern::Grid)).unwrap();
        assert_eq!(json, r#"["emboss","chamfer","grid"]"#);
        assert_eq!(Edge::Clip.to_string(), "clip");
    }
}
