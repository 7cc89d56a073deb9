//! Stratified k-fold cross-validation exactly as Weka's `Evaluation.crossValidateModel` (part.md
//! §12), and its report: accuracy, confusion matrix, per-class precision and recall.

use crate::dataset::Dataset;
use crate::javafmt::weka_double_to_string;
use crate::jrandom::{randomize, JavaRandom};
use crate::part::{learn, PartOptions};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::ops::Range;

/// Weka's `Instances.stratify(k)`: group by class with Weka's own swap loop, then deal the
/// instances out round-robin so that fold i takes positions i, i+k, ...
pub fn stratify<C: PartialEq>(order: &mut Vec<usize>, folds: usize, class_of: impl Fn(usize) -> C) {
    let n = order.len();
    let mut index = 1;
    while index < n {
        let c = class_of(order[index - 1]);
        // Weka moves `index` forward inside its scan, so the scan is a plain while loop.
        let mut j = index;
        while j < n {
            if class_of(order[j]) == c {
                order.swap(index, j);
                index += 1;
            }
            j += 1;
        }
        index += 1;
    }
    let mut dealt = Vec::with_capacity(n);
    let mut start = 0;
    while dealt.len() < n {
        let mut j = start;
        while j < n {
            dealt.push(order[j]);
            j += folds;
        }
        start += 1;
    }
    *order = dealt;
}

/// Positions of test fold `fold` of `folds` over `n` instances (`Instances.testCV`).
pub fn test_fold_range(n: usize, folds: usize, fold: usize) -> Range<usize> {
    let mut size = n / folds;
    let offset = if fold < n % folds {
        size += 1;
        fold
    } else {
        n % folds
    };
    let first = fold * (n / folds) + offset;
    first..first + size
}

/// The training part of fold `fold` (`Instances.trainCV(k, i, random)`): everything outside
/// the test fold, in order, then shuffled with the same generator.
pub fn train_fold(order: &[usize], folds: usize, fold: usize, rnd: &mut JavaRandom) -> Vec<usize> {
    let test = test_fold_range(order.len(), folds, fold);
    let mut train: Vec<usize> = order[..test.start]
        .iter()
        .chain(&order[test.end..])
        .copied()
        .collect();
    randomize(&mut train, rnd);
    train
}

/// Cross-validation settings (`-x folds -s seed`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CvConfig {
    /// Number of folds.
    pub folds: u32,
    /// Seed of the `java.util.Random` shuffle.
    pub seed: i64,
}

impl Default for CvConfig {
    fn default() -> Self {
        Self { folds: 10, seed: 1 }
    }
}

/// Invalid cross-validation requests.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CvError {
    /// Fewer than 2 folds, or more folds than instances.
    #[error("-x {folds}: need between 2 and the number of instances ({instances}) folds")]
    Folds {
        /// Requested folds.
        folds: u32,
        /// Instances available.
        instances: usize,
    },
}

/// The outcome of a cross-validation, as Weka's `Evaluation` accumulates it.
#[derive(Debug, Clone, PartialEq)]
pub struct CvReport {
    /// The settings used.
    pub config: CvConfig,
    /// Class labels.
    pub class_labels: Vec<String>,
    /// `confusion[actual][predicted]`, in instance weight.
    pub confusion: Vec<Vec<f64>>,
    /// Weight of test instances no rule covered.
    pub unclassified: f64,
    /// Weight of all test instances with a known class.
    pub total: f64,
    /// Rules learned on each fold.
    pub fold_rules: Vec<usize>,
}

impl CvReport {
    /// Correctly classified weight.
    pub fn correct(&self) -> f64 {
        (0..self.confusion.len())
            .map(|i| self.confusion[i][i])
            .sum()
    }

    /// Percentage correct, over all test weight (unclassified counts as wrong).
    pub fn accuracy_pct(&self) -> f64 {
        if self.total > 0.0 {
            100.0 * self.correct() / self.total
        } else {
            0.0
        }
    }

    /// Precision of class `c` (0 when nothing was predicted as c).
    pub fn precision(&self, c: usize) -> f64 {
        let predicted: f64 = self.confusion.iter().map(|row| row[c]).sum();
        if predicted == 0.0 {
            0.0
        } else {
            self.confusion[c][c] / predicted
        }
    }

    /// Recall of class `c` (0 when c never occurs).
    pub fn recall(&self, c: usize) -> f64 {
        let actual: f64 = self.confusion[c].iter().sum();
        if actual == 0.0 {
            0.0
        } else {
            self.confusion[c][c] / actual
        }
    }

