//! C4.5 revision 8 split selection as Weka's `C45ModelSelection`/`C45Split` (and the `-B`
//! variants `BinC45ModelSelection`/`BinC45Split`) do it: gain ratio with the average-gain filter,
//! MDL-corrected numeric gain, and split points relocated to actual training values.

use crate::fuzzy::{eq, gr, gr_or_eq, sm, sm_or_eq};
use rayon::prelude::*;

/// The rank of a missing value: sorted after every known value.
pub(crate) const MISSING_RANK: u32 = u32::MAX;

/// One instance at a node: a row of the training set, its class, its weight here and, in a
/// list sorted on a numeric attribute, the rank of its value among that attribute's distinct
/// values (`MISSING_RANK` when missing; unused in unsorted lists).
pub(crate) trait NodeItem: Copy + Send + Sync {
    /// Whether every item of this type weighs exactly 1 (so no weight is stored).
    const UNIT: bool;
    fn id(&self) -> usize;
    fn cls(&self) -> usize;
    fn w(&self) -> f64;
    fn rank(&self) -> u32;
    fn with_rank(self, rank: u32) -> Self;
    /// The item with its weight multiplied by `f` (never called on unit items).
    fn scaled(self, f: f64) -> Self;
}

/// An item of weight 1, for data without missing values or weights (they stay 1 throughout):
/// row id (24 bits) and class (8 bits) packed, and the rank.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UnitItem {
    id_cls: u32,
    rank: u32,
}

impl UnitItem {
    /// Largest row count and class count a `UnitItem` can hold.
    pub const MAX_ROWS: usize = 1 << 24;
    pub const MAX_CLASSES: usize = 1 << 8;

    pub fn new(id: usize, cls: usize) -> Self {
        debug_assert!(id < Self::MAX_ROWS && cls < Self::MAX_CLASSES);
        Self {
            id_cls: ((id as u32) << 8) | cls as u32,
            rank: 0,
        }
    }
}

impl NodeItem for UnitItem {
    const UNIT: bool = true;
    #[inline]
    fn id(&self) -> usize {
        (self.id_cls >> 8) as usize
    }
    #[inline]
    fn cls(&self) -> usize {
        (self.id_cls & 0xff) as usize
    }
    #[inline]
    fn w(&self) -> f64 {
        1.0
    }
    #[inline]
    fn rank(&self) -> u32 {
        self.rank
    }
    #[inline]
    fn with_rank(self, rank: u32) -> Self {
        Self { rank, ..self }
    }
    #[inline]
    fn scaled(self, _f: f64) -> Self {
        self
    }
}

/// A weighted item (any data).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WeightedItem {
    pub w: f64,
    pub id: u32,
    pub cls: u32,
    pub rank: u32,
}

impl NodeItem for WeightedItem {
    const UNIT: bool = false;
    #[inline]
    fn id(&self) -> usize {
        self.id as usize
    }
    #[inline]
    fn cls(&self) -> usize {
        self.cls as usize
    }
    #[inline]
    fn w(&self) -> f64 {
        self.w
    }
    #[inline]
    fn rank(&self) -> u32 {
        self.rank
    }
    #[inline]
    fn with_rank(self, rank: u32) -> Self {
        Self { rank, ..self }
    }
    #[inline]
    fn scaled(self, f: f64) -> Self {
        Self {
            w: self.w * f,
            ..self
        }
    }
}

/// `weka.classifiers.trees.j48.Distribution`: weights per bag and class.
#[derive(Debug, Clone)]
pub(crate) struct Dist {
    pub nc: usize,
    /// Row-major bags × classes.
    pub pcpb: Vec<f64>,
    pub per_bag: Vec<f64>,
    pub per_class: Vec<f64>,
    pub total: f64,
}

impl Dist {
    pub fn new(nb: usize, nc: usize) -> Self {
        Self {
            nc,
            pcpb: vec![0.0; nb * nc],
            per_bag: vec![0.0; nb],
            per_class: vec![0.0; nc],
            total: 0.0,
        }
    }

    pub fn num_bags(&self) -> usize {
        self.per_bag.len()
    }

    #[inline]
    pub fn add(&mut self, bag: usize, cls: usize, w: f64) {
        self.pcpb[bag * self.nc + cls] += w;
        self.per_bag[bag] += w;
        self.per_class[cls] += w;
        self.total += w;
    }

    #[inline]
    pub fn at(&self, bag: usize, cls: usize) -> f64 {
        self.pcpb[bag * self.nc + cls]
    }

    /// `Distribution.check(minNoObj)`: at least two bags with weight >= m.
    pub fn check(&self, m: f64) -> bool {
        self.per_bag.iter().filter(|&&b| gr_or_eq(b, m)).count() > 1
    }

    /// `maxClass()`: first class whose weight beats the running maximum (from 0) by EPS.
    pub fn max_class(&self) -> usize {
        max_index_fuzzy(&self.per_class)
    }

    /// `maxClass(bag)`.
    pub fn max_class_in(&self, bag: usize) -> usize {
        if gr(self.per_bag[bag], 0.0) {
            max_index_fuzzy(&self.pcpb[bag * self.nc..(bag + 1) * self.nc])
        } else {
            self.max_class()
        }
    }

    /// `numIncorrect()`.
    pub fn num_incorrect(&self) -> f64 {
        self.total - self.per_class[self.max_class()]
    }

    /// `numIncorrect(bag)`.
    pub fn num_incorrect_in(&self, bag: usize) -> f64 {
        self.per_bag[bag] - self.at(bag, self.max_class_in(bag))
    }

