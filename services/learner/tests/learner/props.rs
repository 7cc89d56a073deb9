//! Property tests: first-match coverage, the default rule is last, import(print(rules)) ==
//! rules, and the parsers never panic.

use proptest::prelude::*;
use touchline_learner::{
    learn, parse_arff, Attribute, Condition, Dataset, PartOptions, Rule, RuleSet, Test,
    ThresholdFormat,
};

/// A random data set: two numeric attributes on a 0.5 grid, one nominal, a 3-class label
/// that depends on them with noise, some missing values.
fn dataset_strategy() -> impl Strategy<Value = Dataset> {
    let row = (0u8..20, 0u8..20, 0u8..3, 0u8..10, 0u8..3);
    proptest::collection::vec(row, 5..80).prop_map(|rows| {
        let attrs = vec![
            Attribute::numeric("x"),
            Attribute::numeric("y"),
            Attribute::nominal("colour", &["red", "green", "blue"]),
            Attribute::nominal("class", &["a", "b", "c"]),
        ];
        let mut d = Dataset::new("random", attrs).unwrap();
        for (x, y, c, noise, missing) in rows {
            let xv = f64::from(x) * 0.5;
            let yv = f64::from(y) * 0.5;
            let mut class = if xv > 5.0 {
                0.0
            } else if c == 1 {
                1.0
            } else {
                2.0
            };
            if noise == 0 {
                class = f64::from(y % 3);
            }
            let xv = if missing == 0 && noise < 3 {
                f64::NAN
            } else {
                xv
            };
            d.push(&[xv, yv, f64::from(c), class], 1.0).unwrap();
        }
        d
    })
}

fn complete(d: &Dataset) -> Dataset {
    let rows: Vec<usize> = (0..d.len()).filter(|&r| !d.value(r, 0).is_nan()).collect();
    d.subset(&rows)
}

fn first_match(rs: &RuleSet, values: &[f64]) -> Option<usize> {
    rs.rules
        .iter()
        .position(|r| r.conditions.iter().all(|c| c.passes(values[c.attr])))
}

