//! Rule sets: PART decision lists with Weka-identical text output, an importer for rule lists
//! printed by Weka, JSON, export as C and Rust source, a content hash, and classification.

use crate::dataset::{AttrValue, Attribute, AttributeKind, Dataset};
use crate::fuzzy::{eq, gr, sm_or_eq};
use crate::javafmt::{java_double_to_string, round2, weka_double_to_string};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt::{self, Write as _};

/// How numeric thresholds are printed: C4.5 splits use `Utils.doubleToString(t, 6)`, binary
/// splits (`-B`) Java's `Double.toString`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdFormat {
    /// `6`, `45.85`, `0.333333`.
    #[default]
    Weka6,
    /// `6.0`, `45.85`, `1.0E-4`.
    JavaDouble,
}

/// The test of one condition. Nominal values are label indices of the attribute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "op", content = "value")]
pub enum Test {
    /// `x <= t` (Weka's fuzzy `x - t < 1e-6`).
    Le(f64),
    /// `x > t` (the complement of `Le`).
    Gt(f64),
    /// `x = label`.
    Eq(usize),
    /// `x != label` (binary splits only).
    Ne(usize),
}

/// One test of a rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Index of the attribute in the rule set's `attributes`.
    pub attr: usize,
    /// The attribute's name (redundant with `attr`, kept for readers of the JSON).
    pub name: String,
    /// The test.
    pub test: Test,
    /// Fraction of a missing-value instance that follows this branch (the split's branch
    /// proportion); None for imported rules, where a missing value fails the test.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missing_fraction: Option<f64>,
}

/// One rule of a decision list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// Tests in root-to-leaf order, all of which must hold; empty for the default rule.
    pub conditions: Vec<Condition>,
    /// The class label index the rule predicts.
    pub class: usize,
    /// Weight of the training instances reaching the rule when it was made (`n` in `(n/m)`).
    pub covered: f64,
    /// Of those, the weight not of the predicted class (`m`).
    pub errors: f64,
    /// Class weights at the rule's leaf, used for Weka's class probabilities; None when
    /// imported from text (the rule then predicts its class with probability 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distribution: Option<Vec<f64>>,
}

/// A PART decision list with the header of the data it was learned on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleSet {
    /// The ARFF relation name.
    pub relation: String,
    /// The attributes, class included.
    pub attributes: Vec<Attribute>,
    /// Index of the class attribute.
    pub class_index: usize,
    /// Rules in order; the first covering rule decides.
    pub rules: Vec<Rule>,
    /// How thresholds are printed.
    #[serde(default)]
    pub threshold_format: ThresholdFormat,
}

/// The sha256 of a rule set's canonical JSON, in lowercase hex; identifies a rule set.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RuleSetHash(pub String);

impl fmt::Display for RuleSetHash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Errors importing a rule list printed by Weka.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("rule text line {line}: {message}")]
pub struct RuleTextError {
    /// 1-based line number in the text.
    pub line: usize,
    /// What was expected.
    pub message: String,
}

/// Errors loading or checking a rule set.
#[derive(Debug, thiserror::Error)]
pub enum RuleSetError {
    /// Not valid JSON for a rule set.
    #[error("rule set json: {0}")]
    Json(#[from] serde_json::Error),
    /// JSON that names things the header does not have.
    #[error("rule set: {0}")]
    Invalid(String),
}

impl Condition {
    /// Whether a known value passes the test (`value` is a label index for nominal tests).
    #[inline]
    pub fn passes(&self, value: f64) -> bool {
        match self.test {
            Test::Le(t) => sm_or_eq(value, t),
            Test::Gt(t) => !sm_or_eq(value, t),
            Test::Eq(k) => value == k as f64,
            Test::Ne(k) => value != k as f64,
        }
    }
}

impl Rule {
    /// Weka's `weight(instance)`: 1 if covered, 0 if not, a fraction when tested values are
    /// missing (NaN in `values`).
    pub fn coverage(&self, values: &[f64]) -> f64 {
        let mut w = 1.0;
        for c in self.conditions.iter().rev() {
            let v = values[c.attr];
            if v.is_nan() {
                w *= c.missing_fraction.unwrap_or(0.0);
            } else if !c.passes(v) {
                return 0.0;
            }
        }
        w
    }

