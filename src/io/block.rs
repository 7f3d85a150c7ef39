//! Mk block kinds, shared by Case.xml (`<particles>`) and Part_Head.ibi4 (`MkBlocks`).

use std::fmt;

/// Particle type of an mk block. The declaration order is the required block order
/// (formats.md §2.1), so `Ord` can be used to check it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BlockKind {
    Fixed,
    Moving,
    Floating,
    Fluid,
}

impl BlockKind {
    /// Spelling used in Part_Head.ibi4 (`Type` value).
    pub fn head_name(self) -> &'static str {
        match self {
            BlockKind::Fixed => "Fixed",
            BlockKind::Moving => "Moving",
            BlockKind::Floating => "Floating",
            BlockKind::Fluid => "Fluid",
        }
    }

    /// Element name used in Case.xml.
    pub fn xml_name(self) -> &'static str {
        match self {
            BlockKind::Fixed => "fixed",
            BlockKind::Moving => "moving",
            BlockKind::Floating => "floating",
            BlockKind::Fluid => "fluid",
        }
    }

    pub fn from_head_name(s: &str) -> Option<BlockKind> {
        [
            BlockKind::Fixed,
            BlockKind::Moving,
            BlockKind::Floating,
            BlockKind::Fluid,
        ]
        .into_iter()
        .find(|k| k.head_name() == s)
    }

    pub fn from_xml_name(s: &str) -> Option<BlockKind> {
        [
            BlockKind::Fixed,
            BlockKind::Moving,
            BlockKind::Floating,
            BlockKind::Fluid,
        ]
        .into_iter()
        .find(|k| k.xml_name() == s)
    }

    pub fn is_bound(self) -> bool {
        self != BlockKind::Fluid
    }
}

impl fmt::Display for BlockKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.head_name())
    }
}