    /// `new Distribution(toMerge, index)`: bag 0 = bag `index`, bag 1 = everything else.
    fn binary_of(&self, index: usize) -> Dist {
        let nc = self.nc;
        let mut pcpb = vec![0.0; 2 * nc];
        for c in 0..nc {
            pcpb[c] = self.at(index, c);
            pcpb[nc + c] = self.per_class[c] - pcpb[c];
        }
        Dist {
            nc,
            pcpb,
            per_bag: vec![self.per_bag[index], self.total - self.per_bag[index]],
            per_class: self.per_class.clone(),
            total: self.total,
        }
    }
}

/// Index of the first element beating the running maximum (starting at 0) by more than EPS.
pub(crate) fn max_index_fuzzy(v: &[f64]) -> usize {
    let mut best = 0.0;
    let mut idx = 0;
    for (i, &x) in v.iter().enumerate() {
        if gr(x, best) {
            best = x;
            idx = i;
        }
    }
    idx
}

/// `x·log2(x)` with Weka's cut-off, evaluated as `x*Math.log(x)/Math.log(2)`; integral weights
/// come from a precomputed table of the same expression.
pub(crate) struct LogTable {
    pub table: Vec<f64>,
    /// `dl[k] = table[k + 1] - table[k]`.
    pub dl: Vec<f64>,
    ln2: f64,
}

impl LogTable {
    pub fn new(max: usize) -> Self {
        let ln2 = 2f64.ln();
        let table = (0..=max)
            .map(|k| {
                let x = k as f64;
                if x < 1e-6 {
                    0.0
                } else {
                    x * x.ln() / ln2
                }
            })
            .collect::<Vec<f64>>();
        let dl = table.windows(2).map(|w| w[1] - w[0]).collect();
        Self { table, dl, ln2 }
    }

    #[inline]
    pub fn l(&self, x: f64) -> f64 {
        if x < 1e-6 {
            return 0.0;
        }
        let k = x as usize;
        if k as f64 == x && k < self.table.len() {
            return self.table[k];
        }
        x * x.ln() / self.ln2
    }

    /// `EntropyBasedSplitCrit.oldEnt`.
    pub fn old_ent(&self, d: &Dist) -> f64 {
        let mut r = 0.0;
        for &c in &d.per_class {
            r += self.l(c);
        }
        self.l(d.total) - r
    }

    /// `newEnt` over explicit bag arrays.
    #[inline]
    fn new_ent(&self, nc: usize, pcpb: &[f64], per_bag: &[f64]) -> f64 {
        let mut r = 0.0;
        for (b, &pb) in per_bag.iter().enumerate() {
            for c in 0..nc {
                r += self.l(pcpb[b * nc + c]);
            }
            r -= self.l(pb);
        }
        -r
    }

    /// `InfoGainSplitCrit.splitCritValue(bags, totalNoInst, oldEnt)` over bag arrays.
    #[inline]
    fn info_gain_raw(
        &self,
        nc: usize,
        pcpb: &[f64],
        per_bag: &[f64],
        bags_total: f64,
        total_no_inst: f64,
        old_ent: f64,
    ) -> f64 {
        let no_unknown = total_no_inst - bags_total;
        let unknown_rate = no_unknown / total_no_inst;
        let mut numerator = old_ent - self.new_ent(nc, pcpb, per_bag);
        numerator *= 1.0 - unknown_rate;
        if eq(numerator, 0.0) {
            return 0.0;
        }
        numerator / bags_total
    }

    fn info_gain(&self, d: &Dist, total_no_inst: f64) -> f64 {
        let old = self.old_ent(d);
        self.info_gain_raw(d.nc, &d.pcpb, &d.per_bag, d.total, total_no_inst, old)
    }

    /// `GainRatioSplitCrit.splitCritValue(bags, totalnoInst, numerator)`.
    fn gain_ratio(&self, d: &Dist, total_no_inst: f64, numerator: f64) -> f64 {
        let mut den = 0.0;
        if gr(d.total, 0.0) {
            let no_unknown = total_no_inst - d.total;
            for &b in &d.per_bag {
                den -= self.l(b);
            }
            den -= self.l(no_unknown);
            den += self.l(total_no_inst);
        }
        if eq(den, 0.0) {
            return 0.0;
        }
        den /= total_no_inst;
        numerator / den
    }
}

/// The test at an internal node.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SplitTest {
    /// Branch 0: `x <= t`, branch 1: `x > t`.
    Numeric { threshold: f64 },
    /// One branch per declared value.
    Multiway,
    /// Branch 0: `x == value`, branch 1: otherwise (`-B`).
    Binary { value: usize },
}

/// A chosen split: its attribute, test and the full distribution (missing values spread).
#[derive(Debug, Clone)]
pub(crate) struct Split {
    pub attr: usize,
    pub test: SplitTest,
    pub dist: Dist,
}

impl Split {
    /// `whichSubset`: the branch of a known value, None when missing.
    #[inline]
    pub fn branch_of(&self, v: f64) -> Option<usize> {
        if v.is_nan() {
            return None;
        }
        Some(match self.test {
            SplitTest::Numeric { threshold } => usize::from(!sm_or_eq(v, threshold)),
            SplitTest::Multiway => v as usize,
            SplitTest::Binary { value } => usize::from(v != value as f64),
        })
    }

    /// `weights(instance)[bag]` for an instance whose value is missing.
    #[inline]
    pub fn missing_fraction(&self, bag: usize) -> f64 {
        self.dist.per_bag[bag] / self.dist.total
    }

    pub fn num_subsets(&self) -> usize {
        self.dist.num_bags()
    }
}

