//! Policies of the controlled player: percept in, discrete action out, with an optional
//! explanation (which rule fired). The rule-set policy, `idle`, and the [`PolicySpec`] names
//! used on every command line live here; the demonstrator is in [`crate::demonstrator`].

use crate::action::Action;
use crate::attributes::Attributes;
use crate::world::Percept;
use std::fmt;
use std::str::FromStr;

/// Why a policy chose its action.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// 0-based position of the rule that fired in its ordered list, for rule-set policies.
    pub rule_index: Option<usize>,
    /// A short human-readable reason (the rule's text for rule sets).
    pub text: String,
}

/// A policy's choice for one cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// The action to perform.
    pub action: Action,
    /// Why, when the policy can say.
    pub explanation: Option<Explanation>,
}

impl Decision {
    /// A decision without explanation.
    pub fn plain(action: Action) -> Self {
        Self {
            action,
            explanation: None,
        }
    }
}

/// Something that plays the controlled player from its percept alone.
pub trait Policy {
    /// The name it goes by on the command line (`idle`, `demonstrator`, `rules:PATH`, ...).
    fn name(&self) -> String;
    /// The action for this cycle.
    fn decide(&mut self, percept: &Percept) -> Decision;
    /// Forgets any state kept between cycles (called at the start of every episode).
    fn reset(&mut self) {}
}

/// A boxed policy is a policy, so that wrappers generic over their policy (the escape
/// mechanism) can own one chosen at run time.
impl Policy for Box<dyn Policy> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn decide(&mut self, percept: &Percept) -> Decision {
        (**self).decide(percept)
    }
    fn reset(&mut self) {
        (**self).reset();
    }
}

/// Does nothing, every cycle.
#[derive(Debug, Clone, Copy, Default)]
pub struct IdlePolicy;

impl Policy for IdlePolicy {
    fn name(&self) -> String {
        "idle".to_string()
    }
    fn decide(&mut self, _percept: &Percept) -> Decision {
        Decision::plain(Action::None)
    }
}

/// The rule of an ordered rule list that matched, and what it concludes.
#[derive(Debug, Clone, PartialEq)]
pub struct FiredRule {
    /// 0-based position in the list (the default rule is the last one).
    pub index: usize,
    /// The action the rule concludes (its class label, checked when the list was loaded).
    pub action: Action,
    /// The rule as text, for explanations.
    pub text: String,
}

/// An ordered rule list (a PART decision list) that can be evaluated on one attribute vector.
///
/// This is the seam with `touchline-learner`: its rule-set type implements this trait, and a
/// rule list is then played by [`RuleSetPolicy`]. Attributes are looked up by their data-set
/// name (see [`crate::attributes::NAMES`]), so rules over any subset of them work.
pub trait RuleList {
    /// The first rule whose conditions hold for `attrs` (or the default rule), if any.
    fn first_match(&self, attrs: &Attributes) -> Option<FiredRule>;
}

/// Plays an ordered rule list: the first matching rule's action, with the rule as explanation;
/// no matching rule gives `none`.
pub struct RuleSetPolicy<R> {
    name: String,
    rules: R,
}

impl<R: RuleList> RuleSetPolicy<R> {
    /// A policy called `name` (usually `rules:PATH`) over `rules`.
    pub fn new(name: impl Into<String>, rules: R) -> Self {
        Self {
            name: name.into(),
            rules,
        }
    }

    /// The rule list.
    pub fn rules(&self) -> &R {
        &self.rules
    }
}

impl<R: RuleList> Policy for RuleSetPolicy<R> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn decide(&mut self, percept: &Percept) -> Decision {
        match self.rules.first_match(&percept.attributes) {
            Some(fired) => Decision {
                action: fired.action,
                explanation: Some(Explanation {
                    rule_index: Some(fired.index),
                    text: fired.text,
                }),
            },
            None => Decision {
                action: Action::None,
                explanation: Some(Explanation {
                    rule_index: None,
                    text: "no rule matched".to_string(),
                }),
            },
        }
    }
}

/// A policy as named on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PolicySpec {
    /// `demonstrator`: the scripted synthetic demonstrator.
    Demonstrator,
    /// `static`: a team of static players that only kick the ball away.
    Static,
    /// `zone`: the zone-defence team of §3.4.
    Zone,
    /// `idle`: never acts.
    Idle,
    /// `rules:PATH`: a rule-set file (Weka PART text or Touchline JSON).
    Rules(String),
}

impl PolicySpec {
    /// True for the team policies, which play from ground truth rather than from a percept.
    pub fn is_team(&self) -> bool {
        matches!(self, PolicySpec::Static | PolicySpec::Zone)
    }
}

impl fmt::Display for PolicySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolicySpec::Demonstrator => f.write_str("demonstrator"),
            PolicySpec::Static => f.write_str("static"),
            PolicySpec::Zone => f.write_str("zone"),
            PolicySpec::Idle => f.write_str("idle"),
            PolicySpec::Rules(p) => write!(f, "rules:{p}"),
        }
    }
}

/// A policy name that is none of the known ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown policy `{0}`: expected demonstrator, static, zone, idle or rules:PATH")]
pub struct UnknownPolicy(pub String);

impl FromStr for PolicySpec {
    type Err = UnknownPolicy;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "demonstrator" => Ok(PolicySpec::Demonstrator),
            "static" => Ok(PolicySpec::Static),
            "zone" => Ok(PolicySpec::Zone),
            "idle" => Ok(PolicySpec::Idle),
            _ => match s.strip_prefix("rules:") {
                Some(path) if !path.is_empty() => Ok(PolicySpec::Rules(path.to_string())),
                _ => Err(UnknownPolicy(s.to_string())),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn policy_names_round_trip() {
        for s in ["demonstrator", "static", "zone", "idle", "rules:out/r.txt"] {
            let p: PolicySpec = s.parse().unwrap();
            assert_eq!(p.to_string(), s);
        }
        assert!("rules:".parse::<PolicySpec>().is_err());
        assert!("human".parse::<PolicySpec>().is_err());
    }
}
