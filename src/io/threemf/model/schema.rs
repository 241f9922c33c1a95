//! What the core schema (appendix B.1) allows where: the core elements, which may contain
//! which, the namespaces the reader knows and the well-known metadata names.

/// The core namespace.
pub const CORE_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
/// The production extension's namespace.
pub const PRODUCTION_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";
/// The markup compatibility namespace (ECMA-376 Part 3), the `mc:` of `mc:Ignorable`.
pub const MC_NS: &str = "http://schemas.openxmlformats.org/markup-compatibility/2006";

/// Namespaces whose markup the reader understands, in the ECMA-376 Part 3 sense: markup from
/// them is read (core, production `p:path`) or deliberately ignored, never refused for its
/// namespace. Markup from any other namespace must be covered by `mc:Ignorable`.
pub const KNOWN_NAMESPACES: &[&str] = &[
    CORE_NS,
    // 3MF Consortium extensions.
    "http://schemas.microsoft.com/3dmanufacturing/material/2015/02",
    PRODUCTION_NS,
    "http://schemas.microsoft.com/3dmanufacturing/slice/2015/07",
    "http://schemas.microsoft.com/3dmanufacturing/beamlattice/2017/02",
    "http://schemas.microsoft.com/3dmanufacturing/beamlattice/balls/2020/07",
    "http://schemas.microsoft.com/3dmanufacturing/securecontent/2019/04",
    "http://schemas.microsoft.com/3dmanufacturing/trianglesets/2021/07",
    "http://schemas.microsoft.com/3dmanufacturing/mirroring/2021/07",
    "http://schemas.3mf.io/3dmanufacturing/volumetric/2022/01",
    // The volumetric extension's own XSD names this older host for the same namespace.
    "http://schemas.microsoft.com/3dmanufacturing/volumetric/2022/01",
    "http://schemas.3mf.io/3dmanufacturing/implicit/2023/12",
    "http://schemas.3mf.io/3dmanufacturing/booleanoperations/2023/07",
    "http://schemas.3mf.io/3dmanufacturing/displacement/2023/10",
    // Slicers: PrusaSlicer / SuperSlicer / OrcaSlicer (`slic3rpe:`), Slic3r 1.x, Bambu Studio
    // and OrcaSlicer (`BambuStudio:`), Cura (`cura:`), and tabby's own metadata namespace.
    "http://schemas.slic3r.org/3mf/2017/06",
    "http://link_to_Slic3r_schema.com/2017/06",
    "http://schemas.bambulab.com/package/2021",
    "http://software.ultimaker.com/xml/cura/3mf/2015/10",
    super::super::writer::METADATA_NAMESPACE,
    // XML itself and markup compatibility.
    super::super::xml::XML_NS,
    MC_NS,
];

/// Extensions that may be listed in `requiredextensions`.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[PRODUCTION_NS];
/// Metadata names core §3.4.1 defines.
pub const WELL_KNOWN_METADATA: &[&str] = &[
    "Title",
    "Designer",
    "Description",
    "Copyright",
    "LicenseTerms",
    "Rating",
    "CreationDate",
    "ModificationDate",
    "Application",
];

/// Core elements, as the parser's stack holds them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum El {
    Document,
    Model,
    Metadata,
    Resources,
    BaseMaterials,
    Base,
    Object,
    MetadataGroup,
    Mesh,
    Vertices,
    Vertex,
    Triangles,
    Triangle,
    Components,
    Component,
    Build,
    Item,
    /// An element of another known namespace, ignored with everything inside it.
    Foreign,
    /// An element of an unknown namespace declared ignorable (`mc:Ignorable`): skipped with
    /// everything inside it, unchecked.
    Ignored,
}

impl El {
    pub fn name(self) -> &'static str {
        match self {
            El::Document => "document",
            El::Model => "model",
            El::Metadata => "metadata",
            El::Resources => "resources",
            El::BaseMaterials => "basematerials",
            El::Base => "base",
            El::Object => "object",
            El::MetadataGroup => "metadatagroup",
            El::Mesh => "mesh",
            El::Vertices => "vertices",
            El::Vertex => "vertex",
            El::Triangles => "triangles",
            El::Triangle => "triangle",
            El::Components => "components",
            El::Component => "component",
            El::Build => "build",
            El::Item => "item",
            El::Foreign => "extension element",
            El::Ignored => "ignorable element",
        }
    }

    /// The core element named `local` as a child of `self`, if the schema allows it there.
    pub fn child(self, local: &str) -> Option<El> {
        let el = match local {
            "model" => El::Model,
            "metadata" => El::Metadata,
            "resources" => El::Resources,
            "basematerials" => El::BaseMaterials,
            "base" => El::Base,
            "object" => El::Object,
            "metadatagroup" => El::MetadataGroup,
            "mesh" => El::Mesh,
            "vertices" => El::Vertices,
            "vertex" => El::Vertex,
            "triangles" => El::Triangles,
            "triangle" => El::Triangle,
            "components" => El::Components,
            "component" => El::Component,
            "build" => El::Build,
            "item" => El::Item,
            _ => return None,
        };
        let allowed = match self {
            El::Document => el == El::Model,
            El::Model => matches!(el, El::Metadata | El::Resources | El::Build),
            El::Resources => matches!(el, El::BaseMaterials | El::Object),
            El::BaseMaterials => el == El::Base,
            El::Object => matches!(el, El::MetadataGroup | El::Mesh | El::Components),
            El::Mesh => matches!(el, El::Vertices | El::Triangles),
            El::Vertices => el == El::Vertex,
            El::Triangles => el == El::Triangle,
            El::Components => el == El::Component,
            El::Build => el == El::Item,
            El::Item => el == El::MetadataGroup,
            El::MetadataGroup => el == El::Metadata,
            _ => false,
        };
        allowed.then_some(el)
    }
}

/// Whether `s` is an `ST_ColorValue`: `#RRGGBB` or `#RRGGBBAA`.
pub fn is_color(s: &str) -> bool {
    let s = s.trim();
    s.strip_prefix('#')
        .is_some_and(|h| (h.len() == 6 || h.len() == 8) && h.bytes().all(|b| b.is_ascii_hexdigit()))
}
