//! What the core schema (appendix B.1) allows where: the core elements, which may contain
//! which, the namespaces and the well-known metadata names.

/// The core namespace.
pub const CORE_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
/// The production extension's namespace.
pub const PRODUCTION_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";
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
    /// An element of another namespace, ignored with everything inside it.
    Foreign,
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
