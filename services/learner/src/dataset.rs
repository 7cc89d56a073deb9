//! The data set type: numeric and nominal attributes, missing values, instance weights.

use serde::{Deserialize, Serialize};

/// What values an attribute takes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "type")]
pub enum AttributeKind {
    /// Real-valued.
    Numeric,
    /// One of the listed labels; stored as the label's index.
    Nominal {
        /// The declared labels, in header order.
        values: Vec<String>,
    },
}

/// One column of a data set.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Attribute {
    /// The name as declared (unquoted).
    pub name: String,
    /// Numeric or nominal.
    #[serde(flatten)]
    pub kind: AttributeKind,
}

impl Attribute {
    /// A numeric attribute.
    pub fn numeric(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            kind: AttributeKind::Numeric,
        }
    }

    /// A nominal attribute with the given labels.
    pub fn nominal(name: impl Into<String>, values: &[&str]) -> Self {
        Self {
            name: name.into(),
            kind: AttributeKind::Nominal {
                values: values.iter().map(|v| v.to_string()).collect(),
            },
        }
    }

    /// Whether the attribute is numeric.
    pub fn is_numeric(&self) -> bool {
        matches!(self.kind, AttributeKind::Numeric)
    }

    /// The nominal labels (empty for a numeric attribute).
    pub fn values(&self) -> &[String] {
        match &self.kind {
            AttributeKind::Numeric => &[],
            AttributeKind::Nominal { values } => values,
        }
    }

    /// Number of nominal labels (0 for numeric).
    pub fn num_values(&self) -> usize {
        self.values().len()
    }

    /// Index of a nominal label.
    pub fn value_index(&self, label: &str) -> Option<usize> {
        self.values().iter().position(|v| v == label)
    }
}

/// The value of one attribute of one instance, as an outside caller supplies it.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// A numeric value.
    Numeric(f64),
    /// A nominal label.
    Nominal(String),
}

/// Errors building a data set by hand.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DatasetError {
    /// A row with the wrong number of values.
    #[error("row has {got} values, expected {expected}")]
    RowLength {
        /// Values given.
        got: usize,
        /// Attributes declared.
        expected: usize,
    },
    /// The class attribute must be nominal.
    #[error("class attribute `{0}` must be nominal")]
    NumericClass(String),
    /// No attributes at all.
    #[error("a data set needs at least one attribute (the class)")]
    NoAttributes,
}

/// Instances stored column by column; a missing value is NaN, a nominal value is its label
/// index. The class is one of the attributes (the last one for ARFF files).
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The `@relation` name.
    pub relation: String,
    attributes: Vec<Attribute>,
    class_index: usize,
    columns: Vec<Vec<f64>>,
    weights: Vec<f64>,
}

impl Dataset {
    /// An empty data set whose class is the last attribute, which must be nominal.
    pub fn new(
        relation: impl Into<String>,
        attributes: Vec<Attribute>,
    ) -> Result<Self, DatasetError> {
        let class_index = attributes
            .len()
            .checked_sub(1)
            .ok_or(DatasetError::NoAttributes)?;
        if attributes[class_index].is_numeric() {
            return Err(DatasetError::NumericClass(
                attributes[class_index].name.clone(),
            ));
        }
        let columns = vec![Vec::new(); attributes.len()];
        Ok(Self {
            relation: relation.into(),
            attributes,
            class_index,
            columns,
            weights: Vec::new(),
        })
    }

    /// Appends an instance: one value per attribute (NaN = missing), with a weight.
    pub fn push(&mut self, values: &[f64], weight: f64) -> Result<(), DatasetError> {
        if values.len() != self.attributes.len() {
            return Err(DatasetError::RowLength {
                got: values.len(),
                expected: self.attributes.len(),
            });
        }
        for (col, v) in self.columns.iter_mut().zip(values) {
            col.push(*v);
        }
        self.weights.push(weight);
        Ok(())
    }

    /// The attributes, class included.
    pub fn attributes(&self) -> &[Attribute] {
        &self.attributes
    }

    /// Index of the class attribute.
    pub fn class_index(&self) -> usize {
        self.class_index
    }

    /// The class attribute.
    pub fn class_attribute(&self) -> &Attribute {
        &self.attributes[self.class_index]
    }

    /// Number of class labels declared in the header.
    pub fn num_classes(&self) -> usize {
        self.class_attribute().num_values()
    }

    /// Number of instances.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are no instances.
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// Value of attribute `attr` for instance `row` (NaN when missing).
    #[inline]
    pub fn value(&self, row: usize, attr: usize) -> f64 {
        self.columns[attr][row]
    }

    /// The whole column of one attribute.
    pub fn column(&self, attr: usize) -> &[f64] {
        &self.columns[attr]
    }

    /// The class index of an instance, or None when its class is missing.
    #[inline]
    pub fn class_of(&self, row: usize) -> Option<usize> {
        let v = self.columns[self.class_index][row];
        if v.is_nan() {
            None
        } else {
            Some(v as usize)
        }
    }

    /// Weight of an instance.
    #[inline]
    pub fn weight(&self, row: usize) -> f64 {
        self.weights[row]
    }

    /// All instance weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// One instance's values, class included.
    pub fn row(&self, row: usize) -> Vec<f64> {
        self.columns.iter().map(|c| c[row]).collect()
    }

    /// A data set with the same header and the given instances, in that order.
    pub fn subset(&self, rows: &[usize]) -> Dataset {
        Dataset {
            relation: self.relation.clone(),
            attributes: self.attributes.clone(),
            class_index: self.class_index,
            columns: self
                .columns
                .iter()
                .map(|c| rows.iter().map(|&r| c[r]).collect())
                .collect(),
            weights: rows.iter().map(|&r| self.weights[r]).collect(),
        }
    }

    /// The same data without the instances whose class is missing (Weka's
    /// `deleteWithMissingClass`).
    pub fn without_missing_class(&self) -> Dataset {
        let rows: Vec<usize> = (0..self.len())
            .filter(|&r| self.class_of(r).is_some())
            .collect();
        self.subset(&rows)
    }
}
