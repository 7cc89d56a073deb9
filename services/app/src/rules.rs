//! The seam between the learner and the agent: a learned [`touchline_learner::RuleSet`] played
//! as the agent's rule list. There is one adapter, the agent's
//! [`touchline_agent::rules::LearnedRules`] (attribute lookup and rule texts prepared once, class
//! labels checked against the actions when loaded); the daemon plays it under this name.

pub use touchline_agent::rules::LearnedRules as PlayableRules;
