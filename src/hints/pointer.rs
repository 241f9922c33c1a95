//! Typed places in a hints file, for errors found after reading: the pipeline names a value
//! of one texture ([`TexturePointer`]) and this module alone spells its JSON pointer, so that
//! the format's layout stays in `hints`.

use crate::region::paint::PaintSide;

/// A value of one texture of a hints file, that an error after reading may point at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexturePointer {
    /// The texture object itself.
    Texture,
    /// `object`.
    Object,
    /// `part`.
    Part,
    /// `element/kind`.
    Kind,
    /// `element/depth`.
    Depth,
    /// `element/shape`.
    Shape,
    /// `demonstration`, the list of demonstrated units.
    Demonstration,
    /// `demonstration/k/at`: where demonstrated unit `k` (from 0) was placed.
    UnitAt(usize),
    /// `space`.
    Space,
    /// `stroke`.
    Stroke,
    /// `stroke/k`: point `k` (from 0) of the stroke.
    StrokePoint(usize),
    /// `pattern`.
    Pattern,
    /// `count`.
    Count,
    /// `region`.
    Region,
    /// `region/within/center`.
    WithinCenter,
    /// `region/paint/SIDE/stroke/points/point`: a point of a painted region's brush stroke.
    PaintPoint {
        /// `include` or `exclude`.
        side: PaintSide,
        /// The stroke's index in its list, from 0.
        stroke: usize,
        /// The point's index in the stroke, from 0.
        point: usize,
    },
}

impl TexturePointer {
    /// The JSON pointer of this value in texture `texture` (from 0).
    pub fn pointer(self, texture: usize) -> String {
        let tail = match self {
            TexturePointer::Texture => String::new(),
            TexturePointer::Object => "/object".to_owned(),
            TexturePointer::Part => "/part".to_owned(),
            TexturePointer::Kind => "/element/kind".to_owned(),
            TexturePointer::Depth => "/element/depth".to_owned(),
            TexturePointer::Shape => "/element/shape".to_owned(),
            TexturePointer::Demonstration => "/demonstration".to_owned(),
            TexturePointer::UnitAt(k) => format!("/demonstration/{k}/at"),
            TexturePointer::Space => "/space".to_owned(),
            TexturePointer::Stroke => "/stroke".to_owned(),
            TexturePointer::StrokePoint(k) => format!("/stroke/{k}"),
            TexturePointer::Pattern => "/pattern".to_owned(),
            TexturePointer::Count => "/count".to_owned(),
            TexturePointer::Region => "/region".to_owned(),
            TexturePointer::WithinCenter => "/region/within/center".to_owned(),
            TexturePointer::PaintPoint {
                side,
                stroke,
                point,
            } => format!("/region/paint/{side}/{stroke}/points/{point}"),
        };
        format!("/textures/{texture}{tail}")
    }
}

#[cfg(test)]
mod tests {
    use super::TexturePointer;

    #[test]
    fn pointers_are_those_the_reader_uses() {
        assert_eq!(TexturePointer::Texture.pointer(2), "/textures/2");
        assert_eq!(
            TexturePointer::UnitAt(1).pointer(0),
            "/textures/0/demonstration/1/at"
        );
        assert_eq!(
            TexturePointer::StrokePoint(3).pointer(1),
            "/textures/1/stroke/3"
        );
        assert_eq!(
            TexturePointer::WithinCenter.pointer(0),
            "/textures/0/region/within/center"
        );
        assert_eq!(
            TexturePointer::PaintPoint {
                side: super::PaintSide::Exclude,
                stroke: 1,
                point: 4
            }
            .pointer(0),
            "/textures/0/region/paint/exclude/1/points/4"
        );
    }
}