    /// The confusion matrix exactly as Weka's `Evaluation.toMatrixString()` prints it.
    pub fn confusion_matrix_text(&self) -> String {
        const IDS: &[u8] = b"abcdefghijklmnopqrstuvwxyz";
        let nc = self.confusion.len();
        let mut maxval: f64 = 0.0;
        let mut fractional = false;
        for row in &self.confusion {
            for &v in row {
                let cur = if v < 0.0 { v * -10.0 } else { v };
                if cur > maxval {
                    maxval = cur;
                }
                let fract = cur - cur.round_ties_even();
                if !fractional && fract.ln() / 10f64.ln() >= -2.0 {
                    fractional = true;
                }
            }
        }
        let id_width = 1
            + ((maxval.ln() / 10f64.ln() + if fractional { 3.0 } else { 0.0 }) as i32)
                .max(((nc as f64).ln() / (IDS.len() as f64).ln()) as i32);
        let id_width = id_width.max(1) as usize;
        let short_id = |num: usize, width: usize| -> String {
            let mut id = vec![b' '; width];
            let mut n = num as i64;
            for i in (0..width).rev() {
                id[i] = IDS[(n % IDS.len() as i64) as usize];
                n = n / IDS.len() as i64 - 1;
                if n < 0 {
                    break;
                }
            }
            String::from_utf8_lossy(&id).into_owned()
        };
        let mut s = String::from("=== Confusion Matrix ===\n\n");
        for i in 0..nc {
            if fractional {
                let _ = write!(s, " {}   ", short_id(i, id_width.saturating_sub(3)));
            } else {
                let _ = write!(s, " {}", short_id(i, id_width));
            }
        }
        s.push_str("   <-- classified as\n");
        for i in 0..nc {
            for j in 0..nc {
                s.push(' ');
                s.push_str(&weka_padded(
                    self.confusion[i][j],
                    id_width,
                    if fractional { 2 } else { 0 },
                ));
            }
            let _ = writeln!(s, " | {} = {}", short_id(i, id_width), self.class_labels[i]);
        }
        s
    }

    /// Per-class precision and recall, one line per class.
    pub fn per_class_text(&self) -> String {
        let mut s = String::from("class precision recall\n");
        for (c, label) in self.class_labels.iter().enumerate() {
            let _ = writeln!(s, "{label} {:.4} {:.4}", self.precision(c), self.recall(c));
        }
        s
    }
}

/// Weka's `Utils.doubleToString(value, width, decimals)`: right-aligned on the decimal point.
fn weka_padded(value: f64, width: usize, decimals: usize) -> String {
    let temp = weka_double_to_string(value, decimals as u32);
    if decimals >= width || temp.contains('E') {
        return temp;
    }
    let mut result = vec![' '; width];
    let chars: Vec<char> = temp.chars().collect();
    let dot = if decimals > 0 {
        match chars.iter().position(|&c| c == '.') {
            Some(p) => {
                result[width - decimals - 1] = '.';
                p
            }
            None => chars.len(),
        }
    } else {
        chars.len()
    };
    let mut offset = width as i64 - decimals as i64 - dot as i64;
    if decimals > 0 {
        offset -= 1;
    }
    if offset < 0 {
        return temp;
    }
    let offset = offset as usize;
    result[offset..offset + dot].copy_from_slice(&chars[..dot]);
    for i in dot + 1..chars.len() {
        if offset + i < width {
            result[offset + i] = chars[i];
        }
    }
    result.into_iter().collect()
}

/// The folds of a cross-validation, drawn up front: the shuffle and every training part's
/// reshuffle consume one `java.util.Random` in Weka's order, after which the folds are
/// independent and can be learned in any order (or on several threads, by the caller).
#[derive(Debug, Clone)]
pub struct CvPlan {
    config: CvConfig,
    /// Per fold: training rows (shuffled as Weka does) and test rows.
    folds: Vec<(Vec<usize>, Vec<usize>)>,
}

/// What one fold contributes to a [`CvReport`].
#[derive(Debug, Clone, PartialEq)]
pub struct FoldResult {
    /// `confusion[actual][predicted]` on the fold's test rows.
    pub confusion: Vec<Vec<f64>>,
    /// Test weight no rule covered.
    pub unclassified: f64,
    /// Test weight with a known class.
    pub total: f64,
    /// Rules learned on the fold's training part.
    pub rules: usize,
}

impl CvPlan {
    /// Shuffles and stratifies exactly as `crossValidateModel(.., folds, new Random(seed))`.
    pub fn new(data: &Dataset, config: CvConfig) -> Result<CvPlan, CvError> {
        let n = data.len();
        let k = config.folds as usize;
        if k < 2 || k > n {
            return Err(CvError::Folds {
                folds: config.folds,
                instances: n,
            });
        }
        let mut rnd = JavaRandom::new(config.seed);
        let mut order: Vec<usize> = (0..n).collect();
        randomize(&mut order, &mut rnd);
        stratify(&mut order, k, |r| data.class_of(r));
        let folds = (0..k)
            .map(|fold| {
                let train = train_fold(&order, k, fold, &mut rnd);
                let test = order[test_fold_range(n, k, fold)].to_vec();
                (train, test)
            })
            .collect();
        Ok(CvPlan { config, folds })
    }

