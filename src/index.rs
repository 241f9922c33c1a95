//! Optional indices in four bytes, for the per-face and per-vertex tables that hold millions of
//! entries: [`OptIndex`] is an index below `u32::MAX` or [`OptIndex::NONE`], where an
//! `Option<u32>` would take eight bytes. Tables that live only inside one function use
//! `Option<u32>`, which costs nothing there.

/// The raw value that stands for "no index" in the tables that store `u32`s directly
/// ([`crate::mesh::adjacency::NO_FACE`], the BVH's and the linear solver's markers).
pub const NONE_RAW: u32 = u32::MAX;

/// An index into a table of at most `u32::MAX - 1` entries, or none.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct OptIndex(u32);

impl OptIndex {
    /// No index.
    pub const NONE: OptIndex = OptIndex(NONE_RAW);

    /// The index `i`, which must be below `u32::MAX` (checked in debug builds; in release a
    /// value of `u32::MAX` reads as none).
    pub fn some(i: u32) -> OptIndex {
        debug_assert_ne!(i, NONE_RAW, "u32::MAX is not an index");
        OptIndex(i)
    }

    /// The index, if there is one.
    pub fn get(self) -> Option<u32> {
        (self.0 != NONE_RAW).then_some(self.0)
    }

    /// The index as a `usize`, if there is one.
    pub fn index(self) -> Option<usize> {
        self.get().map(|i| i as usize)
    }

    /// Whether there is an index.
    pub fn is_some(self) -> bool {
        self.0 != NONE_RAW
    }

    /// Whether there is no index.
    pub fn is_none(self) -> bool {
        self.0 == NONE_RAW
    }
}

impl From<Option<u32>> for OptIndex {
    fn from(i: Option<u32>) -> OptIndex {
        i.map_or(OptIndex::NONE, OptIndex::some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_index_round_trips_and_none_is_none() {
        for i in [0, 1, 7, u32::MAX - 1] {
            let o = OptIndex::some(i);
            assert_eq!(o.get(), Some(i));
            assert_eq!(o.index(), Some(i as usize));
            assert!(o.is_some() && !o.is_none());
            assert_eq!(OptIndex::from(Some(i)), o);
        }
        assert_eq!(OptIndex::NONE.get(), None);
        assert!(OptIndex::NONE.is_none());
        assert_eq!(OptIndex::from(None), OptIndex::NONE);
        assert_eq!(std::mem::size_of::<OptIndex>(), 4);
    }
}