/// The attribute layout the selector needs, fixed for one PART run (`ALL` of part.md).
pub(crate) struct Selector<'a> {
    pub columns: Vec<&'a [f64]>,
    /// Number of nominal values per attribute (0 = numeric); None for the class.
    pub kinds: Vec<Option<usize>>,
    pub nc: usize,
    pub min_obj: f64,
    pub binary: bool,
    /// Sorted distinct known values of each numeric attribute over `ALL`.
    pub all_values: Vec<Vec<f64>>,
    /// The values behind the ranks of each numeric attribute: its distinct known values over
    /// `ALL` in `total_cmp` order (bitwise-distinct, so `-0.0` and `0.0` are two ranks).
    pub rank_values: Vec<Vec<f64>>,
    /// Whether consecutive rank values of each numeric attribute are all more than 1e-5 apart
    /// (in the sweep's own `a + 1e-5 < b` arithmetic): then any two different ranks are a
    /// candidate cut and the sweep compares ranks only.
    pub separated: Vec<bool>,
    pub all_count: usize,
    pub multi_val: bool,
    /// For each numeric attribute kept in sorted lists, which of a node's lists it is.
    pub list_index: Vec<usize>,
    /// Unit data only: the numeric attributes with few distinct values, which have no sorted
    /// list but are counted into a per-node histogram of (rank, class).
    pub dense: DenseAttrs,
    pub logs: LogTable,
    /// Evaluate every cut of the unit sweeps exactly instead of filtering them (tests only:
    /// the rules must not change).
    pub every_cut: bool,
}

/// The histogram-counted numeric attributes of a unit-weight run.
#[derive(Default)]
pub(crate) struct DenseAttrs {
    /// For each attribute, its index among the dense attributes.
    pub index: Vec<Option<usize>>,
    /// One column per dense attribute: `columns[k][row]` is the rank of row's value of dense
    /// attribute k times the number of classes.
    pub columns: Vec<Vec<u16>>,
    /// Total number of histogram cells: each dense attribute's `values * nc` cells
    /// (`rank * nc + class`), in attribute order.
    pub cells: usize,
    /// The dense attributes, in order (dense index k → attribute).
    pub attrs: Vec<usize>,
    /// Histogram buffers of finished nodes, reused by later ones. Nodes are built one at a
    /// time, so the lock is never contended.
    pub pool: std::sync::Mutex<Vec<Vec<u32>>>,
}

/// A node's histogram of the dense attributes (unit data only): counted by its `select`, or
/// derived from its parent's before it; kept while the node's children are built.
pub(crate) struct Hist {
    buf: Vec<u32>,
    counted: bool,
}

impl DenseAttrs {
    /// An uncounted histogram.
    pub fn take(&self) -> Hist {
        let buf = self
            .pool
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .pop()
            .unwrap_or_default();
        Hist {
            buf,
            counted: false,
        }
    }

    /// Hands a histogram's buffer back for reuse.
    pub fn put(&self, hist: Hist) {
        self.pool
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(hist.buf);
    }
}

impl DenseAttrs {
    /// Most distinct values a numeric attribute may have to be counted by histogram.
    pub const MAX_VALUES: usize = 1024;
    /// Most (distinct values × classes) of a histogram-counted attribute (`u16` cells).
    pub const MAX_CELLS: usize = u16::MAX as usize;
}

/// Whether work over `items` items is split into tasks on the rayon pool: only when the pool
/// has another thread and the work is large enough to outweigh handing it over (a node's
/// attributes, a list's partitions and filters).
pub(crate) fn on_pool(items: usize) -> bool {
    items >= 4096 && rayon::current_num_threads() > 1
}

/// What every attribute's candidate of one node reads.
struct NodeInputs<'n, I> {
    lists: &'n [Vec<I>],
    node_dist: &'n Dist,
    node_unit: bool,
    present: &'n [usize],
}

/// The candidate split of one attribute, before choosing.
struct Candidate {
    attr: usize,
    info_gain: f64,
    gain_ratio: f64,
    dist: Dist,
    test: SplitTest,
}

