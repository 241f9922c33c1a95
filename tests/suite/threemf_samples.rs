//! The 3MF Consortium's conformance files: every core sample and `mustpass` file opens, and
//! every core `mustfail` file is refused for its own reason, except the two the table says
//! open with a warning and why. Each file's expected outcome is pinned in the table below.

use crate::common;

use std::path::PathBuf;
use tabby::io::threemf::{self, ThreeMfError};

fn samples(dir: &str) -> PathBuf {
    common::shared_data().join("3mf-samples").join(dir)
}

/// What a conformance file must give.
#[derive(Debug)]
enum Expect {
    /// Opens without warnings.
    Opens,
    /// Opens, with a warning containing this text.
    Warns(&'static str),
    /// Refused; the check names the error variant.
    Fails(fn(&ThreeMfError) -> bool),
}

use Expect::*;

/// Every `mustfail` file and what tabby gives for it. The `3MF100_Extension_*` files are about
/// the materials extension, whose markup a core reader ignores; those refused here are
/// refused by a core rule they also break (resource ids unique within the model, §3.4.2).
const MUSTFAIL: &[(&str, Expect)] = &[
    (
        "MUSTFAIL_Chapter2.1.1a_PartsRelationships_NonExist3DModelPart",
        Fails(|e| matches!(e, ThreeMfError::NoStartPart)),
    ),
    (
        "MUSTFAIL_Chapter2.1.1b_PartsRelationships_LinkToExternal",
        Fails(|e| matches!(e, ThreeMfError::ExternalTarget { .. })),
    ),
    (
        "MUSTFAIL_Chapter2.1.2_PartsRelationships_MoreThanOne3DModelPart",
        Fails(|e| matches!(e, ThreeMfError::MultipleStartParts { .. })),
    ),
    // PrusaSlicer writes such files: a missing thumbnail is a warning.
    (
        "MUSTFAIL_Chapter2.1.3_PartsRelationships_NonExistThumbnailPart",
        Warns("thumbnail"),
    ),
    (
        "MUSTFAIL_Chapter2.1.4_PartsRelationships_MoreThanOnePrintTicket",
        Fails(|e| matches!(e, ThreeMfError::MultiplePrintTickets { .. })),
    ),
    (
        "MUSTFAIL_Chapter2.3.2a_NonUTF_Encoding",
        Fails(|e| matches!(e, ThreeMfError::InvalidUtf8 { .. })),
    ),
    (
        "MUSTFAIL_Chapter2.3.2b_DataTypeDefinitionInXMLMarkup",
        Fails(|e| matches!(e, ThreeMfError::Doctype { .. })),
    ),
    // Same markup as MUSTPASS_Chapter2.3a (an attribute of an unknown namespace on a core
    // element) without the mustpass file's mc:Ignorable: markup compatibility refuses it.
    (
        "MUSTFAIL_Chapter2.3.2c_UndefinedNameSpaceInXDS",
        Fails(|e| {
            matches!(
                e,
                ThreeMfError::UnknownNamespace {
                    element,
                    attribute: Some(attribute),
                    namespace,
                    at,
                    ..
                } if element == "vertices"
                    && &**attribute == "v2:newproperty"
                    && &**namespace == "http://schemas.microsoft.com/3dmanufacturing/v2"
                    && at.line == 56
            )
        }),
    ),
    (
        "MUSTFAIL_Chapter2.3.2d_UndefinedXMLXSIInXSDSchema",
        Fails(|e| matches!(e, ThreeMfError::UndeclaredPrefix { .. })),
    ),
    (
        "MUSTFAIL_Chapter2.3.4_WhiteSpace",
        Fails(|e| matches!(e, ThreeMfError::ForbiddenAttribute { .. })),
    ),
    // Not refused, on purpose. This file differs from MUSTPASS_Chapter3.4.1c in one thing
    // only: its unknown, unprefixed metadata name is "Undefined" where the mustpass file's is
    // "MustIgnore". A rule cannot refuse one and accept the other without reading meaning
    // into the name string, so both follow §3.4.1 ("Consumers SHOULD ignore any metadata
    // with a name they do not recognize") and open with a warning naming the metadata.
    (
        "MUSTFAIL_Chapter3.4.1a_MissingMetadataName",
        Warns("Undefined"),
    ),
    (
        "MUSTFAIL_Chapter3.4.1b_DuplicatedMetadataName",
        Fails(|e| matches!(e, ThreeMfError::DuplicateMetadata { .. })),
    ),
    (
        "MUSTFAIL_Chapter3.4.3.1a_NotMatchingObjectIdInBuildItem",
        Fails(|e| matches!(e, ThreeMfError::MissingReference { id: 14, .. })),
    ),
    (
        "MUSTFAIL_Chapter3.4.3.1b_BuildItemReferToObjectOfTypeOther",
        Fails(|e| matches!(e, ThreeMfError::BuildItemOther { object: 8, .. })),
    ),
    (
        "MUSTFAIL_Chapter3.4a_MoreThanOneModel",
        Fails(|e| matches!(e, ThreeMfError::UnexpectedElement { .. })),
    ),
    (
        "MUSTFAIL_Chapter3.4b_MissingBuildElement",
        Fails(|e| {
            matches!(
                e,
                ThreeMfError::MissingElement {
                    element: "build",
                    ..
                }
            )
        }),
    ),
    (
        "MUSTFAIL_Chapter3.4c_MissingResourceElement",
        Fails(|e| {
            matches!(
                e,
                ThreeMfError::MissingElement {
                    element: "resources",
                    ..
                }
            )
        }),
    ),
    (
        "MUSTFAIL_Chapter4a_InvalidObjectType",
        Fails(|e| {
            matches!(
                e,
                ThreeMfError::InvalidAttribute {
                    attribute: "type",
                    ..
                }
            )
        }),
    ),
    (
        "MUSTFAIL_Chapter4b_PID_IsNotSpecified",
        Fails(|e| matches!(e, ThreeMfError::PindexWithoutPid { object: 7, .. })),
    ),
    (
        "MUSTFAIL_Chapter5a_DuplicatedBaseMaterials",
        Fails(|e| matches!(e, ThreeMfError::DuplicateResourceId { id: 1, .. })),
    ),
];

fn check(path: &PathBuf, expect: &Expect) {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let result = threemf::read(&bytes);
    match (expect, &result) {
        (Opens, Ok(p)) => {
            assert!(
                p.warnings().is_empty(),
                "{name}: unexpected warnings {:?}",
                p.warnings()
            );
            let m = p.to_model();
            assert!(!m.objects.is_empty(), "{name}: no objects");
            for o in &m.objects {
                o.mesh.sanity_check();
                assert!(!o.mesh.triangles.is_empty(), "{name}: empty object");
            }
        }
        (Warns(text), Ok(p)) => assert!(
            p.warnings().iter().any(|w| w.contains(text)),
            "{name}: expected a warning about {text:?}, got {:?}",
            p.warnings()
        ),
        (Fails(check), Err(e)) => assert!(check(e), "{name}: refused for the wrong reason: {e}"),
        (_, Err(e)) => panic!("{name}: expected {expect:?}, refused: {e}"),
        (_, Ok(p)) => panic!("{name}: expected a refusal, opened with {:?}", p.warnings()),
    }
}

#[test]
fn core_samples_open() {
    let mut n = 0;
    for entry in std::fs::read_dir(samples("core")).unwrap() {
        check(&entry.unwrap().path(), &Opens);
        n += 1;
    }
    assert!(n >= 8, "only {n} core samples");
}

#[test]
fn mustpass_files_open() {
    let mut n = 0;
    for entry in std::fs::read_dir(samples("mustpass")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let expect = if name.contains("3.4.1c") {
            Warns("MustIgnore")
        } else {
            Opens
        };
        check(&path, &expect);
        n += 1;
    }
    assert_eq!(n, 13);
}

#[test]
fn core_mustfail_files_give_their_pinned_outcome() {
    let listed: Vec<&str> = MUSTFAIL.iter().map(|(n, _)| *n).collect();
    for entry in std::fs::read_dir(samples("mustfail")).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        if stem.starts_with("MUSTFAIL_Chapter") {
            assert!(
                listed.contains(&stem.as_str()),
                "{stem} is not in the table"
            );
        }
    }
    for (name, expect) in MUSTFAIL {
        check(&samples("mustfail").join(format!("{name}.3mf")), expect);
    }
}

