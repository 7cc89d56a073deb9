//! Shared fixtures: the golden manifest, ARFF files and Weka's outputs under `tests/data/`.

use std::path::PathBuf;
use touchline_learner::{parse_arff, Dataset, PartFlags, PartOptions};

/// The data directory of this crate's tests.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// One golden Weka run from `golden/manifest.txt`.
#[derive(Debug, Clone)]
pub struct GoldenCase {
    pub name: String,
    pub arff: String,
    pub options: Vec<String>,
}

impl GoldenCase {
    pub fn flags(&self) -> PartFlags {
        let mut f = PartFlags::default();
        let mut it = self.options.iter();
        while let Some(o) = it.next() {
            match o.as_str() {
                "-C" => f.confidence = it.next().map(|v| v.parse().unwrap()),
                "-M" => f.min_obj = it.next().map(|v| v.parse().unwrap()),
                "-N" => f.folds = it.next().map(|v| v.parse().unwrap()),
                "-Q" => f.seed = it.next().map(|v| v.parse().unwrap()),
                "-R" => f.reduced_error = true,
                "-U" => f.unpruned = true,
                "-B" => f.binary_splits = true,
                other => panic!("unknown option {other} in manifest"),
            }
        }
        f
    }

    pub fn part_options(&self) -> PartOptions {
        PartOptions::from_flags(&self.flags()).unwrap()
    }

    pub fn dataset(&self) -> Dataset {
        load_arff(&self.arff)
    }

    pub fn expected_rules(&self) -> String {
        std::fs::read_to_string(
            data_dir()
                .join("golden")
                .join(format!("{}.rules.txt", self.name)),
        )
        .unwrap()
    }

    /// A `key=value` field of the summary file.
    pub fn summary(&self, key: &str) -> Option<String> {
        let text = std::fs::read_to_string(
            data_dir()
                .join("golden")
                .join(format!("{}.summary.txt", self.name)),
        )
        .ok()?;
        text.lines()
            .find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix('=')))
            .map(str::to_string)
    }
}

pub fn load_arff(name: &str) -> Dataset {
    let text = std::fs::read_to_string(data_dir().join("arff").join(name)).unwrap();
    parse_arff(&text).unwrap()
}

pub fn golden_cases() -> Vec<GoldenCase> {
    let text = std::fs::read_to_string(data_dir().join("golden/manifest.txt")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut parts = l.split_whitespace();
            GoldenCase {
                name: parts.next().unwrap().to_string(),
                arff: parts.next().unwrap().to_string(),
                options: parts.map(str::to_string).collect(),
            }
        })
        .collect()
}

/// First differing line of two texts, for readable failures.
pub fn first_difference(got: &str, expected: &str) -> String {
    for (i, (g, e)) in got.lines().zip(expected.lines()).enumerate() {
        if g != e {
            return format!("line {}: got `{g}`, expected `{e}`", i + 1);
        }
    }
    format!(
        "lengths differ: got {} lines, expected {}",
        got.lines().count(),
        expected.lines().count()
    )
}
