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

/// Where each line of a text starts, found once so that every later position is a binary
/// search and a walk along one line, not a count from the start of the text (which made
/// locating every object of a large scene quadratic in its size).
pub(crate) struct LineIndex<'a> {
    text: &'a str,
    /// Byte offset of the first character of each line; `starts[0] == 0`.
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub(crate) fn new(text: &'a str) -> LineIndex<'a> {
        let newlines = text.bytes().enumerate().filter(|&(_, b)| b == b'\n');
        let starts = std::iter::once(0)
            .chain(newlines.map(|(i, _)| i + 1))
            .collect();
        LineIndex { text, starts }
    }

    /// 1-based line and column (in characters) of byte `offset`; an offset inside a
    /// character counts as that character, one past the end as the end.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset);
        let start = self.starts[line - 1];
        (line, self.text[start..offset].chars().count() + 1)
    }
}

/// 1-based line and column of byte `offset` in `text`, for a single error (see
/// [`LineIndex`] for many).
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    LineIndex::new(text).line_col(offset)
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
        assert_eq!(line_col(t, 8), (2, 2), "inside `é` is at `é`");
        assert_eq!(line_col("", 0), (1, 1));
    }

    #[test]
    fn the_index_agrees_with_counting_from_the_start() {
        let t = "x\n\né = [1,\n 2]\r\nlast";
        let index = LineIndex::new(t);
        for offset in 0..=t.len() + 2 {
            let mut o = offset.min(t.len());
            while !t.is_char_boundary(o) {
                o -= 1;
            }
            let before = &t[..o];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
            assert_eq!(index.line_col(offset), (line, col), "offset {offset}");
        }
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
