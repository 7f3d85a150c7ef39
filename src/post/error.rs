//! The error of the post-processing tools: PartVTK's exception text plus the file it names,
//! printed the way the real tools print `*** Exception` blocks, so users (and the fixture
//! tests) see the same message.

use std::fmt;

/// A failure that stops the tool with exit code 1.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PostError {
    /// The `Text:` line of DualSPHysics's exception, e.g. `First file PART is not found.`.
    pub text: String,
    /// The `File:` line, when the error concerns a file.
    pub file: Option<String>,
}

impl PostError {
    /// An error without file.
    pub fn new(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            file: None,
        }
    }

    /// An error about `file`.
    pub fn file(text: impl Into<String>, file: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            file: Some(file.into()),
        }
    }

    /// The block printed on the console: `*** Exception`, `Text: …`, `File: …`.
    pub fn report(&self) -> String {
        let mut s = format!("\n*** Exception\nText: {}\n", self.text);
        if let Some(f) = &self.file {
            s.push_str(&format!("File: {f}\n"));
        }
        s
    }
}

impl fmt::Display for PostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(file) => write!(f, "{} (file: {file})", self.text),
            None => f.write_str(&self.text),
        }
    }
}

impl std::error::Error for PostError {}

/// Result of the post-processing tools.
pub type PostResult<T> = Result<T, PostError>;
