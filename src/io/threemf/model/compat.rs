//! Markup compatibility (ECMA-376 Part 3 §10.1, as 3MF core §2.3 uses it): the ignorable
//! namespaces in scope, `mc:MustUnderstand`, and the check that every element and attribute
//! is from a known namespace or an ignorable one.

use super::schema::{CORE_NS, KNOWN_NAMESPACES, MC_NS};
use super::xml::Attr;
use super::{Parser, ThreeMfError, prefix_namespace};
use quick_xml::NsReader;
use quick_xml::events::BytesStart;
use quick_xml::name::ResolveResult;

impl Parser<'_> {
    /// Reads the markup compatibility attributes of an element at `depth` (ECMA-376 Part 3
    /// §10.1): `mc:Ignorable` adds namespaces to the ignorable scope, `mc:MustUnderstand`
    /// refuses namespaces tabby does not know. `mc:ProcessContent`, `mc:PreserveElements` and
    /// `mc:PreserveAttributes` only matter to a consumer that keeps ignored markup: accepted,
    /// without effect (ignored elements are skipped whole).
    pub(super) fn compatibility(
        &mut self,
        reader: &NsReader<&[u8]>,
        e: &BytesStart<'_>,
        attrs: &[Attr<'_>],
        depth: usize,
        offset: u64,
    ) -> Result<(), ThreeMfError> {
        for a in attrs.iter().filter(|a| a.ns.as_deref() == Some(MC_NS)) {
            let ignorable = match a.local.as_str() {
                "Ignorable" => true,
                "MustUnderstand" => false,
                "ProcessContent" | "PreserveElements" | "PreserveAttributes" => continue,
                _ => {
                    return Err(ThreeMfError::UnsupportedMarkup {
                        part: self.part.clone(),
                        at: self.at(offset),
                        name: qualified_attribute(e, &a.local, MC_NS, reader),
                    });
                }
            };
            for prefix in a.raw.split_ascii_whitespace() {
                let Some(ns) = prefix_namespace(reader, prefix) else {
                    return Err(ThreeMfError::UndeclaredPrefix {
                        part: self.part.clone(),
                        at: self.at(offset),
                        prefix: prefix.to_owned(),
                    });
                };
                if ignorable {
                    self.ignorable.push((depth, ns));
                } else if !KNOWN_NAMESPACES.contains(&ns.as_str()) {
                    return Err(ThreeMfError::UnknownNamespace {
                        part: self.part.clone(),
                        at: self.at(offset),
                        element: e.name().as_ref().to_owned(),
                        attribute: Some(qualified_attribute(e, &a.local, MC_NS, reader).into()),
                        namespace: ns.into(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Leaves the ignorable scope of the elements at `depth` and deeper.
    pub(super) fn leave_scope(&mut self, depth: usize) {
        while self.ignorable.last().is_some_and(|(d, _)| *d >= depth) {
            self.ignorable.pop();
        }
    }

    fn is_ignorable(&self, ns: &str) -> bool {
        self.ignorable.iter().any(|(_, n)| n == ns)
    }

    /// Whether element `e` is from an unknown namespace declared ignorable, to be skipped with
    /// its content; an unknown namespace that is not ignorable is an error, and so is an
    /// element of the markup compatibility namespace (`mc:AlternateContent`).
    pub(super) fn ignorable_element(
        &self,
        ns: Option<&str>,
        e: &BytesStart<'_>,
        offset: u64,
    ) -> Result<bool, ThreeMfError> {
        let Some(ns) = ns else {
            return Ok(false);
        };
        if ns == CORE_NS {
            return Ok(false);
        }
        let name = || e.name().as_ref().to_owned();
        if ns == MC_NS {
            return Err(ThreeMfError::UnsupportedMarkup {
                part: self.part.clone(),
                at: self.at(offset),
                name: name(),
            });
        }
        if KNOWN_NAMESPACES.contains(&ns) {
            return Ok(false);
        }
        if self.is_ignorable(ns) {
            return Ok(true);
        }
        Err(ThreeMfError::UnknownNamespace {
            part: self.part.clone(),
            at: self.at(offset),
            element: name(),
            attribute: None,
            namespace: ns.into(),
        })
    }

    /// Refuses an attribute of an unknown namespace that is not declared ignorable.
    pub(super) fn check_attribute_namespaces(
        &self,
        reader: &NsReader<&[u8]>,
        e: &BytesStart<'_>,
        attrs: &[Attr<'_>],
        offset: u64,
    ) -> Result<(), ThreeMfError> {
        for a in attrs {
            let Some(ns) = a.ns.as_deref() else {
                continue;
            };
            if KNOWN_NAMESPACES.contains(&ns) || self.is_ignorable(ns) {
                continue;
            }
            return Err(ThreeMfError::UnknownNamespace {
                part: self.part.clone(),
                at: self.at(offset),
                element: e.name().as_ref().to_owned(),
                attribute: Some(qualified_attribute(e, &a.local, ns, reader).into()),
                namespace: ns.into(),
            });
        }
        Ok(())
    }
}

/// The attribute of `e` with local name `local` in namespace `ns`, as written (`mc:Foo`).
fn qualified_attribute(
    e: &BytesStart<'_>,
    local: &str,
    ns: &str,
    reader: &NsReader<&[u8]>,
) -> String {
    e.attributes()
        .flatten()
        .map(|a| a.key)
        .find(|k| {
            k.local_name().as_ref() == local
                && matches!(reader.resolver().resolve_attribute(*k).0, ResolveResult::Bound(n) if n.0 == ns)
        })
        .map_or_else(|| local.to_owned(), |k| k.as_ref().to_owned())
}
