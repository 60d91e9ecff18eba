//! The one error users see for bad input: the field, the value, and the legal range — or, for
//! a problem that is not a bad value (a key given twice, a syntax error), the field and what
//! is wrong, in words.

use std::fmt;

/// Bad input: reported as one line, exit status 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The name of the offending field, as the user wrote it (`--bits`, `c`, `scene.camera`…).
    pub field: String,
    /// The value that was given, as text.
    pub value: String,
    /// The legal range or set, in words.
    pub legal: String,
}

impl InputError {
    /// Builds an error for `field` holding `value`, legal in `legal`.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        legal: impl Into<String>,
    ) -> Self {
        InputError {
            field: field.into(),
            value: value.to_string(),
            legal: legal.into(),
        }
    }
}

impl InputError {
    /// An error that is not a bad value: `field: what` (`what` in plain words).
    pub fn described(field: impl Into<String>, what: impl Into<String>) -> Self {
        InputError {
            field: field.into(),
            value: String::new(),
            legal: what.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value.is_empty() {
            return write!(f, "{}: {}", self.field, self.legal);
        }
        write!(
            f,
            "invalid {}: {} (legal: {})",
            self.field, self.value, self.legal
        )
    }
}

impl std::error::Error for InputError {}