impl<'a> Selector<'a> {
    /// `C45ModelSelection.selectModel` on a node. `lists[list_index[attr]]` is the node's
    /// instance list sorted on numeric attribute `attr`; `lists[0]` doubles as the base list.
    ///
    /// `hist` is the node's histogram: already counted (derived from the parent's) or counted
    /// here; the caller keeps it for the node's children.
    pub fn select<I: NodeItem>(
        &self,
        lists: &[Vec<I>],
        node_dist: &Dist,
        hist: &mut Hist,
    ) -> Option<Split> {
        let base = &lists[0];
        if self.cannot_split(node_dist) {
            return None;
        }
        let present: Vec<usize> = (0..self.nc)
            .filter(|&c| node_dist.per_class[c] != 0.0)
            .collect();
        let node_unit = I::UNIT || base.iter().all(|it| it.w() == 1.0);
        let nodes = NodeInputs {
            lists,
            node_dist,
            node_unit,
            present: &present,
        };
        // Every attribute's candidate is independent of the others' (a histogram-counted one
        // counts into its own region of the histogram), so a large node evaluates them on the
        // pool; the choice below reads them in attribute order either way.
        let counted = hist.counted;
        let mut tasks: Vec<(usize, &mut [u32])> = Vec::with_capacity(self.kinds.len());
        let mut rest: &mut [u32] = &mut [];
        if I::UNIT && !self.dense.attrs.is_empty() {
            hist.buf.resize(self.dense.cells, 0);
            hist.counted = true;
            rest = &mut hist.buf[..];
        }
        for attr in 0..self.kinds.len() {
            let region = match self.dense.index[attr] {
                Some(_) if I::UNIT => {
                    let len = self.rank_values[attr].len() * self.nc;
                    let (region, tail) = std::mem::take(&mut rest).split_at_mut(len);
                    rest = tail;
                    region
                }
                _ => &mut [],
            };
            tasks.push((attr, region));
        }
        let mut candidates: Vec<Option<Candidate>> = if on_pool(base.len()) {
            tasks
                .into_par_iter()
                .map(|(attr, region)| self.candidate(attr, &nodes, region, counted))
                .collect()
        } else {
            tasks
                .into_iter()
                .map(|(attr, region)| self.candidate(attr, &nodes, region, counted))
                .collect()
        };
        let mut avg = 0.0;
        let mut valid = 0usize;
        for (c, kind) in candidates.iter().zip(&self.kinds) {
            if let Some(c) = c {
                let counts = match kind {
                    Some(0) => true,
                    Some(nv) => self.multi_val || sm(*nv as f64, 0.3 * self.all_count as f64),
                    None => false,
                };
                if counts {
                    avg += c.info_gain;
                    valid += 1;
                }
            }
        }
        if valid == 0 {
            return None;
        }
        avg /= valid as f64;
        let mut best: Option<usize> = None;
        let mut min_result = 0.0;
        for (i, c) in candidates.iter().enumerate() {
            if let Some(c) = c {
                if c.info_gain >= avg - 1e-3 && gr(c.gain_ratio, min_result) {
                    best = Some(i);
                    min_result = c.gain_ratio;
                }
            }
        }
        if eq(min_result, 0.0) {
            return None;
        }
        let best = candidates.swap_remove(best?)?;
        let mut split = Split {
            attr: best.attr,
            test: best.test,
            dist: best.dist,
        };
        self.add_unknowns(&mut split, base);
        if let SplitTest::Numeric { threshold } = &mut split.test {
            *threshold = self.relocate(best.attr, *threshold);
        }
        Some(split)
    }

    /// The candidate split of one attribute; `region` is the attribute's part of the
    /// histogram when it is histogram-counted (empty otherwise), to be counted first unless
    /// `counted`.
    fn candidate<I: NodeItem>(
        &self,
        attr: usize,
        node: &NodeInputs<'_, I>,
        region: &mut [u32],
        counted: bool,
    ) -> Option<Candidate> {
        let base = &node.lists[0];
        let total = node.node_dist.total;
        match self.kinds[attr] {
            None => None,
            Some(0) if I::UNIT && self.dense.index[attr].is_some() => {
                if !counted {
                    let k = self.dense.index[attr]?;
                    Self::count_column(&self.dense.columns[k], base, region);
                }
                self.numeric_dense(attr, region, node.node_dist, node.present)
            }
            Some(0) => self.numeric(
                attr,
                &node.lists[self.list_index[attr]],
                node.node_dist,
                node.node_unit,
                node.present,
            ),
            Some(nv) if self.binary => self.binary_nominal(attr, nv, base, total),
            Some(nv) => self.multiway(attr, nv, base, total),
        }
    }

    /// The stop conditions of `selectModel`: too little weight, or a pure node.
    pub fn cannot_split(&self, node_dist: &Dist) -> bool {
        let total = node_dist.total;
        sm(total, 2.0 * self.min_obj) || eq(total, node_dist.per_class[node_dist.max_class()])
    }

    /// `addInstWithUnknown`: spread the instances missing the split attribute over the bags.
    fn add_unknowns<I: NodeItem>(&self, split: &mut Split, base: &[I]) {
        if I::UNIT {
            // Unit items come from data without missing values.
            return;
        }
        let col = self.columns[split.attr];
        let d = &mut split.dist;
        let nb = d.num_bags();
        let probs: Vec<f64> = (0..nb)
            .map(|j| {
                if eq(d.total, 0.0) {
                    1.0 / nb as f64
                } else {
                    d.per_bag[j] / d.total
                }
            })
            .collect();
        for it in base {
            if col[it.id()].is_nan() {
                let c = it.cls();
                d.per_class[c] += it.w();
                d.total += it.w();
                for (j, p) in probs.iter().enumerate() {
                    let nw = p * it.w();
                    d.pcpb[j * d.nc + c] += nw;
                    d.per_bag[j] += nw;
                }
            }
        }
    }

    /// `setSplitPoint(allInstances)`: the largest value in `ALL` not above t (fuzzily).
    fn relocate(&self, attr: usize, t: f64) -> f64 {
        let vals = &self.all_values[attr];
        let idx = vals.partition_point(|&v| sm_or_eq(v, t));
        if idx == 0 {
            -f64::MAX
        } else {
            vals[idx - 1]
        }
    }

