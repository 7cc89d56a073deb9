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
