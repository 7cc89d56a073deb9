//! Rule-set input and output: importing Weka's printed lists, error messages, JSON, the C and
//! Rust exports, the content hash and classification by attribute name.

use crate::fixtures::{data_dir, load_arff};
use touchline_learner::{learn, AttrValue, PartOptions, RuleSet, ThresholdFormat};

fn import(golden: &str, arff: &str) -> RuleSet {
    let data = load_arff(arff);
    let text = std::fs::read_to_string(data_dir().join("golden").join(golden)).unwrap();
    RuleSet::parse_weka(&text, &data.relation, data.attributes(), data.class_index()).unwrap()
}

#[test]
fn check_every_golden_rule_list_imports_and_prints_back_identically() {
    for case in crate::fixtures::golden_cases() {
        let text = case.expected_rules();
        let data = case.dataset();
        let rs = RuleSet::parse_weka(&text, &data.relation, data.attributes(), data.class_index())
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        assert_eq!(rs.to_weka_text(), text, "{}", case.name);
    }
}

#[test]
fn check_import_of_weka_cli_output_skips_the_banner() {
    let rs = import("vote.weka-cli-full-output.txt", "vote.arff");
    assert_eq!(rs.rules.len(), 7);
    assert_eq!(rs.rules[0].covered, 253.41);
    assert_eq!(rs.rules[0].errors, 3.75);
    let rs = import("labor.B.rules.txt", "labor.arff");
    assert_eq!(rs.threshold_format, ThresholdFormat::JavaDouble);
}

fn check_import_error(text: &str, expected: &str) {
    let data = load_arff("weather.nominal.arff");
    let err =
        RuleSet::parse_weka(text, "weather", data.attributes(), data.class_index()).unwrap_err();
    assert_eq!(err.to_string(), expected);
}

#[test]
fn check_import_errors_name_the_line() {
    let head = "PART decision list\n------------------\n\n";
    check_import_error(
        "hello\n",
        "rule text line 1: expected a `PART decision list` header",
    );
    check_import_error(
        &format!("{head}outlook = cloudy: yes (4.0)\n\nNumber of Rules  : \t1\n"),
        "rule text line 4: attribute `outlook` expects one of {sunny,overcast,rainy}, got `cloudy`",
    );
    check_import_error(
        &format!("{head}outlook = sunny\n: yes (4.0)\n\nNumber of Rules  : \t1\n"),
        "rule text line 4: expected a test ending in ` AND` (only the last line has `: class (n/m)`), got `outlook = sunny`",
    );
    check_import_error(
        &format!("{head}: maybe (4.0)\n\nNumber of Rules  : \t1\n"),
        "rule text line 4: expected one of the class labels {yes,no} before `(`, got `: maybe`",
    );
    check_import_error(
        &format!("{head}: yes (4.0)\n\nNumber of Rules  : \t2\n"),
        "rule text line 6: the text declares 2 rules but contains 1",
    );
    check_import_error(
        &format!("{head}wind = TRUE: yes (4.0)\n\nNumber of Rules  : \t1\n"),
        "rule text line 4: expected `ATTRIBUTE <= t`, `> t`, `= label` or `!= label` with a known attribute, got `wind = TRUE`",
    );
}

#[test]
fn check_classify_by_name_uses_first_matching_rule() {
    let data = load_arff("weather.numeric.arff");
    let rs = learn(
        &data,
        &PartOptions {
            min_obj: 1,
            ..PartOptions::default()
        },
    );
    // weather.numeric.M1: `outlook = overcast: yes`, then `windy = TRUE AND outlook = rainy: no`,
    // then `outlook = sunny AND humidity > 75: no`, then `: yes`.
    let lookup = |outlook: &'static str, humidity: f64, windy: &'static str| {
        move |name: &str| match name {
            "outlook" => Some(AttrValue::Nominal(outlook.to_string())),
            "humidity" => Some(AttrValue::Numeric(humidity)),
            "windy" => Some(AttrValue::Nominal(windy.to_string())),
            _ => None,
        }
    };
    let labels = rs.class_labels().to_vec();
    let check = |outlook, humidity, windy, class: &str, rule: usize| {
        let (c, r) = rs.classify(lookup(outlook, humidity, windy)).unwrap();
        assert_eq!(
            (labels[c].as_str(), r),
            (class, rule),
            "{outlook} {humidity} {windy}"
        );
    };
    check("overcast", 90.0, "TRUE", "yes", 0);
    check("rainy", 70.0, "TRUE", "no", 1);
    check("sunny", 80.0, "FALSE", "no", 2);
    check("sunny", 75.0, "FALSE", "yes", 3);
    check("rainy", 70.0, "FALSE", "yes", 3);
}

#[test]
fn check_exports_and_hash() {
    let data = load_arff("weather.numeric.arff");
    let rs = learn(
        &data,
        &PartOptions {
            min_obj: 1,
            ..PartOptions::default()
        },
    );
    let c = rs.to_c("part_classify");
    assert!(c.contains("int part_classify(const double *attrs)\n{"));
    assert!(c.contains("    if ((attrs[0] == 1.0)) return 0;"), "{c}");
    assert!(
        c.contains("    else if ((attrs[3] == 0.0) && (attrs[0] == 2.0)) return 1;"),
        "{c}"
    );
    assert!(
        c.contains("    else if ((attrs[0] == 0.0) && (attrs[2] - 75.0 >= 1e-6)) return 1;"),
        "{c}"
    );
    assert!(c.trim_end().ends_with("return 0;\n}"), "{c}");
    let rust = rs.to_rust("classify");
    assert!(rust.contains("pub fn classify(attrs: &[f64]) -> Option<(usize, usize)> {"));
    assert!(rust.contains("pub const CLASSES: [&str; 2] = [\"yes\", \"no\"];"));
    let h = rs.content_hash();
    assert_eq!(h.0.len(), 64);
    assert_eq!(h, RuleSet::from_json(&rs.to_json()).unwrap().content_hash());
    let mut other = rs.clone();
    other.rules[0].class = 1;
    assert_ne!(other.content_hash(), h);
}