    /// `C45Split.handleNumericAttribute` on a list sorted by `attr`, missing values last.
    /// Classes absent from the node are skipped in the entropy sums: they only add `0.0`, so
    /// the result is bit-identical. Unit weights take an integer-count path with the same
    /// arithmetic.
    fn numeric<I: NodeItem>(
        &self,
        attr: usize,
        list: &[I],
        node_dist: &Dist,
        node_unit: bool,
        present: &[usize],
    ) -> Option<Candidate> {
        let sum_of_weights = node_dist.total;
        let nc = self.nc;
        let first_miss = if I::UNIT {
            list.len()
        } else {
            list.partition_point(|it| it.rank() != MISSING_RANK)
        };
        let known_list = &list[..first_miss];
        let mut known = Dist::new(2, nc);
        let mut unit = node_unit;
        if first_miss == list.len() {
            // No missing values: the known distribution is the node's (Weka sums it in its own
            // sort order, so the summation order is arbitrary in any case).
            known.pcpb[nc..].copy_from_slice(&node_dist.per_class);
            known.per_class.copy_from_slice(&node_dist.per_class);
            known.per_bag[1] = node_dist.total;
            known.total = node_dist.total;
        } else {
            for it in known_list {
                known.add(1, it.cls(), it.w());
                unit &= it.w() == 1.0;
            }
        }
        let known_total = known.total;
        let min_split = self.min_split(known_total);
        if sm(first_miss as f64, 2.0 * min_split) {
            return None;
        }
        let default_ent = self.default_ent(&known.per_class, known.total, present);
        let factor = 1.0 - (sum_of_weights - known_total) / sum_of_weights;
        let sweep = Sweep {
            vals: &self.rank_values[attr],
            separated: self.separated[attr],
            present,
            min_split,
            default_ent,
            factor,
            known_total,
            every_cut: self.every_cut,
        };
        let (best_gain, split_index, n_cand, unit_left) =
            if unit && (known_total as usize) < self.logs.table.len() {
                let (g, i, n, left) = sweep.unit(known_list, &known, &self.logs);
                (g, i, n, Some(left))
            } else {
                let (g, i, n) = sweep.weighted(known_list, &known, &self.logs);
                (g, i, n, None)
            };
        let info_gain = mdl_info_gain(best_gain, n_cand, sum_of_weights)?;
        let si = split_index?;
        let vals = &self.rank_values[attr];
        let lo = vals[list[si].rank() as usize];
        let hi = vals[list[si + 1].rank() as usize];
        let threshold = midpoint(lo, hi);
        let dist = match unit_left {
            Some(left) => unit_cut_dist(&known.per_class, &left, si + 1, first_miss),
            None => {
                let mut dist = Dist::new(2, nc);
                for it in &list[..=si] {
                    dist.add(0, it.cls(), it.w());
                }
                for it in &list[si + 1..first_miss] {
                    dist.add(1, it.cls(), it.w());
                }
                dist
            }
        };
        let gain_ratio = self.logs.gain_ratio(&dist, sum_of_weights, info_gain);
        Some(Candidate {
            attr,
            info_gain,
            gain_ratio,
            dist,
            test: SplitTest::Numeric { threshold },
        })
    }

    /// `C45Split`'s minimum bag weight for a numeric split of `known_total` known weight:
    /// 10 % of the average weight per class, at least `-M`, at most 25.
    fn min_split(&self, known_total: f64) -> f64 {
        let min_split = 0.1 * known_total / self.nc as f64;
        if sm_or_eq(min_split, self.min_obj) {
            self.min_obj
        } else if gr(min_split, 25.0) {
            25.0
        } else {
            min_split
        }
    }

    /// `oldEnt` of the known values (classes absent from the node only add `0.0`).
    fn default_ent(&self, per_class: &[f64], total: f64, present: &[usize]) -> f64 {
        let mut old = 0.0;
        for &c in present {
            old += self.logs.l(per_class[c]);
        }
        self.logs.l(total) - old
    }

    /// Whether a child of `n_child` items of a node of `n_parent` unit items should derive its
    /// histogram from the parent's (copy it and take the other children's items out) rather
    /// than count its own items.
    pub fn derive_pays(&self, n_parent: usize, n_child: usize) -> bool {
        let k = self.dense.attrs.len();
        let n_other = n_parent.saturating_sub(n_child);
        k > 0 && n_other * k + n_parent < n_child * k
    }

    /// The histogram of child `j` of a node whose items are `base` and whose histogram is
    /// `parent`: the parent's counts less those of the items routed elsewhere, which equal the
    /// child's own counts exactly (integers).
    pub fn derive_hist<I: NodeItem>(
        &self,
        parent: &Hist,
        base: &[I],
        route: &[u16],
        j: usize,
    ) -> Hist {
        let mut hist = self.dense.take();
        hist.buf.clear();
        hist.buf.extend_from_slice(&parent.buf);
        let j16 = j as u16;
        let others: Vec<I> = base
            .iter()
            .filter(|it| route[it.id()] != j16)
            .copied()
            .collect();
        let mut rest = &mut hist.buf[..];
        for (col, &attr) in self.dense.columns.iter().zip(&self.dense.attrs) {
            let len = self.rank_values[attr].len() * self.nc;
            let (region, tail) = std::mem::take(&mut rest).split_at_mut(len);
            rest = tail;
            for it in &others {
                region[col[it.id()] as usize + it.cls()] -= 1;
            }
        }
        hist.counted = parent.counted;
        hist
    }

    /// Counts a unit node's items into one dense attribute's histogram region (`rank * nc +
    /// class`).
    fn count_column<I: NodeItem>(column: &[u16], base: &[I], region: &mut [u32]) {
        region.fill(0);
        for it in base {
            region[column[it.id()] as usize + it.cls()] += 1;
        }
    }

