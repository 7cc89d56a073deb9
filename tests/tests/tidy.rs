//! Tidy rules over the whole repository, checked on every CI run.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use touchline_e2e::repo_root;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().to_string();
        if path.is_dir() {
            if name.starts_with("target") || name.starts_with('.') || name == "node_modules" {
                continue;
            }
            rust_files(&path, out);
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_rust_file_starts_with_a_module_doc_line() {
    let root = repo_root();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    assert!(files.len() > 5, "found only {} rust files", files.len());
    let missing: Vec<String> = files
        .iter()
        .filter(|path| {
            let text = std::fs::read_to_string(path).unwrap_or_default();
            !text.trim_start().starts_with("//!")
        })
        .map(|p| p.strip_prefix(&root).unwrap_or(p).display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "files without a `//!` first line: {missing:?}"
    );
}

/// Crates that must do no I/O and so must not pull in an async runtime, a database, a web
/// framework or the viewer.
const PURE_CRATES: &[&str] = &[
    "touchline-schema",
    "touchline-sim",
    "touchline-protocol",
    "touchline-learner",
    "touchline-agent",
    "touchline-flaws",
];
const FORBIDDEN: &[&str] = &["tokio", "sqlx", "axum", "rerun", "hyper", "mcap"];

#[test]
fn pure_crates_depend_on_no_runtime_database_web_or_viewer() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let output = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--manifest-path"])
        .arg(repo_root().join("Cargo.toml"))
        .output()
        .expect("running cargo metadata");
    assert!(
        output.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&output.stdout).expect("metadata json");

    let mut names = BTreeMap::new();
    for pkg in meta["packages"].as_array().expect("packages") {
        names.insert(
            pkg["id"].as_str().expect("id").to_string(),
            pkg["name"].as_str().expect("name").to_string(),
        );
    }
    // Normal (non-dev, non-build) dependency edges of the resolved graph.
    let mut edges: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for node in meta["resolve"]["nodes"].as_array().expect("nodes") {
        let id = node["id"].as_str().expect("node id").to_string();
        let mut deps = Vec::new();
        for dep in node["deps"].as_array().expect("deps") {
            let normal = dep["dep_kinds"]
                .as_array()
                .map(|kinds| kinds.iter().any(|k| k["kind"].is_null()))
                .unwrap_or(true);
            if normal {
                deps.push(dep["pkg"].as_str().expect("pkg").to_string());
            }
        }
        edges.insert(id, deps);
    }

    for pure in PURE_CRATES {
        let Some(start) = names
            .iter()
            .find(|(_, n)| n == pure)
            .map(|(id, _)| id.clone())
        else {
            panic!("pure crate {pure} not found in the workspace");
        };
        let mut seen = BTreeSet::new();
        let mut stack = vec![start];
        while let Some(id) = stack.pop() {
            if !seen.insert(id.clone()) {
                continue;
            }
            stack.extend(edges.get(&id).cloned().unwrap_or_default());
        }
        let bad: Vec<&String> = seen
            .iter()
            .filter_map(|id| names.get(id))
            .filter(|n| {
                FORBIDDEN
                    .iter()
                    .any(|f| n == f || n.starts_with(&format!("{f}-")))
            })
            .collect();
        assert!(bad.is_empty(), "{pure} depends on {bad:?}");
    }
}
