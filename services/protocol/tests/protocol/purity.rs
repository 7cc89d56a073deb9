//! The crate stays a pure codec: its only dependency is `thiserror`, and nothing in `src/`
//! touches sockets, files, clocks, threads or the environment; every source file says what
//! it is for in a `//!` line.

use std::path::PathBuf;

fn src_files() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn only_dependency_is_thiserror() {
    let manifest =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
            .unwrap();
    let deps: Vec<&str> = manifest
        .split("\n[")
        .find(|s| s.starts_with("dependencies]"))
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(deps, ["thiserror.workspace = true"]);
}

#[test]
fn sources_do_no_io_and_say_what_they_are_for() {
    let files = src_files();
    assert!(files.len() >= 10);
    for (path, text) in files {
        assert!(text.starts_with("//! "), "{path} lacks a leading //! line");
        for banned in [
            "std::net",
            "std::fs",
            "std::time",
            "std::thread",
            "std::env",
            "std::process",
            "std::io",
        ] {
            assert!(!text.contains(banned), "{path} uses {banned}");
        }
    }
}