/// Header-ordered values as literals both C and Rust accept (`NAN` is defined for Rust below).
fn literal(v: f64) -> String {
    if v.is_nan() {
        "NAN".to_string()
    } else {
        format!("{v:?}")
    }
}

/// The first rule all of whose tests hold, a missing value failing every test on it: what the
/// C and Rust exports compute.
fn strict_first_match(rs: &RuleSet, values: &[f64]) -> Option<(usize, usize)> {
    rs.rules
        .iter()
        .position(|r| {
            r.conditions
                .iter()
                .all(|c| !values[c.attr].is_nan() && c.passes(values[c.attr]))
        })
        .map(|i| (rs.rules[i].class, i))
}

fn run(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Compiles the C export with the system C compiler and the Rust export with rustc, runs both
/// over every row of the training data and checks each answer against the library: on rows
/// without missing values the class and rule equal `classify_row` (Weka's classification); on
/// every row they equal the first rule whose tests all hold.
#[test]
fn check_c_and_rust_exports_compile_and_classify_like_the_library() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("learner-exports");
    std::fs::create_dir_all(&dir).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    // Numeric (Weka6 thresholds), nominal with missing values, `-B` (`!=` and Java-printed
    // thresholds), and the robosoccer shape.
    let cases = [
        ("iris", "iris.arff", PartOptions::default()),
        ("soybean", "soybean.arff", PartOptions::default()),
        (
            "labor_b",
            "labor.arff",
            PartOptions {
                binary_splits: true,
                ..PartOptions::default()
            },
        ),
        (
            "vote_b",
            "vote.arff",
            PartOptions {
                binary_splits: true,
                ..PartOptions::default()
            },
        ),
        ("robosoccer", "robosoccer_5370.arff", PartOptions::default()),
    ];
    for (name, arff, options) in cases {
        let data = load_arff(arff);
        let rs = learn(&data, &options);
        let rows: Vec<Vec<f64>> = (0..data.len()).map(|r| data.row(r)).collect();
        let table: Vec<String> = rows
            .iter()
            .map(|r| {
                let cells: Vec<String> = r.iter().map(|&v| literal(v)).collect();
                format!("{{{}}}", cells.join(", "))
            })
            .collect();
        let width = data.attributes().len();

        let c_src = format!(
            "#include <math.h>\n#include <stdio.h>\n{}\nstatic const double ROWS[{}][{width}] = {{\n{}\n}};\nint main(void)\n{{\n    for (int i = 0; i < {}; i++) printf(\"%d\\n\", part_classify(ROWS[i]));\n    return 0;\n}}\n",
            rs.to_c("part_classify"),
            rows.len(),
            table.join(",\n"),
            rows.len()
        );
        let c_path = dir.join(format!("{name}.c"));
        let c_bin = dir.join(format!("{name}_c"));
        std::fs::write(&c_path, c_src).unwrap();
        run(std::process::Command::new(&cc)
            .arg("-O1")
            .arg("-o")
            .arg(&c_bin)
            .arg(&c_path)
            .arg("-lm"));
        let c_out = run(&mut std::process::Command::new(&c_bin));

        let rust_table: Vec<String> = table
            .iter()
            .map(|r| format!("[{}]", &r[1..r.len() - 1]))
            .collect();
        let rs_src = format!(
            "#![allow(dead_code, clippy::all)]\nconst NAN: f64 = f64::NAN;\n{}\nstatic ROWS: [[f64; {width}]; {}] = [\n{}\n];\nfn main() {{\n    for row in ROWS.iter() {{\n        match classify(row) {{\n            Some((c, r)) => println!(\"{{c}} {{r}}\"),\n            None => println!(\"none\"),\n        }}\n    }}\n}}\n",
            rs.to_rust("classify"),
            rows.len(),
            rust_table.join(",\n")
        );
        let rs_path = dir.join(format!("{name}.rs"));
        let rs_bin = dir.join(format!("{name}_rs"));
        std::fs::write(&rs_path, rs_src).unwrap();
        run(std::process::Command::new(&rustc)
            .args(["--edition", "2021", "-O", "-o"])
            .arg(&rs_bin)
            .arg(&rs_path));
        let rs_out = run(&mut std::process::Command::new(&rs_bin));

        let c_lines: Vec<&str> = c_out.lines().collect();
        let rs_lines: Vec<&str> = rs_out.lines().collect();
        assert_eq!(c_lines.len(), rows.len(), "{name}: C output rows");
        assert_eq!(rs_lines.len(), rows.len(), "{name}: Rust output rows");
        let mut complete = 0;
        for (i, row) in rows.iter().enumerate() {
            let strict = strict_first_match(&rs, row);
            let c_expected = strict.map_or(-1, |(c, _)| c as i64).to_string();
            let rs_expected = strict.map_or("none".to_string(), |(c, r)| format!("{c} {r}"));
            assert_eq!(c_lines[i], c_expected, "{name} row {i}: C export");
            assert_eq!(rs_lines[i], rs_expected, "{name} row {i}: Rust export");
            let attrs_complete = row
                .iter()
                .enumerate()
                .all(|(a, v)| a == data.class_index() || !v.is_nan());
            if attrs_complete {
                complete += 1;
                assert_eq!(strict, rs.classify_row(&data, i), "{name} row {i}: library");
            }
        }
        assert!(complete > 0, "{name}: no complete rows");
    }
}
