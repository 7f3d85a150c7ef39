//! Error type: every failure names the file, the row, the element and what was expected, so a user
//! can fix a `_Def.xml` without guessing (GenCase prints `File: <xml>(row:N)` the same way).

use std::fmt;
use std::path::PathBuf;

/// A generation error with its location in the definition file.
#[derive(Debug, Clone, PartialEq)]
pub struct GenCaseError {
    /// Definition (or referenced) file.
    pub file: PathBuf,
    /// 1-based row of the element; 0 when not tied to an element.
    pub line: usize,
    /// Element name (without brackets); empty when not tied to an element.
    pub element: String,
    /// What went wrong / what was expected.
    pub message: String,
}

impl fmt::Display for GenCaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.element.is_empty() {
            write!(
                f,
                "{}(row:{}): {}",
                self.file.display(),
                self.line,
                self.message
            )
        } else {
            write!(
                f,
                "{}(row:{}) <{}>: {}",
                self.file.display(),
                self.line,
                self.element,
                self.message
            )
        }
    }
}

impl std::error::Error for GenCaseError {}

/// Result alias used across the crate.
pub type Result<T> = std::result::Result<T, GenCaseError>;
