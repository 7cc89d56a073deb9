//! The PART rule learner, faithful to Weka 3.6.14, and the rule-set type it produces. Pure.
