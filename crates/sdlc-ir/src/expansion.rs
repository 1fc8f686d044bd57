//! [`Expansion`]: an origin's chain of `use` sites, shared between origins.
//!
//! Every object of a macro body expanded a million times has a chain of a few `use` sites,
//! and the chains of objects from the same expansion share all of it: the chain is a
//! persistent list (each link points to the chain of the enclosing `use`), so an origin costs
//! one reference-counted pointer, and the lowering builds each link once per expansion
//! instead of copying every site (with its name) into every origin.
//!
//! In JSON (and in the schema, `Debug` and equality) it is exactly the array of
//! [`ExpansionSite`]s, innermost first, that a `Vec<ExpansionSite>` would be.

use crate::ExpansionSite;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::sync::Arc;

/// The chain of `use` sites that led to a statement, innermost first; empty at top level.
#[derive(Clone, Default)]
pub struct Expansion(Option<Arc<Link>>);

struct Link {
    site: ExpansionSite,
    /// The chain of the `use` this site was found in.
    outer: Expansion,
    /// The number of sites from this one outwards.
    len: usize,
}

impl Expansion {
    /// The empty chain (a top-level statement).
    pub const fn new() -> Self {
        Expansion(None)
    }

    /// The chain of `site`, found inside the expansion `outer` (which is shared, not copied).
    pub fn within(site: ExpansionSite, outer: &Expansion) -> Self {
        Expansion(Some(Arc::new(Link {
            site,
            outer: outer.clone(),
            len: outer.len() + 1,
        })))
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_none()
    }

    pub fn len(&self) -> usize {
        self.0.as_ref().map_or(0, |l| l.len)
    }

    /// The innermost site.
    pub fn first(&self) -> Option<&ExpansionSite> {
        self.0.as_ref().map(|l| &l.site)
    }

    /// The sites, innermost first.
    pub fn iter(&self) -> Iter<'_> {
        Iter {
            next: self.0.as_deref(),
        }
    }
}

/// The sites of an [`Expansion`], innermost first.
#[derive(Clone)]
pub struct Iter<'a> {
    next: Option<&'a Link>,
}

impl<'a> Iterator for Iter<'a> {
    type Item = &'a ExpansionSite;

    fn next(&mut self) -> Option<&'a ExpansionSite> {
        let link = self.next?;
        self.next = link.outer.0.as_deref();
        Some(&link.site)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.next.map_or(0, |l| l.len);
        (n, Some(n))
    }
}

impl ExactSizeIterator for Iter<'_> {}

impl fmt::Debug for Iter<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.clone()).finish()
    }
}

impl<'a> IntoIterator for &'a Expansion {
    type Item = &'a ExpansionSite;
    type IntoIter = Iter<'a>;

    fn into_iter(self) -> Iter<'a> {
        self.iter()
    }
}

impl From<Vec<ExpansionSite>> for Expansion {
    /// The chain of `sites`, innermost first.
    fn from(sites: Vec<ExpansionSite>) -> Self {
        sites
            .into_iter()
            .rev()
            .fold(Expansion::new(), |outer, site| {
                Expansion::within(site, &outer)
            })
    }
}

impl FromIterator<ExpansionSite> for Expansion {
    fn from_iter<I: IntoIterator<Item = ExpansionSite>>(iter: I) -> Self {
        Expansion::from(iter.into_iter().collect::<Vec<_>>())
    }
}

impl Drop for Expansion {
    /// Unlinks iteratively: a chain read from JSON can be any length, and the default
    /// recursive drop would use stack in proportion to it.
    fn drop(&mut self) {
        let mut next = self.0.take();
        while let Some(link) = next {
            next = Arc::into_inner(link).and_then(|mut l| l.outer.0.take());
        }
    }
}

impl PartialEq for Expansion {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl fmt::Debug for Expansion {
    /// As a `Vec<ExpansionSite>` prints.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl Serialize for Expansion {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

impl<'de> Deserialize<'de> for Expansion {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Vec::<ExpansionSite>::deserialize(d).map(Expansion::from)
    }
}

impl schemars::JsonSchema for Expansion {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        <Vec<ExpansionSite> as schemars::JsonSchema>::schema_name()
    }

    fn schema_id() -> std::borrow::Cow<'static, str> {
        <Vec<ExpansionSite> as schemars::JsonSchema>::schema_id()
    }

    fn inline_schema() -> bool {
        <Vec<ExpansionSite> as schemars::JsonSchema>::inline_schema()
    }

    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        <Vec<ExpansionSite> as schemars::JsonSchema>::json_schema(g)
    }
}

#[cfg(feature = "arbitrary")]
impl<'a> arbitrary::Arbitrary<'a> for Expansion {
    fn arbitrary(u: &mut arbitrary::Unstructured<'a>) -> arbitrary::Result<Self> {
        Vec::<ExpansionSite>::arbitrary(u).map(Expansion::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn site(name: &str, at: u32) -> ExpansionSite {
        ExpansionSite {
            name: name.into(),
            span: [at, at + 1],
            line: at,
            column: 1,
        }
    }

    #[test]
    fn a_chain_is_its_sites_innermost_first() {
        let sites = vec![site("cell", 3), site("row", 2), site("grid", 1)];
        let chain = Expansion::from(sites.clone());
        assert_eq!(chain.len(), 3);
        assert_eq!(chain.first(), Some(&sites[0]));
        assert_eq!(chain.iter().cloned().collect::<Vec<_>>(), sites);
        assert_eq!(format!("{chain:?}"), format!("{sites:?}"));
        assert_eq!(
            serde_json::to_string(&chain).ok(),
            serde_json::to_string(&sites).ok()
        );
        let back: Expansion = serde_json::from_str("[]").unwrap_or_else(|_| chain.clone());
        assert!(back.is_empty());
        assert_eq!(format!("{back:?}"), "[]");
    }

    #[test]
    fn shared_tails_compare_by_their_sites() {
        let outer = Expansion::from(vec![site("grid", 1)]);
        let a = Expansion::within(site("row", 2), &outer);
        let b = Expansion::from(vec![site("row", 2), site("grid", 1)]);
        assert_eq!(a, b);
        assert_ne!(a, outer);
        assert_ne!(a, Expansion::within(site("row", 3), &outer));
    }

    #[test]
    fn a_very_long_chain_drops_without_recursing() {
        let chain: Expansion = (0..1_000_000).map(|i| site("m", i)).collect();
        assert_eq!(chain.len(), 1_000_000);
        drop(chain);
    }
}