    /// `numeric` for a dense attribute of unit data (no missing values, weights 1): the same
    /// sweep, cut by cut, over the attribute's ranks present at the node, from the histogram.
    /// The counts at every cut, hence every sum, equal those of the item sweep.
    fn numeric_dense(
        &self,
        attr: usize,
        hist: &[u32],
        node_dist: &Dist,
        present: &[usize],
    ) -> Option<Candidate> {
        let nc = self.nc;
        let vals = &self.rank_values[attr];
        let sum_of_weights = node_dist.total;
        let known_total = node_dist.total;
        let n = known_total as usize;
        let min_split = self.min_split(known_total);
        if sm(n as f64, 2.0 * min_split) {
            return None;
        }
        let table = &self.logs.table;
        if n >= table.len() {
            return None;
        }
        let default_ent = self.default_ent(&node_dist.per_class, known_total, present);
        let factor = 1.0 - (sum_of_weights - known_total) / sum_of_weights;
        let sweep = Sweep {
            vals,
            separated: self.separated[attr],
            present,
            min_split,
            default_ent,
            factor,
            known_total,
            every_cut: self.every_cut,
        };
        let totals: Vec<u32> = present
            .iter()
            .map(|&c| node_dist.per_class[c] as u32)
            .collect();
        let mut scan = UnitScan::new(&sweep, table, n, totals.clone());
        let mut left = vec![0u32; totals.len()];
        let mut n_left = 0usize;
        let mut r_run = scan.exact_r(&left, 0);
        let mut threshold = scan.threshold();
        let mut prev: Option<u32> = None;
        for (rank, row) in hist.chunks_exact(nc).enumerate() {
            let count: u32 = row.iter().sum();
            if count == 0 {
                continue;
            }
            let rank = rank as u32;
            if let Some(pr) = prev {
                if sweep.cut(pr, rank)
                    && gr_or_eq(n_left as f64, min_split)
                    && gr_or_eq((n - n_left) as f64, min_split)
                {
                    scan.n_cand += 1;
                    if r_run > threshold {
                        scan.evaluate(&left, n_left, (pr, rank, n_left));
                        threshold = scan.threshold();
                    }
                }
            }
            // The change of every moved term, then of the two bag terms.
            let mut d = 0.0;
            for ((l, &total), &c) in left.iter_mut().zip(&totals).zip(present) {
                let x = row[c] as usize;
                if x != 0 {
                    let lo = *l as usize;
                    let ro = total as usize - lo;
                    d += (table[lo + x] - table[lo]) + (table[ro - x] - table[ro]);
                    *l += x as u32;
                }
            }
            let m = count as usize;
            r_run += d
                - ((table[n_left + m] - table[n_left])
                    + (table[n - n_left - m] - table[n - n_left]));
            n_left += m;
            prev = Some(rank);
        }
        let (best_gain, best_cut, n_cand, best_left) = scan.finish();
        let info_gain = mdl_info_gain(best_gain, n_cand, sum_of_weights)?;
        let (lo_rank, hi_rank, n_lo) = best_cut?;
        let lo = vals[lo_rank as usize];
        let hi = vals[hi_rank as usize];
        let threshold = midpoint(lo, hi);
        let mut left = vec![0usize; nc];
        for (&c, &l) in present.iter().zip(&best_left) {
            left[c] = l as usize;
        }
        let dist = unit_cut_dist(&node_dist.per_class, &left, n_lo, n);
        let gain_ratio = self.logs.gain_ratio(&dist, sum_of_weights, info_gain);
        Some(Candidate {
            attr,
            info_gain,
            gain_ratio,
            dist,
            test: SplitTest::Numeric { threshold },
        })
    }

    fn known_value_dist<I: NodeItem>(&self, attr: usize, nv: usize, base: &[I]) -> Dist {
        let col = self.columns[attr];
        let mut d = Dist::new(nv, self.nc);
        for it in base {
            let v = col[it.id()];
            if !v.is_nan() {
                d.add(v as usize, it.cls(), it.w());
            }
        }
        d
    }

    /// `C45Split.handleEnumeratedAttribute`.
    fn multiway<I: NodeItem>(
        &self,
        attr: usize,
        nv: usize,
        base: &[I],
        total: f64,
    ) -> Option<Candidate> {
        let dist = self.known_value_dist(attr, nv, base);
        if !dist.check(self.min_obj) {
            return None;
        }
        let info_gain = self.logs.info_gain(&dist, total);
        let gain_ratio = self.logs.gain_ratio(&dist, total, info_gain);
        Some(Candidate {
            attr,
            info_gain,
            gain_ratio,
            dist,
            test: SplitTest::Multiway,
        })
    }

    /// `BinC45Split.handleEnumeratedAttribute`: the best `= v` / `!= v` split.
    fn binary_nominal<I: NodeItem>(
        &self,
        attr: usize,
        nv: usize,
        base: &[I],
        total: f64,
    ) -> Option<Candidate> {
        let full = self.known_value_dist(attr, nv, base);
        let mut found: Option<(f64, f64, usize, Dist)> = None;
        let mut usable = false;
        let mut best_gr = 0.0;
        for i in 0..nv {
            if gr_or_eq(full.per_bag[i], self.min_obj) {
                let second = full.binary_of(i);
                if second.check(self.min_obj) {
                    usable = true;
                    let ig = self.logs.info_gain(&second, total);
                    let grv = self.logs.gain_ratio(&second, total, ig);
                    if i == 0 || gr(grv, best_gr) {
                        best_gr = grv;
                        found = Some((ig, grv, i, second));
                    }
                }
            }
        }
        if !usable {
            return None;
        }
        match found {
            Some((info_gain, gain_ratio, value, dist)) => Some(Candidate {
                attr,
                info_gain,
                gain_ratio,
                dist,
                test: SplitTest::Binary { value },
            }),
            // Weka marks the split usable with gain 0 and never picks it (GR 0).
            None => Some(Candidate {
                attr,
                info_gain: 0.0,
                gain_ratio: 0.0,
                dist: full,
                test: SplitTest::Multiway,
            }),
        }
    }
}

/// The fixed inputs of one numeric sweep over a node's known values.
struct Sweep<'a> {
    /// The attribute's rank values.
    vals: &'a [f64],
    separated: bool,
    present: &'a [usize],
    min_split: f64,
    default_ent: f64,
    factor: f64,
    known_total: f64,
    /// Evaluate every cut exactly (no running-sum filter), for tests that check the filter.
    every_cut: bool,
}

