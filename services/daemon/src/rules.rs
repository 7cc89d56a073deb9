//! The seam between the learner and the agent: a learned [`RuleSet`] played as the agent's
//! [`RuleList`], with the attribute lookup and the rule texts prepared once, not every cycle.

use touchline_agent::attributes::{Attributes, NAMES};
use touchline_agent::policy::{FiredRule, RuleList};
use touchline_learner::RuleSet;

/// A learned rule set ready to be played.
#[derive(Debug, Clone)]
pub struct PlayableRules {
    rules: RuleSet,
    /// For each header attribute, its index in the agent's [`NAMES`] (None: missing, or the
    /// class).
    source: Vec<Option<usize>>,
    texts: Vec<String>,
    labels: Vec<String>,
}

impl PlayableRules {
    /// Prepares `rules`; attributes the agent does not know count as missing.
    pub fn new(rules: RuleSet) -> PlayableRules {
        let source = rules
            .attributes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                if i == rules.class_index {
                    None
                } else {
                    NAMES.iter().position(|n| *n == a.name)
                }
            })
            .collect();
        let texts = rules
            .rules
            .iter()
            .map(|r| rules.rule_text(r).trim_end().replace('\n', " "))
            .collect();
        let labels = rules.class_labels().to_vec();
        PlayableRules {
            rules,
            source,
            texts,
            labels,
        }
    }

    /// The rule set.
    pub fn rules(&self) -> &RuleSet {
        &self.rules
    }

    /// Rule `index` as one line of text.
    pub fn rule_text(&self, index: usize) -> &str {
        self.texts.get(index).map(String::as_str).unwrap_or("")
    }
}

impl RuleList for PlayableRules {
    fn first_match(&self, attrs: &Attributes) -> Option<FiredRule> {
        // The values as the data sets hold them: a never-seen ball is missing, not at 0 m.
        let all = attrs.learner_values();
        let values: Vec<f64> = self
            .source
            .iter()
            .map(|s| s.map_or(f64::NAN, |i| all[i]))
            .collect();
        let (class, rule) = self.rules.classify_values(&values)?;
        Some(FiredRule {
            index: rule,
            label: self.labels.get(class).cloned().unwrap_or_default(),
            text: self.rule_text(rule).to_string(),
        })
    }
}
