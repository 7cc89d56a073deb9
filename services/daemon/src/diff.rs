//! A line diff of two rule-set texts (longest common subsequence), printed in unified style
//! with every line as context, for the API's diff of two versions.

use serde::Serialize;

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
}

impl LineDiff {
    /// `--- from` / `+++ to` then every line prefixed by ` `, `-` or `+`.
    pub fn unified(&self, from: &str, to: &str) -> String {
        let mut out = format!("--- {from}\n+++ {to}\n");
        for l in &self.lines {
            let (p, t) = match l {
                DiffLine::Same(t) => (' ', t),
                DiffLine::Removed(t) => ('-', t),
                DiffLine::Added(t) => ('+', t),
            };
            out.push(p);
            out.push_str(t);
            out.push('\n');
        }
        out
    }
}

/// Diffs `old` against `new` line by line.
pub fn line_diff(old: &str, new: &str) -> LineDiff {
    let a: Vec<&str> = old.lines().collect();
    let b: Vec<&str> = new.lines().collect();
    let (n, m) = (a.len(), b.len());
    // lcs[i][j]: length of the LCS of a[i..] and b[j..].
    let mut lcs = vec![vec![0u32; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if a[i] == b[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    let mut lines = Vec::with_capacity(n.max(m));
    let (mut added, mut removed) = (0, 0);
    while i < n || j < m {
        if i < n && j < m && a[i] == b[j] {
            lines.push(DiffLine::Same(a[i].to_string()));
            i += 1;
            j += 1;
        } else if j < m && (i == n || lcs[i][j + 1] >= lcs[i + 1][j]) {
            lines.push(DiffLine::Added(b[j].to_string()));
            added += 1;
            j += 1;
        } else {
            lines.push(DiffLine::Removed(a[i].to_string()));
            removed += 1;
            i += 1;
        }
    }
    LineDiff {
        lines,
        added,
        removed,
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
            "--- v1\n+++ v2\n a\n+x\n-b\n c\n+d\n"
        );
        assert_eq!((d.added, d.removed), (2, 1));
        assert_eq!(line_diff("same\n", "same\n").added, 0);
    }
}
