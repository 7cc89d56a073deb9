//! Learned PART rule sets (`touchline-learner`'s [`RuleSet`]) as rule lists the agent can play:
//! loading a `rules:PATH` file's text (Weka's PART output or Touchline's JSON) and evaluating it
//! on the attribute vector every cycle.

use crate::action::Action;
use crate::attributes::{Attributes, NAMES};
use crate::policy::{FiredRule, RuleList};
use touchline_learner::{Attribute, RuleSet};

/// Why a rule-set text could not be used.
#[derive(Debug, thiserror::Error)]
pub enum RuleLoadError {
    /// Weka's PART text did not parse against the attribute frame.
    #[error("weka rule text: {0}")]
    Weka(#[from] touchline_learner::rules::RuleTextError),
    /// Touchline's JSON did not parse or validate.
    #[error("rule set json: {0}")]
    Json(#[from] touchline_learner::rules::RuleSetError),
    /// A class label of the rule set is not one of the agent's actions.
    #[error("rule set class label `{0}` is not an action (turn10, turnminus10, dash60, dash99, kick60, kick99, none)")]
    UnknownLabel(String),
}

/// The header Weka rule text is read against: every attribute of [`NAMES`] (numeric) and the
/// class `action` with the data sets' labels, then `none`.
pub fn agent_header() -> (Vec<Attribute>, usize) {
    let mut attrs: Vec<Attribute> = NAMES.iter().map(|n| Attribute::numeric(*n)).collect();
    let labels: Vec<&str> = Action::ALL.iter().map(|a| a.label()).collect();
    attrs.push(Attribute::nominal("action", &labels));
    let class = attrs.len() - 1;
    (attrs, class)
}

/// A rule set bound to the agent's attribute frame.
#[derive(Debug, Clone)]
pub struct LearnedRules {
    set: RuleSet,
    /// For each attribute of the rule set's header, its index in [`NAMES`] (None: unknown to
    /// the agent, always missing; also the class).
    index: Vec<Option<usize>>,
    /// The action of each class label.
    actions: Vec<Action>,
    /// Each rule as one line of text, prepared once rather than every cycle.
    texts: Vec<String>,
}

impl LearnedRules {
    /// Binds `set` to the agent's attributes by name.
    pub fn new(set: RuleSet) -> Result<Self, RuleLoadError> {
        let index = set
            .attributes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                if i == set.class_index {
                    None
                } else {
                    NAMES.iter().position(|n| *n == a.name)
                }
            })
            .collect();
        let actions = set
            .class_labels()
            .iter()
            .map(|l| {
                l.parse()
                    .map_err(|_| RuleLoadError::UnknownLabel(l.clone()))
            })
            .collect::<Result<Vec<Action>, _>>()?;
        let texts = set
            .rules
            .iter()
            .map(|r| set.rule_text(r).trim_end().replace('\n', " "))
            .collect();
        Ok(Self {
            set,
            index,
            actions,
            texts,
        })
    }

    /// Reads a rule-set file's text: JSON when it starts with `{`, else Weka's PART text
    /// (read against [`agent_header`]).
    pub fn from_text(text: &str) -> Result<Self, RuleLoadError> {
        let set = if text.trim_start().starts_with('{') {
            RuleSet::from_json(text)?
        } else {
            let (attrs, class) = agent_header();
            RuleSet::parse_weka(text, "touchline", &attrs, class)?
        };
        Self::new(set)
    }

    /// The rule set.
    pub fn rule_set(&self) -> &RuleSet {
        &self.set
    }

    /// Rule `index` as one line of text (empty past the last rule).
    pub fn rule_text(&self, index: usize) -> &str {
        self.texts.get(index).map(String::as_str).unwrap_or("")
    }

    /// Number of rules.
    pub fn len(&self) -> usize {
        self.set.rules.len()
    }

    /// True when there are no rules.
    pub fn is_empty(&self) -> bool {
        self.set.rules.is_empty()
    }
}

impl RuleList for LearnedRules {
    fn first_match(&self, attrs: &Attributes) -> Option<FiredRule> {
        // The values as the data sets hold them: a never-seen ball is missing, not at 0 m.
        let v = attrs.learner_values();
        let values: Vec<f64> = self
            .index
            .iter()
            .map(|i| i.map_or(f64::NAN, |i| v[i]))
            .collect();
        let (class, rule) = self.set.classify_values(&values)?;
        // Every class has its action: `new` refused a label that is none.
        let action = self.actions.get(class).copied().unwrap_or(Action::None);
        Some(FiredRule {
            index: rule,
            action,
            text: self.rule_text(rule).to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE1: &str = "PART decision list\n------------------\n\nAngle_Ball > -37 AND\nDistance_Ball > 1.2 AND\nAngle_Ball <= 24: dash99 (10.0)\n\nAngle_Ball > 19 AND\nAngle_Ball <= 42: dash99 (5.0)\n\n: turn10 (3.0)\n\nNumber of Rules  : \t3\n";

    #[test]
    fn the_papers_table1_rules_play() {
        let rules = LearnedRules::from_text(TABLE1).unwrap();
        assert_eq!(rules.len(), 3);
        let mut a = Attributes {
            valid_ball: 1.0,
            angle_ball_deg: 10.0,
            distance_ball_m: 5.0,
            ..Attributes::default()
        };
        let fired = rules.first_match(&a).unwrap();
        assert_eq!((fired.index, fired.action), (0, Action::Dash99));
        a.angle_ball_deg = 30.0;
        assert_eq!(rules.first_match(&a).unwrap().index, 1);
        a.angle_ball_deg = 90.0;
        let fired = rules.first_match(&a).unwrap();
        assert_eq!((fired.index, fired.action), (2, Action::Turn10));
        let again = LearnedRules::from_text(&rules.rule_set().to_json()).unwrap();
        assert_eq!(again.first_match(&a), Some(fired));
    }

    /// A never-seen ball (Valid_Ball 0, Mem_Ball_Age 999, recorded at 0 m) is lost: the rules
    /// read it 200 m behind, as the data sets write it, not at 0 m.
    #[test]
    fn a_never_seen_ball_is_far_behind_for_the_rules() {
        let text = "PART decision list\n------------------\n\nDistance_Ball <= 1: kick99 (10.0)\n\n: turn10 (3.0)\n\nNumber of Rules  : \t2\n";
        let rules = LearnedRules::from_text(text).unwrap();
        let never = Attributes {
            mem_ball_age_cycles: crate::attributes::MEM_AGE_NEVER,
            ..Attributes::default()
        };
        assert_eq!(never.distance_ball_m, 0.0);
        let fired = rules.first_match(&never).unwrap();
        assert_eq!((fired.index, fired.action), (1, Action::Turn10));
        let near = Attributes {
            valid_ball: 1.0,
            distance_ball_m: 0.5,
            mem_ball_age_cycles: 0.0,
            ..never
        };
        let fired = rules.first_match(&near).unwrap();
        assert_eq!((fired.index, fired.action), (0, Action::Kick99));
    }
}