    /// Class probabilities at the leaf (frequencies, no Laplace correction).
    pub fn class_probs(&self, num_classes: usize) -> Vec<f64> {
        match &self.distribution {
            Some(d) => {
                let total: f64 = d.iter().sum();
                if eq(total, 0.0) {
                    vec![0.0; num_classes]
                } else {
                    d.iter().map(|x| x / total).collect()
                }
            }
            None => {
                let mut v = vec![0.0; num_classes];
                if self.class < num_classes {
                    v[self.class] = 1.0;
                }
                v
            }
        }
    }

    /// Whether the rule has no conditions (a default rule).
    pub fn is_default(&self) -> bool {
        self.conditions.is_empty()
    }
}

impl RuleSet {
    /// The class attribute's labels.
    pub fn class_labels(&self) -> &[String] {
        self.attributes[self.class_index].values()
    }

    /// Number of class labels.
    pub fn num_classes(&self) -> usize {
        self.class_labels().len()
    }

    /// Weka's `distributionForInstance` (part.md §8) over attribute values in header order
    /// (NaN = missing); also returns the index of the first rule that covers the instance.
    pub fn distribution(&self, values: &[f64]) -> (Vec<f64>, Option<usize>) {
        let nc = self.num_classes();
        let mut sum = vec![0.0; nc];
        let mut rest = 1.0;
        let mut first = None;
        for (i, rule) in self.rules.iter().enumerate() {
            if !gr(rest, 0.0) {
                break;
            }
            let w = rule.coverage(values);
            if gr(w, 0.0) {
                first.get_or_insert(i);
                // getProbs multiplies the branch fractions root first.
                let mut w_outer = 1.0;
                for c in &rule.conditions {
                    if values[c.attr].is_nan() {
                        w_outer *= c.missing_fraction.unwrap_or(0.0);
                    }
                }
                for (s, p) in sum.iter_mut().zip(rule.class_probs(nc)) {
                    *s += rest * (w_outer * p);
                }
                rest *= 1.0 - w;
            }
        }
        (sum, first)
    }

    /// Classifies values in header order (NaN = missing): the most probable class (first
    /// among ties, as Weka's `Evaluation`) and the first covering rule's index; None when no
    /// rule covers the instance.
    pub fn classify_values(&self, values: &[f64]) -> Option<(usize, usize)> {
        let (dist, first) = self.distribution(values);
        let mut best = None;
        let mut best_p = 0.0;
        for (i, &p) in dist.iter().enumerate() {
            if p > best_p {
                best_p = p;
                best = Some(i);
            }
        }
        Some((best?, first?))
    }

    /// Classifies an instance whose attribute values are looked up by name: returns the class
    /// index (see [`RuleSet::class_labels`]) and the index of the rule that fired. A name the
    /// lookup does not know, a label the attribute does not declare, or a value of the wrong
    /// kind counts as missing. With complete values this is the first rule whose conditions
    /// all hold; with missing values it is Weka's fractional blend (part.md §8).
    pub fn classify(&self, lookup: impl Fn(&str) -> Option<AttrValue>) -> Option<(usize, usize)> {
        let mut values = vec![f64::NAN; self.attributes.len()];
        let mut seen = vec![false; self.attributes.len()];
        for rule in &self.rules {
            for c in &rule.conditions {
                if seen[c.attr] {
                    continue;
                }
                seen[c.attr] = true;
                let attr = &self.attributes[c.attr];
                values[c.attr] = match (lookup(&attr.name), &attr.kind) {
                    (Some(AttrValue::Numeric(x)), AttributeKind::Numeric) => x,
                    (Some(AttrValue::Nominal(label)), AttributeKind::Nominal { values }) => values
                        .iter()
                        .position(|v| *v == label)
                        .map_or(f64::NAN, |i| i as f64),
                    _ => f64::NAN,
                };
            }
        }
        self.classify_values(&values)
    }

