//! A line diff of two rule-set texts for the API's diff of two versions: `similar`'s Myers
//! diff, printed as a unified diff with hunks (three lines of context), removals before
//! additions as `diff -u` prints them.

use serde::Serialize;
use similar::{ChangeTag, TextDiff};

/// One line of a diff.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DiffLine {
    /// In both.
    Same(String),
    /// Only in the old text.
    Removed(String),
    /// Only in the new text.
    Added(String),
}

/// The diff of two texts.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LineDiff {
    /// Every line in order.
    pub lines: Vec<DiffLine>,
    /// Lines only in the new text.
    pub added: usize,
    /// Lines only in the old text.
    pub removed: usize,
    #[serde(skip)]
    old: String,
    #[serde(skip)]
    new: String,
}

impl LineDiff {
    /// `--- from` / `+++ to` then the hunks (`@@ -a,b +c,d @@`) with three lines of context.
    pub fn unified(&self, from: &str, to: &str) -> String {
        TextDiff::from_lines(&self.old, &self.new)
            .unified_diff()
            .context_radius(3)
            .header(from, to)
            .to_string()
    }
}

/// Diffs `old` against `new` line by line.
pub fn line_diff(old: &str, new: &str) -> LineDiff {
    let diff = TextDiff::from_lines(old, new);
    let (mut added, mut removed) = (0, 0);
    let lines = diff
        .iter_all_changes()
        .map(|c| {
            let text = c.value().trim_end_matches(['\n', '\r']).to_string();
            match c.tag() {
                ChangeTag::Equal => DiffLine::Same(text),
                ChangeTag::Delete => {
                    removed += 1;
                    DiffLine::Removed(text)
                }
                ChangeTag::Insert => {
                    added += 1;
                    DiffLine::Added(text)
                }
            }
        })
        .collect();
    LineDiff {
        lines,
        added,
        removed,
        old: old.to_string(),
        new: new.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_of_two_rule_lists() {
        let d = line_diff("a\nb\nc\n", "a\nx\nc\nd\n");
        assert_eq!(
            d.unified("v1", "v2"),
            "--- v1\n+++ v2\n@@ -1,3 +1,4 @@\n a\n-b\n+x\n c\n+d\n"
        );
        assert_eq!((d.added, d.removed), (2, 1));
        assert_eq!(
            d.lines[1..3],
            [DiffLine::Removed("b".into()), DiffLine::Added("x".into())]
        );
        assert_eq!(line_diff("same\n", "same\n").added, 0);
    }

    #[test]
    fn far_apart_changes_make_two_hunks() {
        let old: String = (1..=20).map(|i| format!("r{i}\n")).collect();
        let new = old.replace("r2\n", "r2b\n").replace("r18\n", "r18b\n");
        let u = line_diff(&old, &new).unified("a", "b");
        assert_eq!(u.matches("@@ ").count(), 2, "{u}");
        assert!(u.contains("@@ -1,5 +1,5 @@"), "{u}");
        assert!(
            !u.contains(" r10\n"),
            "lines far from a change are left out: {u}"
        );
    }
}