fn rule_set_strategy() -> impl Strategy<Value = RuleSet> {
    let cond = (0usize..3, 0u8..4, -2000i32..2000, 0usize..3);
    let rule = (
        proptest::collection::vec(cond, 1..4),
        0usize..3,
        1u32..5000,
        0u32..100,
    );
    let default = (0usize..3, 1u32..5000, 0u32..100);
    (
        proptest::collection::vec(rule, 0..8),
        default,
        any::<bool>(),
    )
        .prop_map(|(rules, default, java)| {
            let attributes = vec![
                Attribute::numeric("Distance Ball"),
                Attribute::numeric("Distance"),
                Attribute::nominal("mode", &["play on", "kick: off", "x"]),
                Attribute::nominal("class", &["dash60", "turn 10", "kick: 99"]),
            ];
            let make_cond = |(attr, op, t, k): (usize, u8, i32, usize)| {
                let attr = attr.min(2);
                let test = if attr == 2 {
                    if op % 2 == 0 {
                        Test::Eq(k)
                    } else {
                        Test::Ne(k)
                    }
                } else if op % 2 == 0 {
                    Test::Le(f64::from(t) / 100.0)
                } else {
                    Test::Gt(f64::from(t) / 100.0)
                };
                Condition {
                    attr,
                    name: attributes[attr].name.clone(),
                    test,
                    missing_fraction: None,
                }
            };
            let mut out: Vec<Rule> = rules
                .into_iter()
                .map(|(conds, class, n, m)| Rule {
                    conditions: conds.into_iter().map(make_cond).collect(),
                    class,
                    covered: f64::from(n) / 100.0,
                    errors: f64::from(m.min(n)) / 100.0,
                    distribution: None,
                })
                .collect();
            out.push(Rule {
                conditions: vec![],
                class: default.0,
                covered: f64::from(default.1) / 100.0,
                errors: f64::from(default.2.min(default.1)) / 100.0,
                distribution: None,
            });
            RuleSet {
                relation: "r".into(),
                attributes,
                class_index: 3,
                rules: out,
                threshold_format: if java {
                    ThresholdFormat::JavaDouble
                } else {
                    ThresholdFormat::Weka6
                },
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn prop_default_rule_is_last_and_only_last(d in dataset_strategy()) {
        let rs = learn(&d, &PartOptions::default());
        let last = rs.rules.last().unwrap();
        prop_assert!(last.is_default());
        prop_assert!(rs.rules[..rs.rules.len() - 1].iter().all(|r| !r.is_default()));
    }

    #[test]
    fn prop_complete_instances_fire_exactly_the_first_matching_rule(d in dataset_strategy()) {
        let d = complete(&d);
        prop_assume!(!d.is_empty());
        let rs = learn(&d, &PartOptions::default());
        for r in 0..d.len() {
            let values = d.row(r);
            let first = first_match(&rs, &values).unwrap();
            let (class, fired) = rs.classify_values(&values).unwrap();
            prop_assert_eq!(fired, first);
            // The distribution is the first matching rule's alone.
            let (dist, _) = rs.distribution(&values);
            let expected = rs.rules[first].class_probs(rs.num_classes());
            prop_assert_eq!(&dist, &expected);
            prop_assert!(class < rs.num_classes());
        }
    }

    #[test]
    fn prop_import_of_printed_rules_is_identity(rs in rule_set_strategy()) {
        let text = rs.to_weka_text();
        let back = RuleSet::parse_weka(&text, &rs.relation, &rs.attributes, rs.class_index).unwrap();
        prop_assert_eq!(&back.rules, &rs.rules);
        prop_assert_eq!(back.to_weka_text(), text);
    }

    #[test]
    fn prop_learned_rules_survive_import(d in dataset_strategy()) {
        let rs = learn(&d, &PartOptions::default());
        let text = rs.to_weka_text();
        let back = RuleSet::parse_weka(&text, &rs.relation, &rs.attributes, rs.class_index).unwrap();
        prop_assert_eq!(back.to_weka_text(), text);
        prop_assert_eq!(back.rules.len(), rs.rules.len());
    }

    #[test]
    fn prop_json_round_trip(rs in rule_set_strategy()) {
        let back = RuleSet::from_json(&rs.to_json()).unwrap();
        prop_assert_eq!(back.content_hash(), rs.content_hash());
        prop_assert_eq!(back, rs);
    }

    #[test]
    fn prop_parsers_never_panic(text in "(@relation r\n@attribute [a-c]{1,3} (numeric|\\{p,q\\})\n){0,3}(@data\n)?([0-9?,.pq {}'-]{0,12}\n){0,4}") {
        let _ = parse_arff(&text);
        let attrs = vec![Attribute::numeric("a"), Attribute::nominal("class", &["p", "q"])];
        let _ = RuleSet::parse_weka(&text, "r", &attrs, 1);
    }
}

/// One edit a damaged or hand-edited file shows: cut short, a byte changed, a line dropped,
/// doubled or swapped for garbage.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Byte(usize, u8),
    DropLine(usize),
    DoubleLine(usize),
    ReplaceLine(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Byte(i, b)),
        any::<usize>().prop_map(Mutation::DropLine),
        any::<usize>().prop_map(Mutation::DoubleLine),
        (
            any::<usize>(),
            "(\\PC{0,20}|[A-Za-z_]{1,12} (<=|>|=|<) -?[0-9.e]{0,8}( AND)?|: [a-z0-9]{0,8} \\([0-9./]{0,9}\\)|@attribute \\PC{0,10}|[0-9?,. {}'%-]{0,20})"
        )
            .prop_map(|(i, s)| Mutation::ReplaceLine(i, s)),
    ]
}

/// `text` with the mutations applied, as bytes read back lossily (a reader gets a `&str`).
fn mutate(text: &str, edits: &[Mutation]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for m in edits {
        match m {
            Mutation::Truncate(i) => bytes.truncate(i % (bytes.len() + 1)),
            Mutation::Byte(i, b) if !bytes.is_empty() => {
                let n = bytes.len();
                bytes[i % n] = *b;
            }
            Mutation::Byte(..) => {}
            Mutation::DropLine(i) | Mutation::DoubleLine(i) | Mutation::ReplaceLine(i, _) => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
                if lines.is_empty() {
                    continue;
                }
                let k = i % lines.len();
                match m {
                    Mutation::DropLine(_) => {
                        lines.remove(k);
                    }
                    Mutation::DoubleLine(_) => {
                        let l = lines[k].clone();
                        lines.insert(k, l);
                    }
                    Mutation::ReplaceLine(_, s) => lines[k] = s.clone(),
                    _ => {}
                }
                bytes = lines.join("\n").into_bytes();
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn fixture(path: &str) -> String {
    std::fs::read_to_string(crate::fixtures::data_dir().join(path)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Real Weka outputs and data sets, damaged: every reader answers with the rule set or
    /// data set, or with an error naming the line (text formats) and saying what is wrong;
    /// a rule set it accepts is a valid one (it prints and reads back identically).
    #[test]
    fn prop_damaged_weka_files_are_read_or_refused_by_line(
        edits in proptest::collection::vec(mutation(), 1..4),
        which in 0usize..3,
    ) {
        let (golden, arff) = [
            ("golden/labor.default.rules.txt", "arff/labor.arff"),
            ("golden/iris.B.rules.txt", "arff/iris.arff"),
            ("golden/contact-lenses.U.rules.txt", "arff/contact-lenses.arff"),
        ][which];
        let header = parse_arff(&fixture(arff)).unwrap();
        let text = mutate(&fixture(golden), &edits);
        match RuleSet::parse_weka(&text, &header.relation, header.attributes(), header.class_index()) {
            Ok(rs) => {
                let printed = rs.to_weka_text();
                let back = RuleSet::parse_weka(&printed, &header.relation, header.attributes(), header.class_index()).unwrap();
                prop_assert_eq!(back, rs);
            }
            Err(e) => {
                let total = text.lines().count().max(1);
                prop_assert!(e.line >= 1 && e.line <= total + 1, "line {} of {}: {}", e.line, total, e);
                prop_assert!(!e.message.is_empty());
            }
        }
        let arff_text = mutate(&fixture(arff), &edits);
        if let Err(e) = parse_arff(&arff_text) {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("arff line "), "{}", msg);
        }
    }

    /// A rule set's JSON, damaged: read back as a valid rule set or refused, never a panic.
    #[test]
    fn prop_damaged_rule_set_json_is_read_or_refused(
        rs in rule_set_strategy(),
        edits in proptest::collection::vec(mutation(), 1..4),
    ) {
        let text = mutate(&rs.to_json(), &edits);
        if let Ok(back) = RuleSet::from_json(&text) {
            prop_assert_eq!(RuleSet::from_json(&back.to_json()).unwrap(), back);
        }
    }
}