impl Sweep<'_> {
    /// Whether the sweep may cut between consecutive items of ranks `a` <= `b`: their values
    /// are more than 1e-5 apart (`v[p-1] + 1e-5 < v[p]`).
    #[inline]
    fn cut(&self, a: u32, b: u32) -> bool {
        if self.separated {
            a != b
        } else {
            self.vals[a as usize] + 1e-5 < self.vals[b as usize]
        }
    }

    /// The first and last numbers of items `p` left of a cut (of `n`) for which both bags
    /// hold at least `min_split` (`gr_or_eq`, monotone in p); `p_hi < p_lo` when none does.
    fn cut_range(&self, n: usize) -> (usize, usize) {
        let mut p_lo = 1;
        while p_lo < n && !gr_or_eq(p_lo as f64, self.min_split) {
            p_lo += 1;
        }
        let mut p_hi = n.saturating_sub(1);
        while p_hi >= p_lo && !gr_or_eq((n - p_hi) as f64, self.min_split) {
            p_hi -= 1;
        }
        (p_lo, p_hi)
    }

    /// `InfoGainSplitCrit.splitCritValue` from the running sums (newEnt in Weka's order).
    #[inline]
    fn gain_of(&self, new_neg: f64) -> f64 {
        let mut numerator = self.default_ent - (-new_neg);
        numerator *= self.factor;
        if eq(numerator, 0.0) {
            return 0.0;
        }
        numerator / self.known_total
    }

    /// The sweep over weighted items: the items move from the right bag to the left one in
    /// list order, each with Weka's four updates, and every cut is evaluated after the items
    /// before it have moved.
    fn weighted<I: NodeItem>(
        &self,
        list: &[I],
        known: &Dist,
        logs: &LogTable,
    ) -> (f64, Option<usize>, usize) {
        let nc = known.nc;
        let mut left = vec![0.0; nc];
        let mut right = known.pcpb[nc..].to_vec();
        let mut per_bag = [0.0f64, known.per_bag[1]];
        let mut best_gain = 0.0;
        let mut split_index = None;
        let mut n_cand = 0usize;
        for p in 1..list.len() {
            let it = list[p - 1];
            let (c, w) = (it.cls(), it.w());
            per_bag[1] -= w;
            right[c] -= w;
            per_bag[0] += w;
            left[c] += w;
            if self.cut(it.rank(), list[p].rank())
                && gr_or_eq(per_bag[0], self.min_split)
                && gr_or_eq(per_bag[1], self.min_split)
            {
                let mut r = 0.0;
                for &c in self.present {
                    r += logs.l(left[c]);
                }
                r -= logs.l(per_bag[0]);
                for &c in self.present {
                    r += logs.l(right[c]);
                }
                r -= logs.l(per_bag[1]);
                let gain = self.gain_of(r);
                if gr(gain, best_gain) {
                    best_gain = gain;
                    split_index = Some(p - 1);
                }
                n_cand += 1;
            }
        }
        (best_gain, split_index, n_cand)
    }

    /// The same sweep over unit weights with integer counts; `table[k]` is `l(k)`. Also
    /// returns the left bag's class counts at the best cut. Cuts are evaluated as [`UnitScan`]
    /// says.
    fn unit<I: NodeItem>(
        &self,
        list: &[I],
        known: &Dist,
        logs: &LogTable,
    ) -> (f64, Option<usize>, usize, Vec<usize>) {
        let nc = known.nc;
        let n = list.len();
        let (table, dl) = (&logs.table[..], &logs.dl[..]);
        let slot = class_slots(nc, self.present);
        let totals: Vec<u32> = self
            .present
            .iter()
            .map(|&c| known.pcpb[nc + c] as u32)
            .collect();
        let mut scan = UnitScan::new(self, table, n, totals.clone());
        let mut left = vec![0u32; totals.len()];
        let mut r_run = scan.exact_r(&left, 0);
        let mut threshold = scan.threshold();
        // The positions where both bags hold at least `min_split`; no cut lies beyond `p_hi`.
        let (p_lo, p_hi) = self.cut_range(n);
        let (separated, vals) = (self.separated, self.vals);
        for p in 1..=p_hi {
            let it = list[p - 1];
            let i = slot[it.cls()];
            let l = left[i] as usize;
            let r = totals[i] as usize - l;
            r_run += (dl[l] - dl[r - 1]) - (dl[p - 1] - dl[n - p]);
            left[i] += 1;
            if p < p_lo {
                continue;
            }
            let (a, b) = (it.rank(), list[p].rank());
            let cut = if separated {
                a != b
            } else {
                vals[a as usize] + 1e-5 < vals[b as usize]
            };
            if cut {
                scan.n_cand += 1;
                if r_run > threshold {
                    scan.evaluate(&left, p, p - 1);
                    threshold = scan.threshold();
                }
            }
        }
        let (best_gain, split_index, n_cand, best_left) = scan.finish();
        let mut left = vec![0usize; nc];
        for (&c, &l) in self.present.iter().zip(&best_left) {
            left[c] = l as usize;
        }
        (best_gain, split_index, n_cand, left)
    }
}

/// For each class, its index among the node's present classes (0 for absent ones, which no
/// item of the node has).
fn class_slots(nc: usize, present: &[usize]) -> Vec<usize> {
    let mut slot = vec![0usize; nc];
    for (i, &c) in present.iter().enumerate() {
        slot[c] = i;
    }
    slot
}