    /// Classifies row `row` of a data set with the same header.
    pub fn classify_row(&self, data: &Dataset, row: usize) -> Option<(usize, usize)> {
        self.classify_values(&data.row(row))
    }

    fn format_threshold(&self, t: f64) -> String {
        match self.threshold_format {
            ThresholdFormat::Weka6 => weka_double_to_string(t, 6),
            ThresholdFormat::JavaDouble => java_double_to_string(t),
        }
    }

    fn condition_text(&self, c: &Condition) -> String {
        let attr = &self.attributes[c.attr];
        let label = |k: usize| attr.values().get(k).cloned().unwrap_or_default();
        match c.test {
            Test::Le(t) => format!("{} <= {}", attr.name, self.format_threshold(t)),
            Test::Gt(t) => format!("{} > {}", attr.name, self.format_threshold(t)),
            Test::Eq(k) => format!("{} = {}", attr.name, label(k)),
            Test::Ne(k) => format!("{} != {}", attr.name, label(k)),
        }
    }

    fn label_text(&self, rule: &Rule) -> String {
        let class = self
            .class_labels()
            .get(rule.class)
            .cloned()
            .unwrap_or_default();
        let mut s = format!("{class} ({}", java_double_to_string(round2(rule.covered)));
        if gr(rule.errors, 0.0) {
            s.push('/');
            s.push_str(&java_double_to_string(round2(rule.errors)));
        }
        s.push(')');
        s
    }

    /// One rule as Weka prints it (without the blank line that separates rules).
    pub fn rule_text(&self, rule: &Rule) -> String {
        let mut s = String::new();
        if rule.conditions.is_empty() {
            s.push_str(": ");
        } else {
            let n = rule.conditions.len();
            for (i, c) in rule.conditions.iter().enumerate() {
                s.push_str(&self.condition_text(c));
                s.push_str(if i + 1 < n { " AND\n" } else { ": " });
            }
        }
        s.push_str(&self.label_text(rule));
        s.push('\n');
        s
    }

    /// The model text exactly as Weka 3.6's `PART.toString()` prints it.
    pub fn to_weka_text(&self) -> String {
        let mut s = String::from("PART decision list\n------------------\n\n");
        for rule in &self.rules {
            s.push_str(&self.rule_text(rule));
            s.push('\n');
        }
        let _ = writeln!(s, "Number of Rules  : \t{}", self.rules.len());
        s
    }

