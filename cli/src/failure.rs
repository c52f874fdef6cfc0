//! Why a bake failed, and how that is printed: each message of an error's chain of sources once.

use std::error::Error;
use std::fmt;
use std::io;
use std::path::PathBuf;
use std::process::ExitCode;

/// A failed bake.
#[derive(Debug)]
pub enum Failure {
    /// A flag or a setting that cannot be used: the message names it.
    Usage(String),
    /// The crate's error (loading, tracing, baking, writing a texture), as the crate says it.
    Caustics(caustics::Error),
    /// A file that could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: io::Error,
    },
    /// A config file that is not a config.
    Config {
        /// The file.
        path: PathBuf,
        /// What serde found wrong, with its line and column.
        error: serde_json::Error,
    },
    /// A folder that could not be made for the output.
    Write {
        /// The folder.
        path: PathBuf,
        /// Why.
        error: io::Error,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Usage(message) => f.write_str(message),
            Self::Caustics(error) => error.fmt(f),
            Self::Read { path, .. } => write!(f, "cannot read {}", path.display()),
            Self::Config { path, .. } => write!(f, "config file {}", path.display()),
            Self::Write { path, .. } => write!(f, "cannot write to {}", path.display()),
        }
    }
}

impl Error for Failure {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        match self {
            Self::Usage(_) => None,
            // The crate's error stands for itself: its own sources follow.
            Self::Caustics(error) => error.source(),
            Self::Read { error, .. } | Self::Write { error, .. } => Some(error),
            Self::Config { error, .. } => Some(error),
        }
    }
}

impl From<caustics::Error> for Failure {
    fn from(error: caustics::Error) -> Self {
        Self::Caustics(error)
    }
}

impl Failure {
    /// The exit code: 2 for a usage error (as for the flags' own), 1 for the rest.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Self::Usage(_) => ExitCode::from(2),
            _ => ExitCode::FAILURE,
        }
    }
}

/// `error` and its chain of sources, joined by `": "`, each message once: a source whose message
/// one already printed holds (an error that quotes its source, as `image file x.exr: ...` does)
/// is left out.
pub fn report(error: &dyn Error) -> String {
    let mut out = error.to_string();
    let mut printed = vec![out.clone()];
    let mut next = error.source();
    while let Some(source) = next {
        let message = source.to_string();
        if !printed.iter().any(|p| p.contains(&message)) {
            out.push_str(": ");
            out.push_str(&message);
            printed.push(message);
        }
        next = source.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use caustics::scene::{Material, Object};

    /// An error whose message quotes its source's, as the crate's `Error::Image` does.
    #[derive(Debug)]
    struct Quoting(io::Error);

    impl fmt::Display for Quoting {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "image file x.exr: {}", self.0)
        }
    }

    impl Error for Quoting {
        fn source(&self) -> Option<&(dyn Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_quoted_source_is_printed_once_and_a_new_one_is_added() {
        let quoting = Quoting(io::Error::other("disk full"));
        assert_eq!(report(&quoting), "image file x.exr: disk full");
        let read = Failure::Read {
            path: "a.json".into(),
            error: io::Error::other("no such file"),
        };
        assert_eq!(report(&read), "cannot read a.json: no such file");
    }

    #[test]
    fn an_error_in_a_named_object_says_its_name_and_message_once() {
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let error = Object::named("Cup", flat, [[0u32, 1, 2]], Material::receiver()).unwrap_err();
        let inner = error.without_object().to_string();
        let printed = report(&Failure::from(error));
        assert!(printed.starts_with("object \"Cup\": "), "{printed}");
        assert_eq!(printed.matches(&inner).count(), 1, "{printed}");
        assert_eq!(printed.matches("Cup").count(), 1, "{printed}");
    }
}