    /// Number of folds.
    pub fn num_folds(&self) -> usize {
        self.folds.len()
    }

    /// Learns PART on fold `fold`'s training part and evaluates it on its test part.
    pub fn run_fold(&self, data: &Dataset, options: &PartOptions, fold: usize) -> FoldResult {
        let (train_rows, test_rows) = &self.folds[fold];
        let model = learn(&data.subset(train_rows), options);
        let nc = data.num_classes();
        let mut result = FoldResult {
            confusion: vec![vec![0.0; nc]; nc],
            unclassified: 0.0,
            total: 0.0,
            rules: model.rules.len(),
        };
        let mut values = vec![0.0; data.attributes().len()];
        for &r in test_rows {
            let Some(actual) = data.class_of(r) else {
                continue;
            };
            for (a, v) in values.iter_mut().enumerate() {
                *v = data.value(r, a);
            }
            let w = data.weight(r);
            result.total += w;
            match model.classify_values(&values) {
                Some((predicted, _)) => result.confusion[actual][predicted] += w,
                None => result.unclassified += w,
            }
        }
        result
    }

    /// Sums fold results (in fold order) into a report.
    pub fn report(&self, data: &Dataset, results: &[FoldResult]) -> CvReport {
        let nc = data.num_classes();
        let mut report = CvReport {
            config: self.config,
            class_labels: data.class_attribute().values().to_vec(),
            confusion: vec![vec![0.0; nc]; nc],
            unclassified: 0.0,
            total: 0.0,
            fold_rules: Vec::with_capacity(results.len()),
        };
        for f in results {
            for (row, frow) in report.confusion.iter_mut().zip(&f.confusion) {
                for (x, y) in row.iter_mut().zip(frow) {
                    *x += y;
                }
            }
            report.unclassified += f.unclassified;
            report.total += f.total;
            report.fold_rules.push(f.rules);
        }
        report
    }
}

/// Stratified k-fold cross-validation of PART with `options`, shuffled and stratified exactly
/// as Weka's `crossValidateModel(PART, data, folds, new Random(seed))`.
///
/// The folds are learned as tasks on the rayon pool the call runs in (the global pool, or
/// one installed by the caller to choose the thread count), and each build splits its large
/// nodes on the same pool, so an idle thread helps whichever fold is still running. Fold
/// results are summed in fold order: the report does not depend on the pool.
pub fn cross_validate(
    data: &Dataset,
    options: &PartOptions,
    config: CvConfig,
) -> Result<CvReport, CvError> {
    let plan = CvPlan::new(data, config)?;
    let results: Vec<FoldResult> = (0..plan.num_folds())
        .into_par_iter()
        .map(|fold| plan.run_fold(data, options, fold))
        .collect();
    Ok(plan.report(data, &results))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_fold_ranges_cover_everything_once() {
        let ranges: Vec<Range<usize>> = (0..3).map(|f| test_fold_range(10, 3, f)).collect();
        assert_eq!(ranges, vec![0..4, 4..7, 7..10]);
    }

    #[test]
    fn check_stratify_deals_round_robin() {
        let classes = [0, 1, 0, 1, 0, 1];
        let mut order: Vec<usize> = (0..6).collect();
        stratify(&mut order, 2, |r| classes[r]);
        // Grouped: 0,2,4 (class 0) then 3,1,5; dealt: positions 0,2,4 then 1,3,5.
        assert_eq!(order, vec![0, 4, 1, 2, 3, 5]);
    }

    #[test]
    fn check_confusion_matrix_text_like_weka_iris() {
        let report = CvReport {
            config: CvConfig::default(),
            class_labels: vec![
                "Iris-setosa".into(),
                "Iris-versicolor".into(),
                "Iris-virginica".into(),
            ],
            confusion: vec![
                vec![49.0, 1.0, 0.0],
                vec![0.0, 47.0, 3.0],
                vec![0.0, 5.0, 45.0],
            ],
            unclassified: 0.0,
            total: 150.0,
            fold_rules: vec![],
        };
        assert_eq!(
            report.confusion_matrix_text(),
            "=== Confusion Matrix ===\n\n  a  b  c   <-- classified as\n 49  1  0 |  a = Iris-setosa\n  0 47  3 |  b = Iris-versicolor\n  0  5 45 |  c = Iris-virginica\n"
        );
        assert_eq!(report.accuracy_pct(), 94.0);
    }
}