    /// Imports a rule list printed by Weka's PART, given the header of its data set (for
    /// instance from the ARFF file): attribute names and labels may contain spaces, so tests
    /// are matched against the known names. Leading text before `PART decision list` (such
    /// as Weka's CLI banner) is skipped.
    pub fn parse_weka(
        text: &str,
        relation: &str,
        attributes: &[Attribute],
        class_index: usize,
    ) -> Result<RuleSet, RuleTextError> {
        let err = |line: usize, message: String| RuleTextError { line, message };
        let class_attr = attributes.get(class_index).ok_or_else(|| {
            err(
                1,
                format!("class index {class_index} is outside the header"),
            )
        })?;
        let lines: Vec<&str> = text.lines().collect();
        let start = lines
            .iter()
            .position(|l| l.trim_end() == "PART decision list")
            .ok_or_else(|| err(1, "expected a `PART decision list` header".to_string()))?;
        if lines.get(start + 1).map(|l| l.trim_end()) != Some("------------------") {
            return Err(err(
                start + 2,
                "expected `------------------` under the header".into(),
            ));
        }
        // Names longest first so that `a b` wins over `a`.
        let mut by_len: Vec<usize> = (0..attributes.len())
            .filter(|&i| i != class_index)
            .collect();
        by_len.sort_by_key(|&i| std::cmp::Reverse(attributes[i].name.len()));
        let mut class_by_len: Vec<usize> = (0..class_attr.num_values()).collect();
        class_by_len.sort_by_key(|&i| std::cmp::Reverse(class_attr.values()[i].len()));

        let mut rules = Vec::new();
        let mut block: Vec<(usize, &str)> = Vec::new();
        let mut any_numeric_text = false;
        let mut java_style = false;
        let mut i = start + 2;
        let mut declared: Option<(usize, usize)> = None;
        while i < lines.len() {
            let line = lines[i].trim_end_matches('\r');
            if let Some(rest) = line.strip_prefix("Number of Rules") {
                let n_text = rest.trim_start().trim_start_matches(':').trim();
                let n: usize = n_text.parse().map_err(|_| {
                    err(
                        i + 1,
                        format!("expected `Number of Rules  : \\tN`, got `{line}`"),
                    )
                })?;
                declared = Some((i + 1, n));
                break;
            }
            if line.trim().is_empty() {
                if !block.is_empty() {
                    rules.push(parse_block(
                        &block,
                        attributes,
                        &by_len,
                        class_attr,
                        &class_by_len,
                        &mut any_numeric_text,
                        &mut java_style,
                    )?);
                    block.clear();
                }
            } else {
                block.push((i + 1, line));
            }
            i += 1;
        }
        if !block.is_empty() {
            let (line_no, _) = block[block.len() - 1];
            return Err(err(
                line_no + 1,
                "expected a blank line after the rule".into(),
            ));
        }
        let Some((line_no, n)) = declared else {
            return Err(err(
                lines.len() + 1,
                "expected a `Number of Rules  : \\tN` line".into(),
            ));
        };
        if n != rules.len() {
            return Err(err(
                line_no,
                format!("the text declares {n} rules but contains {}", rules.len()),
            ));
        }
        Ok(RuleSet {
            relation: relation.to_string(),
            attributes: attributes.to_vec(),
            class_index,
            rules,
            threshold_format: if any_numeric_text && java_style {
                ThresholdFormat::JavaDouble
            } else {
                ThresholdFormat::Weka6
            },
        })
    }

    /// Pretty JSON of the rule set.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Loads a rule set from JSON and checks it against its own header.
    pub fn from_json(text: &str) -> Result<RuleSet, RuleSetError> {
        let rs: RuleSet = serde_json::from_str(text)?;
        rs.validate()?;
        Ok(rs)
    }