/// The materials-extension `mustfail` files refused by the core rule that resource ids are
/// unique within a model (§3.4.2); every other `MUSTFAIL_3MF100_Extension_*` file breaks only
/// rules of the materials extension, whose markup a core reader ignores, so it opens.
const EXTENSION_REFUSED: &[(&str, u32)] = &[
    (
        "MUSTFAIL_3MF100_Extension_Chapter2_DuplicatedColorGroupId",
        3,
    ),
    (
        "MUSTFAIL_3MF100_Extension_Chapter2_DuplicatedIdAcrossGroup",
        2,
    ),
    (
        "MUSTFAIL_3MF100_Extension_Chapter3_DuplicatedTexture2DGroup",
        4,
    ),
    (
        "MUSTFAIL_3MF100_Extension_Chapter4a_DuplicatedCompositeMaterials",
        5,
    ),
];

#[test]
fn materials_extension_mustfail_files_are_judged_by_core_rules() {
    let mut n = 0;
    for entry in std::fs::read_dir(samples("mustfail")).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        if !stem.starts_with("MUSTFAIL_3MF100_Extension") {
            continue;
        }
        n += 1;
        let result = threemf::read(&std::fs::read(&path).unwrap());
        match EXTENSION_REFUSED.iter().find(|(s, _)| *s == stem) {
            Some(&(_, dup)) => assert!(
                matches!(result, Err(ThreeMfError::DuplicateResourceId { id, .. }) if id == dup),
                "{stem}: {:?}",
                result.err()
            ),
            None => check(&path, &Opens),
        }
    }
    assert_eq!(n, 18);
}
