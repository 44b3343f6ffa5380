//! Why settings sent by the page were rejected.

use thiserror::Error;

/// Settings the page sent that cannot be rendered; the message names the
/// field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// Not valid JSON, a missing or unknown field, or a wrong type.
    #[error("settings: {0}")]
    Json(String),
    /// A field out of its range.
    #[error("settings: {field}: {reason}")]
    Field {
        /// The JSON path of the field, e.g. `light.size`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The kernel rejected a value (exponent, method, polygon).
    #[error("settings: {field}: {source}")]
    Kernel {
        /// The JSON path of the field.
        field: &'static str,
        /// The kernel's reason.
        source: arealight::Error,
    },
}

impl SettingsError {
    /// A [`SettingsError::Field`].
    pub fn field(field: &'static str, reason: impl Into<String>) -> Self {
        Self::Field {
            field,
            reason: reason.into(),
        }
    }
}