    /// Checks attribute indices, names, labels and classes against the header.
    pub fn validate(&self) -> Result<(), RuleSetError> {
        let nattr = self.attributes.len();
        if self.class_index >= nattr || self.attributes[self.class_index].is_numeric() {
            return Err(RuleSetError::Invalid(format!(
                "class index {} must name a nominal attribute",
                self.class_index
            )));
        }
        for (ri, rule) in self.rules.iter().enumerate() {
            if rule.class >= self.num_classes() {
                return Err(RuleSetError::Invalid(format!(
                    "rule {}: class {} is not a label",
                    ri + 1,
                    rule.class
                )));
            }
            for c in &rule.conditions {
                let Some(attr) = self.attributes.get(c.attr) else {
                    return Err(RuleSetError::Invalid(format!(
                        "rule {}: attribute {} is outside the header",
                        ri + 1,
                        c.attr
                    )));
                };
                if attr.name != c.name || c.attr == self.class_index {
                    return Err(RuleSetError::Invalid(format!(
                        "rule {}: attribute {} is `{}`, not `{}`",
                        ri + 1,
                        c.attr,
                        attr.name,
                        c.name
                    )));
                }
                let ok = match (&c.test, &attr.kind) {
                    (Test::Le(_) | Test::Gt(_), AttributeKind::Numeric) => true,
                    (Test::Eq(k) | Test::Ne(k), AttributeKind::Nominal { values }) => {
                        *k < values.len()
                    }
                    _ => false,
                };
                if !ok {
                    return Err(RuleSetError::Invalid(format!(
                        "rule {}: test {:?} does not fit attribute `{}`",
                        ri + 1,
                        c.test,
                        attr.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// The content hash: sha256 of the compact canonical JSON (struct field order).
    pub fn content_hash(&self) -> RuleSetHash {
        let canonical = serde_json::to_vec(self).unwrap_or_default();
        let digest = Sha256::digest(&canonical);
        let mut hex = String::with_capacity(64);
        for b in digest {
            let _ = write!(hex, "{b:02x}");
        }
        RuleSetHash(hex)
    }

    fn code_condition(
        &self,
        c: &Condition,
        arr: &str,
        nan_check: &dyn Fn(&str) -> String,
    ) -> String {
        let x = format!("{arr}[{}]", c.attr);
        match c.test {
            // Weka's fuzzy `<=`: x - t < 1e-6; NaN (missing) fails both `<=` and `>`.
            Test::Le(t) => format!("{x} - {t:?} < 1e-6"),
            Test::Gt(t) => format!("{x} - {t:?} >= 1e-6"),
            Test::Eq(k) => format!("{x} == {:?}", k as f64),
            Test::Ne(k) => format!("{} && {x} != {:?}", nan_check(&x), k as f64),
        }
    }

    fn rule_comment(&self, i: usize, rule: &Rule) -> String {
        let text = self.rule_text(rule).replace('\n', " ").replace("*/", "* /");
        format!("rule {}: {}", i + 1, text.trim_end())
    }

    /// Exports the list as a C function `int NAME(const double *attrs)` (if/else, as the paper
    /// did): `attrs` holds the attributes in header order, nominal values as label indices,
    /// NaN for missing (which fails every test on it); returns the class index, or -1 when no
    /// rule fires.
    pub fn to_c(&self, fn_name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "/* PART decision list for relation `{}`, exported by touchline-learner.",
            self.relation.replace("*/", "* /")
        );
        let _ = writeln!(s, " * rule set sha256 {} */", self.content_hash());
        let _ = writeln!(
            s,
            "/* attrs[i] is attribute i (nominal: label index, missing: NAN):"
        );
        for (i, a) in self.attributes.iter().enumerate() {
            if i != self.class_index {
                let _ = writeln!(s, " *   attrs[{i}] = {}", a.name.replace("*/", "* /"));
            }
        }
        let _ = writeln!(s, " * return value: class index, -1 when no rule fires:");
        for (i, l) in self.class_labels().iter().enumerate() {
            let _ = writeln!(s, " *   {i} = {}", l.replace("*/", "* /"));
        }
        let _ = writeln!(s, " */");
        let _ = writeln!(s, "int {fn_name}(const double *attrs)\n{{");
        let nan = |x: &str| format!("{x} == {x}");
        for (i, rule) in self.rules.iter().enumerate() {
            let _ = writeln!(s, "    /* {} */", self.rule_comment(i, rule));
            if rule.conditions.is_empty() {
                let _ = writeln!(s, "    return {};", rule.class);
            } else {
                let conds: Vec<String> = rule
                    .conditions
                    .iter()
                    .map(|c| format!("({})", self.code_condition(c, "attrs", &nan)))
                    .collect();
                let kw = if i == 0 { "if" } else { "else if" };
                let _ = writeln!(
                    s,
                    "    {kw} ({}) return {};",
                    conds.join(" && "),
                    rule.class
                );
            }
        }
        if !self.rules.last().is_some_and(Rule::is_default) {
            let _ = writeln!(s, "    return -1;");
        }
        let _ = writeln!(s, "}}");
        s
    }

    /// Exports the list as Rust source: `CLASSES` and `fn NAME(attrs: &[f64]) ->
    /// Option<(usize, usize)>` returning (class index, rule index); same value conventions as
    /// [`RuleSet::to_c`].
    pub fn to_rust(&self, fn_name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "// PART decision list for relation `{}`, exported by touchline-learner.",
            self.relation
        );
        let _ = writeln!(s, "// rule set sha256 {}", self.content_hash());
        let labels: Vec<String> = self
            .class_labels()
            .iter()
            .map(|l| format!("{l:?}"))
            .collect();
        let _ = writeln!(
            s,
            "/// Class labels, indexed by the class `{fn_name}` returns."
        );
        let _ = writeln!(
            s,
            "pub const CLASSES: [&str; {}] = [{}];",
            labels.len(),
            labels.join(", ")
        );
        let names: Vec<String> = self
            .attributes
            .iter()
            .map(|a| format!("{:?}", a.name))
            .collect();
        let _ = writeln!(
            s,
            "/// Attribute names in the order `attrs` holds them (the class slot is unused)."
        );
        let _ = writeln!(
            s,
            "pub const ATTRIBUTES: [&str; {}] = [{}];",
            names.len(),
            names.join(", ")
        );
        let _ = writeln!(
            s,
            "/// Applies the decision list; nominal values are label indices, NaN is missing."
        );
        let _ = writeln!(
            s,
            "/// Returns (class index, index of the rule that fired)."
        );
        let _ = writeln!(
            s,
            "pub fn {fn_name}(attrs: &[f64]) -> Option<(usize, usize)> {{"
        );
        let nan = |x: &str| format!("!{x}.is_nan()");
        for (i, rule) in self.rules.iter().enumerate() {
            let _ = writeln!(s, "    // {}", self.rule_comment(i, rule));
            if rule.conditions.is_empty() {
                let _ = writeln!(s, "    return Some(({}, {i}));", rule.class);
            } else {
                let conds: Vec<String> = rule
                    .conditions
                    .iter()
                    .map(|c| format!("({})", self.code_condition(c, "attrs", &nan)))
                    .collect();
                let _ = writeln!(
                    s,
                    "    if {} {{\n        return Some(({}, {i}));\n    }}",
                    conds.join(" && "),
                    rule.class
                );
            }
        }
        if !self.rules.last().is_some_and(Rule::is_default) {
            let _ = writeln!(s, "    None");
        }
        let _ = writeln!(s, "}}");
        s
    }
}

/// The error weight an imported `(n/0.0)` label gets: positive, and rounds to `0.0`.
pub const IMPORTED_TINY_ERRORS: f64 = 0.001;

/// Parses the lines of one rule block.
fn parse_block(
    block: &[(usize, &str)],
    attributes: &[Attribute],
    by_len: &[usize],
    class_attr: &Attribute,
    class_by_len: &[usize],
    any_numeric_text: &mut bool,
    java_style: &mut bool,
) -> Result<Rule, RuleTextError> {
    let err = |line: usize, message: String| RuleTextError { line, message };
    let (last_no, last) = block[block.len() - 1];
    let mut conditions = Vec::new();
    for &(no, line) in &block[..block.len() - 1] {
        let test = line.strip_suffix(" AND").ok_or_else(|| {
            err(no, format!("expected a test ending in ` AND` (only the last line has `: class (n/m)`), got `{line}`"))
        })?;
        conditions.push(parse_test(
            no,
            test,
            attributes,
            by_len,
            any_numeric_text,
            java_style,
        )?);
    }
    // Last line: `<test>: <label> (<n>[/<m>])` or `: <label> (...)`.
    let bad = || {
        err(
            last_no,
            format!("expected `TEST: CLASS (n/m)` or `: CLASS (n/m)`, got `{last}`"),
        )
    };
    let open = last.rfind(" (").ok_or_else(bad)?;
    let counts = last[open + 2..].strip_suffix(')').ok_or_else(bad)?;
    let (n_text, m_text) = match counts.split_once('/') {
        Some((n, m)) => (n, Some(m)),
        None => (counts, None),
    };
    let covered: f64 = n_text.parse().map_err(|_| {
        err(
            last_no,
            format!("expected a count like `12.0` in `({counts})`"),
        )
    })?;
    let errors: f64 = match m_text {
        Some(m) => {
            let m: f64 = m.parse().map_err(|_| {
                err(
                    last_no,
                    format!("expected an error count like `1.0` in `({counts})`"),
                )
            })?;
            // Weka prints `/0.0` for 0 < m < 0.005; keep such an m positive (below the printed
            // precision) so that the rule prints back identically.
            if m == 0.0 {
                IMPORTED_TINY_ERRORS
            } else {
                m
            }
        }
        None => 0.0,
    };
    let head = &last[..open];
    let (class, test_text) = class_by_len
        .iter()
        .find_map(|&k| {
            let label = &class_attr.values()[k];
            head.strip_suffix(label.as_str())
                .and_then(|h| h.strip_suffix(": ").or_else(|| h.strip_suffix(':')))
                .map(|t| (k, t))
        })
        .ok_or_else(|| {
            err(
                last_no,
                format!(
                    "expected one of the class labels {{{}}} before `(`, got `{head}`",
                    class_attr.values().join(",")
                ),
            )
        })?;
    if !test_text.is_empty() {
        conditions.push(parse_test(
            last_no,
            test_text,
            attributes,
            by_len,
            any_numeric_text,
            java_style,
        )?);
    }
    Ok(Rule {
        conditions,
        class,
        covered,
        errors,
        distribution: None,
    })
}

/// Parses `NAME <= t`, `NAME > t`, `NAME = label` or `NAME != label`.
fn parse_test(
    line_no: usize,
    text: &str,
    attributes: &[Attribute],
    by_len: &[usize],
    any_numeric_text: &mut bool,
    java_style: &mut bool,
) -> Result<Condition, RuleTextError> {
    let err = |message: String| RuleTextError {
        line: line_no,
        message,
    };
    for &ai in by_len {
        let attr = &attributes[ai];
        let Some(rest) = text.strip_prefix(attr.name.as_str()) else {
            continue;
        };
        for (op, make) in [(" <= ", 0u8), (" > ", 1), (" != ", 3), (" = ", 2)] {
            let Some(value) = rest.strip_prefix(op) else {
                continue;
            };
            let test = match (&attr.kind, make) {
                (AttributeKind::Numeric, 0 | 1) => {
                    let t: f64 = value.parse().map_err(|_| {
                        err(format!(
                            "attribute `{}` expects a numeric threshold, got `{value}`",
                            attr.name
                        ))
                    })?;
                    *any_numeric_text = true;
                    if value.contains('E') || value.ends_with(".0") {
                        *java_style = true;
                    }
                    if make == 0 {
                        Test::Le(t)
                    } else {
                        Test::Gt(t)
                    }
                }
                (AttributeKind::Nominal { values }, 2 | 3) => {
                    let k = values.iter().position(|v| v == value).ok_or_else(|| {
                        err(format!(
                            "attribute `{}` expects one of {{{}}}, got `{value}`",
                            attr.name,
                            values.join(",")
                        ))
                    })?;
                    if make == 2 {
                        Test::Eq(k)
                    } else {
                        Test::Ne(k)
                    }
                }
                (AttributeKind::Numeric, _) => {
                    return Err(err(format!(
                        "numeric attribute `{}` expects `<=` or `>`, got `{text}`",
                        attr.name
                    )))
                }
                (AttributeKind::Nominal { .. }, _) => {
                    return Err(err(format!(
                        "nominal attribute `{}` expects `=` or `!=`, got `{text}`",
                        attr.name
                    )))
                }
            };
            return Ok(Condition {
                attr: ai,
                name: attr.name.clone(),
                test,
                missing_fraction: None,
            });
        }
    }
    Err(err(format!("expected `ATTRIBUTE <= t`, `> t`, `= label` or `!= label` with a known attribute, got `{text}`")))
}
