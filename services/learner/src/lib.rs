//! The PART rule learner, faithful to Weka 3.6.14, and the rule-set type it produces. Pure.
//!
//! - [`parse_arff`] reads a data set ([`Dataset`]) from ARFF text;
//! - [`learn`] runs PART ([`PartOptions`]: `-C`, `-M`, `-R`/`-N`/`-Q`, `-U`, `-B`) and returns a
//!   [`RuleSet`], whose [`RuleSet::to_weka_text`] is byte-identical to Weka's model output;
//! - [`cross_validate`] reproduces Weka's stratified k-fold cross-validation;
//! - [`RuleSet`] also imports Weka's text ([`RuleSet::parse_weka`]), round-trips JSON, exports C
//!   and Rust source, hashes its content and classifies instances by attribute name.
//!
//! The crate does no I/O: callers read files and pass text.

pub mod arff;
mod c45;
pub mod dataset;
pub mod eval;
pub mod fuzzy;
pub mod javafmt;
pub mod jrandom;
pub mod part;
pub mod rules;
pub mod stats;

pub use arff::{parse_arff, ArffError};
pub use dataset::{AttrValue, Attribute, AttributeKind, Dataset};
pub use eval::{cross_validate, CvConfig, CvPlan, CvReport, FoldResult};
pub use part::{learn, PartFlags, PartOptions, Pruning};
pub use rules::{Condition, Rule, RuleSet, RuleSetHash, Test, ThresholdFormat};
