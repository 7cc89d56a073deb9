//! Golden tests: the printed rule list equals Weka's byte for byte for every golden case, and
//! 10-fold CV accuracy (seed 1) equals Weka's.

use crate::fixtures::{first_difference, golden_cases};
use touchline_learner::{cross_validate, learn, CvConfig};

#[test]
fn check_rule_lists_equal_weka_byte_for_byte() {
    let mut failures = Vec::new();
    let cases = golden_cases();
    for case in &cases {
        let got = learn(&case.dataset(), &case.part_options()).to_weka_text();
        let expected = case.expected_rules();
        if got != expected {
            failures.push(format!(
                "{}: {}",
                case.name,
                first_difference(&got, &expected)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} rule lists differ from Weka:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// CV runs on every case up to 5,370 instances; the 16,124/24,594-instance CV figures take
/// minutes in debug builds and are checked by `scripts/compare-weka.sh` and the benchmark.
#[test]
fn check_cv_accuracy_equals_weka() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for case in golden_cases() {
        if case.arff.starts_with("robosoccer_16124") || case.arff.starts_with("robosoccer_24594") {
            continue;
        }
        let Some(expected) = case.summary("cv_accuracy") else {
            continue;
        };
        let report =
            cross_validate(&case.dataset(), &case.part_options(), CvConfig::default()).unwrap();
        let got = format!("{:.4}", report.accuracy_pct());
        checked += 1;
        if got != expected {
            failures.push(format!("{}: cv_accuracy {got}, Weka {expected}", case.name));
        }
    }
    assert!(checked >= 20, "only {checked} CV cases checked");
    assert!(
        failures.is_empty(),
        "CV differs from Weka:\n{}",
        failures.join("\n")
    );
}
