//! One error type for every reader and writer in `io`.
//!
//! Every message is a single line that names the file and the place (byte offset for binary
//! files, line for XML) and says what was expected, because the typical user of these messages
//! is someone holding a file DualSPHysics or GenCase wrote and wondering why we refuse it.

use std::path::Path;

/// Errors of the `io` module. `file` is the file name as given by the caller (or a short
/// description such as `"(in memory)"` for buffers).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused to read, write or rename a file.
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// A binary (JBinaryData) file does not follow the container layout.
    #[error("{file}: byte {offset}: {msg}")]
    Format {
        file: String,
        offset: u64,
        msg: String,
    },
    /// An XML file is malformed or lacks something DualSPHysics requires.
    #[error("{file}: line {line}: <{element}>: {msg}")]
    Xml {
        file: String,
        line: u64,
        element: String,
        msg: String,
    },
    /// The container is fine but its content is not what the file kind requires
    /// (missing value, wrong type, inconsistent counts).
    #[error("{file}: {msg}")]
    Content { file: String, msg: String },
}

/// Result alias of the `io` module.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            file: path.display().to_string(),
            source,
        }
    }

    pub(crate) fn content(file: &str, msg: impl Into<String>) -> Self {
        Error::Content {
            file: file.to_string(),
            msg: msg.into(),
        }
    }
}
