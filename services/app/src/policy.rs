//! The controlled player's policy from its name (`demonstrator`, `idle`, `rules:PATH`): the one
//! factory behind `run`, `agent` and `flaws escape-eval`. The team policies (`static`, `zone`)
//! play from ground truth and are the caller's to place as a team.

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::policy::{IdlePolicy, Policy, PolicySpec, RuleSetPolicy};
use touchline_agent::rules::LearnedRules;

/// Why a policy name does not make a player's policy.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PolicyError {
    /// `static` or `zone`.
    #[error(
        "policy `{0}` is a team policy that plays from ground truth; a player plays from its \
         percepts: use demonstrator, idle or rules:PATH"
    )]
    TeamPolicy(String),
    /// `rules:PATH` without its loaded rules.
    #[error("policy `{0}`: its rule file was not loaded")]
    RulesNotLoaded(String),
}

/// A checked policy name that makes a fresh policy for every episode.
#[derive(Debug, Clone)]
pub struct PolicyMaker {
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    Demonstrator,
    Idle,
    Rules(String, LearnedRules),
}

impl PolicyMaker {
    /// The maker of `spec`'s policy; `rules` is `rules:PATH`'s file, loaded.
    pub fn new(spec: &PolicySpec, rules: Option<&LearnedRules>) -> Result<Self, PolicyError> {
        let kind = match spec {
            PolicySpec::Demonstrator => Kind::Demonstrator,
            PolicySpec::Idle => Kind::Idle,
            PolicySpec::Rules(_) => match rules {
                Some(r) => Kind::Rules(spec.to_string(), r.clone()),
                None => return Err(PolicyError::RulesNotLoaded(spec.to_string())),
            },
            PolicySpec::Static | PolicySpec::Zone => {
                return Err(PolicyError::TeamPolicy(spec.to_string()))
            }
        };
        Ok(PolicyMaker { kind })
    }

    /// A fresh policy; `demonstrator` is the demonstrator's settings (its seed among them).
    pub fn make(&self, demonstrator: DemonstratorConfig) -> Box<dyn Policy> {
        self.clone().into_policy(demonstrator)
    }

    /// The policy, the maker used up (the rules move into it instead of being copied).
    pub fn into_policy(self, demonstrator: DemonstratorConfig) -> Box<dyn Policy> {
        match self.kind {
            Kind::Demonstrator => Box::new(Demonstrator::new(demonstrator)),
            Kind::Idle => Box::new(IdlePolicy),
            Kind::Rules(name, rules) => Box::new(RuleSetPolicy::new(name, rules)),
        }
    }
}

/// The policy `spec` names: [`PolicyMaker::new`] then [`PolicyMaker::into_policy`] (the
/// rules copied once).
pub fn player_policy(
    spec: &PolicySpec,
    rules: Option<&LearnedRules>,
    demonstrator: DemonstratorConfig,
) -> Result<Box<dyn Policy>, PolicyError> {
    Ok(PolicyMaker::new(spec, rules)?.into_policy(demonstrator))
}
