//! Errors in scene files, with the file, the place in it, the field and the reason.

use std::fmt;

/// A bad scene: where it is bad and why.
///
/// Displays as `FILE:LINE:COLUMN: FIELD: REASON` (line and column when the parser or the
/// field's position gives them), for example
/// `my.toml:14:10: object[1].radius: must be positive and finite, got -1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// The scene file's name as given by the user (or `<builtin NAME>`).
    pub file: String,
    /// 1-based line and column of the offending text, when known.
    pub position: Option<(usize, usize)>,
    /// Dotted path of the offending field (`object[1].radius`), empty for syntax errors.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.reason)
        } else {
            write!(f, ": {}: {}", self.field, self.reason)
        }
    }
}

impl std::error::Error for SceneError {}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_one_based() {
        let t = "a = 1\nbé = 2\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 6), (2, 1));
        assert_eq!(line_col(t, 10), (2, 4));
        assert_eq!(line_col(t, 1000), (3, 1));
    }

    #[test]
    fn display_names_everything() {
        let e = SceneError {
            file: "s.toml".into(),
            position: Some((3, 7)),
            field: "object[0].radius".into(),
            reason: "must be positive".into(),
        };
        assert_eq!(
            e.to_string(),
            "s.toml:3:7: object[0].radius: must be positive"
        );
    }
}