/// The best cut's gain less the MDL correction for choosing among `n_cand` cuts; None when
/// there was no cut or nothing is gained.
fn mdl_info_gain(best_gain: f64, n_cand: usize, sum_of_weights: f64) -> Option<f64> {
    if n_cand == 0 {
        return None;
    }
    let info_gain = best_gain - (n_cand as f64).ln() / 2f64.ln() / sum_of_weights;
    (!sm_or_eq(info_gain, 0.0)).then_some(info_gain)
}

/// The split point between two consecutive values, `lo` where the midpoint rounds to `hi`.
fn midpoint(lo: f64, hi: f64) -> f64 {
    let threshold = (hi + lo) / 2.0;
    if threshold == hi {
        lo
    } else {
        threshold
    }
}

/// The two-bag distribution of a cut of unit items: `left[c]` of class c's `per_class[c]`
/// items on the left (`n_left` of `n`). Integer counts: sums of 1.0 in any order are these
/// exact values.
fn unit_cut_dist(per_class: &[f64], left: &[usize], n_left: usize, n: usize) -> Dist {
    let nc = per_class.len();
    let mut dist = Dist::new(2, nc);
    for (c, &l) in left.iter().enumerate() {
        let l = l as f64;
        dist.pcpb[c] = l;
        dist.pcpb[nc + c] = per_class[c] - l;
        dist.per_class[c] = per_class[c];
    }
    dist.per_bag = vec![n_left as f64, (n - n_left) as f64];
    dist.total = n as f64;
    dist
}

/// What a unit-weight sweep (item by item or rank by rank) keeps besides its position: the
/// best cut so far and the bound that spares the exact sum at cuts that cannot win.
///
/// `r` (minus newEnt) of a cut is a fixed-order sum of `l(count)` terms, and Weka's choice
/// depends on its exact rounding, so every cut that might become the new best is evaluated
/// exactly, in that order ([`UnitScan::evaluate`]). Between cuts, the sweep keeps a running
/// `r_run` that follows `r` by adding the change of each moved term (`l(L+1) - l(L)` and so
/// on), whose rounding errors add up to at most `err` over a whole sweep. When `r_run <=
/// ceiling - err`, the exact `r` is at most `ceiling`: the cut's gain is below the best by
/// more than rounding (EPS slack dropped, less a margin), `gr(gain, best)` would be false,
/// and the exact sum is not needed. The chosen cut, its gain and the number of candidate cuts
/// are those of evaluating every cut.
struct UnitScan<'s, 'a, T: Copy> {
    sweep: &'s Sweep<'a>,
    table: &'s [f64],
    /// Items at the node.
    n: usize,
    /// Class counts at the node, per present class.
    totals: Vec<u32>,
    /// Bound on `|r_run - r|` over the sweep.
    err: f64,
    /// Whether the bound applies (factor 1: the gain is `(default_ent + r) / known_total`).
    filter: bool,
    margin: f64,
    /// The r below which a cut's gain is at most the best gain.
    ceiling: f64,
    best_gain: f64,
    best: Option<T>,
    best_left: Vec<u32>,
    n_cand: usize,
}

impl<'s, 'a, T: Copy> UnitScan<'s, 'a, T> {
    fn new(sweep: &'s Sweep<'a>, table: &'s [f64], n: usize, totals: Vec<u32>) -> Self {
        let np = totals.len();
        let top = table[n.min(table.len() - 1)];
        let scale = sweep.default_ent.abs() + top * 2.0 + 1.0;
        let margin = 1e-9 * scale + 1e-6;
        Self {
            sweep,
            table,
            n,
            totals,
            // One step changes at most 2·np + 2 terms; each change is rounded (at most `top`
            // in size, as are their partial sums and, doubled, `r_run`), so a step errs by
            // less than EPS·(4·np + 12)·top, and a sweep has at most n steps.
            err: f64::EPSILON * (4.0 * np as f64 + 16.0) * top * n as f64 + 1e-9,
            filter: sweep.factor == 1.0 && !sweep.every_cut,
            margin,
            ceiling: -sweep.default_ent - margin,
            best_gain: 0.0,
            best: None,
            best_left: vec![0; np],
            n_cand: 0,
        }
    }

    /// `r` of the cut with `left` (per present class, `p` items) on its left, in Weka's order:
    /// left counts, minus the left total, right counts, minus the right total.
    fn exact_r(&self, left: &[u32], p: usize) -> f64 {
        let t = self.table;
        let mut r = 0.0;
        for &l in left {
            r += t[l as usize];
        }
        r -= t[p];
        for (&l, &total) in left.iter().zip(&self.totals) {
            r += t[(total - l) as usize];
        }
        r -= t[self.n - p];
        r
    }

    /// The `r_run` at or below which a cut cannot be the new best.
    #[inline]
    fn threshold(&self) -> f64 {
        if self.filter {
            self.ceiling - self.err
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Evaluates a cut exactly and keeps it if it is the new best.
    #[inline(never)]
    fn evaluate(&mut self, left: &[u32], p: usize, tag: T) {
        let r = self.exact_r(left, p);
        let gain = self.sweep.gain_of(r);
        if gr(gain, self.best_gain) {
            self.best_gain = gain;
            self.best = Some(tag);
            self.best_left.copy_from_slice(left);
            self.ceiling = gain * self.sweep.known_total - self.sweep.default_ent - self.margin;
        }
    }

    /// The best gain, its cut's tag, the number of candidate cuts and the left counts there.
    fn finish(self) -> (f64, Option<T>, usize, Vec<u32>) {
        (self.best_gain, self.best, self.n_cand, self.best_left)
    }
}
