//! The scene text being loaded, and the helpers every table's loader
//! uses: errors that name the file, line and field; finite vectors and
//! points; fields that do not apply to an entry's type.

use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use toml::Spanned;

use crate::error::{Location, SceneError, SceneErrorCause};
use crate::format::Vec3;
use crate::source::FileSource;

/// Results of loading: a scene error names the file, line and field.
pub(crate) type Result<T> = std::result::Result<T, SceneError>;

/// Everything needed to report errors against the scene text.
pub(crate) struct Loader<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub source: &'a dyn FileSource,
}

impl Loader<'_> {
    /// An error at `span`, in `field`.
    pub(crate) fn error(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        cause: SceneErrorCause,
    ) -> SceneError {
        SceneError {
            file: self.file.to_path_buf(),
            location: Some(Location::of_offset(self.text, span.start)),
            field: Some(field.into()),
            cause: Box::new(cause),
        }
    }

    /// A value that is well-formed but not acceptable.
    pub(crate) fn invalid(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> SceneError {
        self.error(span, field, SceneErrorCause::Invalid(message.into()))
    }

    /// A TOML error: its span gives the line; the key on that line, if
    /// any, is the field (the message names unknown or missing keys).
    pub(crate) fn syntax_error(&self, e: &toml::de::Error) -> SceneError {
        let location = e.span().map(|s| Location::of_offset(self.text, s.start));
        let field = location.and_then(|l| key_on_line(self.text, l.line));
        SceneError {
            file: self.file.to_path_buf(),
            location,
            field,
            cause: Box::new(SceneErrorCause::Syntax(e.message().trim().to_string())),
        }
    }

    /// The vector, if finite.
    pub(crate) fn finite(&self, field: &str, v: &Spanned<Vec3>) -> Result<DVec3> {
        let d = DVec3::from_array(*v.get_ref());
        if d.is_finite() {
            Ok(d)
        } else {
            Err(self.invalid(v.span(), field, format!("{:?} is not finite", v.get_ref())))
        }
    }

    /// A list of points, if all finite.
    pub(crate) fn points(&self, field: &str, v: &Spanned<Vec<Vec3>>) -> Result<Vec<DVec3>> {
        let points: Vec<DVec3> = v.get_ref().iter().map(|p| DVec3::from_array(*p)).collect();
        match points.iter().position(|p| !p.is_finite()) {
            Some(i) => Err(self.invalid(
                v.span(),
                field,
                format!("vertex {i} {:?} is not finite", v.get_ref()[i]),
            )),
            None => Ok(points),
        }
    }

    /// Rejects fields that do not apply to the entry's type.
    pub(crate) fn check_fields(
        &self,
        field: &str,
        kind: &str,
        present: &[(&'static str, Range<usize>)],
        allowed: &[&str],
    ) -> Result<()> {
        match present.iter().find(|(name, _)| !allowed.contains(name)) {
            Some((name, span)) => Err(self.invalid(
                span.clone(),
                format!("{field}.{name}"),
                format!(
                    "field `{name}` does not apply to type {kind} (its fields: {})",
                    allowed.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }
}

fn key_on_line(text: &str, line: usize) -> Option<String> {
    let content = text.lines().nth(line.checked_sub(1)?)?;
    let (key, _) = content.split_once('=')?;
    let key = key.trim();
    let ok = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.\"".contains(c));
    ok.then(|| key.trim_matches('"').to_string())
}

/// The name and span of an optional field that is present.
pub(crate) fn span_of<T>(
    name: &'static str,
    v: &Option<Spanned<T>>,
) -> Option<(&'static str, Range<usize>)> {
    v.as_ref().map(|v| (name, v.span()))
}
