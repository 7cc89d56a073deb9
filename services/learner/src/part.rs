//! PART's separate-and-conquer loop over partial C4.5 trees, as Weka 3.6.14's `MakeDecList`,
//! `ClassifierDecList`, `C45PruneableDecList` and `PruneableDecList` do it (part.md §2, §3, §6, §9).

use crate::c45::{
    on_pool, DenseAttrs, Dist, Hist, LogTable, NodeItem, Selector, Split, SplitTest, UnitItem,
    WeightedItem, MISSING_RANK,
};
use crate::dataset::{AttributeKind, Dataset};
use crate::eval::{stratify, test_fold_range, train_fold};
use crate::fuzzy::{eq, gr, gr_or_eq, sm, sm_or_eq};
use crate::jrandom::{randomize, JavaRandom};
use crate::rules::{Condition, Rule, RuleSet, Test, ThresholdFormat};
use crate::stats::add_errs;
use rayon::prelude::*;
use std::borrow::Cow;
use std::cell::RefCell;

/// How partial trees are pruned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pruning {
    /// C4.5's pessimistic subtree replacement with confidence factor `-C` (a Java float).
    Pessimistic {
        /// The confidence factor, 0 < c < 1.
        confidence: f32,
    },
    /// Reduced-error pruning on one of `folds` stratified folds (`-R -N folds -Q seed`).
    ReducedError {
        /// Number of folds; the last is the pruning set.
        folds: u32,
        /// Seed of the `java.util.Random` shuffle.
        seed: i64,
    },
    /// No pruning (`-U`).
    Unpruned,
}

/// PART's options, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartOptions {
    /// `-M`: the minimum number of instances (weight) per branch.
    pub min_obj: u32,
    /// `-C`, `-R`/`-N`/`-Q` or `-U`.
    pub pruning: Pruning,
    /// `-B`: binary splits on nominal attributes.
    pub binary_splits: bool,
}

impl Default for PartOptions {
    fn default() -> Self {
        Self {
            min_obj: 2,
            pruning: Pruning::Pessimistic { confidence: 0.25 },
            binary_splits: false,
        }
    }
}

/// PART's command-line flags before validation, as Weka's `setOptions` receives them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PartFlags {
    /// `-C`.
    pub confidence: Option<f32>,
    /// `-M`.
    pub min_obj: Option<u32>,
    /// `-R`.
    pub reduced_error: bool,
    /// `-N`.
    pub folds: Option<u32>,
    /// `-Q`.
    pub seed: Option<i64>,
    /// `-U`.
    pub unpruned: bool,
    /// `-B`.
    pub binary_splits: bool,
}

/// Invalid option combinations, with Weka's reasons.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum OptionsError {
    /// `-C` with `-R`.
    #[error("-C: setting the confidence factor doesn't make sense for reduced-error pruning (-R)")]
    ConfidenceWithReducedError,
    /// `-C` outside (0, 1).
    #[error("-C {0}: the confidence factor has to be greater than zero and smaller than one")]
    ConfidenceRange(f32),
    /// `-N` without `-R`.
    #[error(
        "-N: setting the number of folds doesn't make sense without reduced-error pruning (-R)"
    )]
    FoldsWithoutReducedError,
    /// `-N` below 2.
    #[error("-N {0}: reduced-error pruning needs at least 2 folds")]
    TooFewFolds(u32),
}

impl PartOptions {
    /// Validates flags as Weka's `PART.setOptions` does (`-U` wins over `-R`).
    pub fn from_flags(flags: &PartFlags) -> Result<Self, OptionsError> {
        if flags.confidence.is_some() && flags.reduced_error {
            return Err(OptionsError::ConfidenceWithReducedError);
        }
        if let Some(c) = flags.confidence {
            if !(c > 0.0 && c < 1.0) {
                return Err(OptionsError::ConfidenceRange(c));
            }
        }
        if flags.folds.is_some() && !flags.reduced_error {
            return Err(OptionsError::FoldsWithoutReducedError);
        }
        let folds = flags.folds.unwrap_or(3);
        if flags.reduced_error && folds < 2 {
            return Err(OptionsError::TooFewFolds(folds));
        }
        let pruning = if flags.unpruned {
            Pruning::Unpruned
        } else if flags.reduced_error {
            Pruning::ReducedError {
                folds,
                seed: flags.seed.unwrap_or(1),
            }
        } else {
            Pruning::Pessimistic {
                confidence: flags.confidence.unwrap_or(0.25),
            }
        };
        Ok(Self {
            min_obj: flags.min_obj.unwrap_or(2),
            pruning,
            binary_splits: flags.binary_splits,
        })
    }
}

/// A node of a partial tree once built. Only the branch leading to the rule is kept.
enum Node {
    Leaf {
        dist: Dist,
        /// REP only: the pruning-set distribution at this node.
        test: Option<Dist>,
    },
    Internal {
        split: Split,
        chosen: usize,
        child: Box<Node>,
    },
}

impl Node {
    fn is_leaf(&self) -> bool {
        matches!(self, Node::Leaf { .. })
    }

    /// `getSizeOfBranch`: minus the weight of the leaf the chosen branches end in.
    fn size(&self) -> f64 {
        match self {
            Node::Leaf { dist, .. } => -dist.total,
            Node::Internal { child, .. } => child.size(),
        }
    }
}

fn class_dist<I: NodeItem>(items: &[I], nc: usize) -> Dist {
    let mut d = Dist::new(1, nc);
    for it in items {
        d.add(0, it.cls(), it.w());
    }
    d
}

fn collapse(d: &Dist) -> Dist {
    Dist {
        nc: d.nc,
        pcpb: d.per_class.clone(),
        per_bag: vec![d.total],
        per_class: d.per_class.clone(),
        total: d.total,
    }
}

/// Route marker of an instance whose split value is missing.
const MISSING: u16 = u16::MAX;

/// `split(data)` restricted to branch `j`: known values go with full weight, missing ones
/// with the branch's fraction when it is positive.
fn partition<I: NodeItem>(list: &[I], split: &Split, route: &[u16], j: usize) -> Vec<I> {
    let j16 = j as u16;
    let mut out = Vec::with_capacity(split.dist.per_bag[j] as usize + 1);
    if I::UNIT {
        // Unit data has no missing values.
        out.extend(list.iter().filter(|it| route[it.id()] == j16));
        return out;
    }
    let p = split.missing_fraction(j);
    let keep_missing = gr(p, 0.0);
    for it in list {
        let r = route[it.id()];
        if r == j16 {
            out.push(*it);
        } else if r == MISSING && keep_missing {
            out.push(it.scaled(p));
        }
    }
    out
}

/// Each of `lists` restricted to branch `j`, on the pool when the lists are long.
fn partition_all<I: NodeItem>(
    lists: &[Vec<I>],
    split: &Split,
    route: &[u16],
    j: usize,
) -> Vec<Vec<I>> {
    if on_pool(lists.first().map_or(0, Vec::len)) {
        lists
            .par_iter()
            .map(|l| partition(l, split, route, j))
            .collect()
    } else {
        lists
            .iter()
            .map(|l| partition(l, split, route, j))
            .collect()
    }
}

/// The class distribution of branch `j` of a split of unit items: the split's own counts of
/// that bag, which are exact integers, so equal to summing the branch's items one by one.
fn bag_dist(split: &Split, j: usize) -> Dist {
    let d = &split.dist;
    let per_class: Vec<f64> = (0..d.nc).map(|c| d.at(j, c)).collect();
    Dist {
        nc: d.nc,
        pcpb: per_class.clone(),
        per_bag: vec![d.per_bag[j]],
        per_class,
        total: d.per_bag[j],
    }
}

struct Learner<'a> {
    sel: Selector<'a>,
    pruning: Pruning,
    min_obj: f64,
    /// Route tables (one per row) of finished nodes, reused by later nodes.
    route_pool: RefCell<Vec<Vec<u16>>>,
}

/// A route table on loan from the learner's pool; it goes back when dropped. Only the rows of
/// the node's items are ever written or read, so a reused table needs no clearing.
struct Route<'p> {
    table: Vec<u16>,
    pool: &'p RefCell<Vec<Vec<u16>>>,
}

impl std::ops::Deref for Route<'_> {
    type Target = [u16];
    fn deref(&self) -> &[u16] {
        &self.table
    }
}

impl Drop for Route<'_> {
    fn drop(&mut self) {
        self.pool.borrow_mut().push(std::mem::take(&mut self.table));
    }
}

impl Learner<'_> {
    /// The branch of every instance at this node (`MISSING` for a missing value), indexed by
    /// row, so that each list is partitioned with one table lookup per item.
    fn routes<I: NodeItem>(&self, split: &Split, base: &[I], prune: Option<&[I]>) -> Route<'_> {
        let col = self.sel.columns[split.attr];
        let mut route = self
            .route_pool
            .borrow_mut()
            .pop()
            .unwrap_or_else(|| vec![u16::MAX - 1; col.len()]);
        for it in base.iter().chain(prune.unwrap_or(&[])) {
            route[it.id()] = match split.branch_of(col[it.id()]) {
                Some(b) => b as u16,
                None => MISSING,
            };
        }
        Route {
            table: route,
            pool: &self.route_pool,
        }
    }

    /// `new Distribution(test, model)`: the pruning set routed through a split.
    fn route<I: NodeItem>(&self, items: &[I], split: &Split) -> Dist {
        let col = self.sel.columns[split.attr];
        let nb = split.num_subsets();
        let mut d = Dist::new(nb, self.sel.nc);
        for it in items {
            let c = it.cls();
            match split.branch_of(col[it.id()]) {
                Some(b) => d.add(b, c, it.w()),
                None => {
                    for j in 0..nb {
                        d.add(j, c, it.w() * split.missing_fraction(j));
                    }
                }
            }
        }
        d
    }

    /// `chooseIndex`: the unexpanded child with the lowest entropy, None when none qualifies.
    fn choose_index(&self, d: &Dist, sons: &[Option<Node>]) -> Option<usize> {
        let mut min = f64::MAX;
        let mut min_index = None;
        for (i, son) in sons.iter().enumerate() {
            if son.is_some() {
                continue;
            }
            let estimated = if sm(d.per_bag[i], self.min_obj) {
                f64::MAX
            } else {
                let mut e = 0.0;
                for c in 0..d.nc {
                    e -= self.sel.logs.l(d.at(i, c));
                }
                e += self.sel.logs.l(d.per_bag[i]);
                e / d.per_bag[i]
            };
            if sm_or_eq(estimated, 0.0) {
                return Some(i);
            }
            if sm(estimated, min) {
                min = estimated;
                min_index = Some(i);
            }
        }
        min_index
    }

    /// `chooseLastIndex`: the built child whose chosen leaf is heaviest, among branches with
    /// at least M weight.
    fn choose_last_index(&self, d: &Dist, sons: &[Option<Node>]) -> usize {
        let mut min = f64::MAX;
        let mut idx = 0;
        for (i, son) in sons.iter().enumerate() {
            if let Some(son) = son {
                if gr_or_eq(d.per_bag[i], self.min_obj) {
                    let est = son.size();
                    if sm(est, min) {
                        min = est;
                        idx = i;
                    }
                }
            }
        }
        idx
    }

    fn leaf_errors_pessimistic(dist: &Dist, cf: f32) -> f64 {
        let e = dist.num_incorrect();
        e + add_errs(dist.total, e, cf)
    }

    /// `pruneEnd`: whether an all-leaf node collapses into a leaf.
    fn should_collapse(
        &self,
        split: &Split,
        node_test: Option<&Dist>,
        sons: &[Option<Node>],
    ) -> bool {
        match self.pruning {
            Pruning::Unpruned => false,
            Pruning::Pessimistic { confidence } => {
                let mut tree = 0.0;
                for (i, son) in sons.iter().enumerate() {
                    if eq(split.dist.per_bag[i], 0.0) {
                        continue;
                    }
                    if let Some(Node::Leaf { dist, .. }) = son {
                        tree += Self::leaf_errors_pessimistic(dist, confidence);
                    }
                }
                let leaf = Self::leaf_errors_pessimistic(&split.dist, confidence);
                sm_or_eq(leaf, tree + 0.1)
            }
            Pruning::ReducedError { .. } => {
                let Some(t) = node_test else { return false };
                let parent_max = split.dist.max_class();
                let mut tree = 0.0;
                for (i, son) in sons.iter().enumerate() {
                    if let Some(Node::Leaf { dist, test }) = son {
                        if eq(dist.total, 0.0) {
                            tree += t.per_bag[i] - t.at(i, parent_max);
                        } else if let Some(st) = test {
                            tree += st.total - st.per_class[dist.max_class()];
                        }
                    }
                }
                let leaf = t.total - t.per_class[parent_max];
                sm_or_eq(leaf, tree)
            }
        }
    }

    /// Builds child `j` of a split. Its base list is partitioned first: when the child cannot
    /// split (too light or pure) it is a leaf and the other lists are never partitioned.
    fn build_child<I: NodeItem>(
        &self,
        lists: &[Vec<I>],
        prune: Option<&[I]>,
        split: &Split,
        route: &[u16],
        j: usize,
        hist: &Hist,
    ) -> Node {
        let nc = self.sel.nc;
        let child_prune = prune.map(|p| partition(p, split, route, j));
        // Unit items: the split's counts are the child's, so a leaf child is never partitioned.
        let (local, child_base) = if I::UNIT {
            (bag_dist(split, j), None)
        } else {
            let base = partition(&lists[0], split, route, j);
            (class_dist(&base, nc), Some(base))
        };
        if self.sel.cannot_split(&local) {
            return Node::Leaf {
                dist: local,
                test: child_prune.as_deref().map(|p| class_dist(p, nc)),
            };
        }
        let child_lists = match child_base {
            Some(base) => {
                let mut l = Vec::with_capacity(lists.len());
                l.push(base);
                l.extend(partition_all(&lists[1..], split, route, j));
                l
            }
            None => partition_all(lists, split, route, j),
        };
        let child_hist = if I::UNIT && self.sel.derive_pays(lists[0].len(), child_lists[0].len()) {
            self.sel.derive_hist(hist, &lists[0], route, j)
        } else {
            self.sel.dense.take()
        };
        self.expand(&child_lists, local, child_prune.as_deref(), child_hist)
    }

    /// `buildDecList`: expand one node of a partial tree.
    fn build<I: NodeItem>(&self, lists: &[Vec<I>], prune: Option<&[I]>, force_leaf: bool) -> Node {
        let nc = self.sel.nc;
        let local = class_dist(&lists[0], nc);
        if force_leaf {
            return Node::Leaf {
                dist: local,
                test: prune.map(|p| class_dist(p, nc)),
            };
        }
        self.expand(lists, local, prune, self.sel.dense.take())
    }

    /// Chooses a split for a node with class distribution `local` and builds its children.
    fn expand<I: NodeItem>(
        &self,
        lists: &[Vec<I>],
        local: Dist,
        prune: Option<&[I]>,
        mut hist: Hist,
    ) -> Node {
        let node = self.expand_with(lists, local, prune, &mut hist);
        self.sel.dense.put(hist);
        node
    }

    /// `expand` with the node's histogram, which it counts (or finds derived) and lends to
    /// the children it builds.
    fn expand_with<I: NodeItem>(
        &self,
        lists: &[Vec<I>],
        local: Dist,
        prune: Option<&[I]>,
        hist: &mut Hist,
    ) -> Node {
        let nc = self.sel.nc;
        let base = &lists[0];
        let Some(split) = self.sel.select(lists, &local, hist) else {
            return Node::Leaf {
                dist: local,
                test: prune.map(|p| class_dist(p, nc)),
            };
        };
        let k = split.num_subsets();
        let node_test = prune.map(|p| self.route(p, &split));
        // Built on first use: a node whose children all end as leaves of unit items never
        // routes its items.
        let route_table = std::cell::OnceCell::new();
        let route = || &route_table.get_or_init(|| self.routes(&split, base, prune))[..];
        let mut sons: Vec<Option<Node>> = (0..k).map(|_| None).collect();
        let mut round = 0;
        loop {
            round += 1;
            match self.choose_index(&split.dist, &sons) {
                None => {
                    for (j, son) in sons.iter_mut().enumerate() {
                        if son.is_none() {
                            let dist = if I::UNIT {
                                bag_dist(&split, j)
                            } else {
                                class_dist(&partition(base, &split, route(), j), nc)
                            };
                            let test =
                                prune.map(|p| class_dist(&partition(p, &split, route(), j), nc));
                            *son = Some(Node::Leaf { dist, test });
                        }
                    }
                    if round < 2 {
                        return Node::Leaf {
                            dist: local,
                            test: node_test.as_ref().map(collapse),
                        };
                    }
                    break;
                }
                Some(ind) => {
                    let son = self.build_child(lists, prune, &split, route(), ind, hist);
                    let leaf = son.is_leaf();
                    sons[ind] = Some(son);
                    if !(round < k && leaf) {
                        break;
                    }
                }
            }
        }
        let all_leaves = sons.iter().all(|s| s.as_ref().is_some_and(Node::is_leaf));
        if all_leaves && self.should_collapse(&split, node_test.as_ref(), &sons) {
            return Node::Leaf {
                dist: collapse(&split.dist),
                test: node_test.as_ref().map(collapse),
            };
        }
        let chosen = self.choose_last_index(&split.dist, &sons);
        match sons[chosen].take() {
            Some(child) => Node::Internal {
                split,
                chosen,
                child: Box::new(child),
            },
            // Unreachable in Weka (it would throw); keep the node as a leaf.
            None => Node::Leaf {
                dist: local,
                test: node_test.as_ref().map(collapse),
            },
        }
    }
}

/// The splits along a rule's path, kept to compute coverage during training.
struct Path<'n> {
    steps: Vec<(&'n Split, usize)>,
    leaf: &'n Dist,
}

fn path_of(node: &Node) -> Path<'_> {
    let mut steps = Vec::new();
    let mut cur = node;
    loop {
        match cur {
            Node::Leaf { dist, .. } => return Path { steps, leaf: dist },
            Node::Internal {
                split,
                chosen,
                child,
            } => {
                steps.push((split, *chosen));
                cur = child;
            }
        }
    }
}

impl Path<'_> {
    /// `ClassifierDecList.weight(instance)`.
    fn coverage(&self, columns: &[&[f64]], id: usize) -> f64 {
        let mut w = 1.0;
        for (split, chosen) in self.steps.iter().rev() {
            match split.branch_of(columns[split.attr][id]) {
                Some(b) if b == *chosen => {}
                Some(_) => return 0.0,
                None => w *= split.missing_fraction(*chosen),
            }
        }
        w
    }

    fn to_rule(&self, data: &Dataset) -> Rule {
        let conditions = self
            .steps
            .iter()
            .map(|(split, chosen)| {
                let test = match split.test {
                    SplitTest::Numeric { threshold } if *chosen == 0 => Test::Le(threshold),
                    SplitTest::Numeric { threshold } => Test::Gt(threshold),
                    SplitTest::Multiway => Test::Eq(*chosen),
                    SplitTest::Binary { value } if *chosen == 0 => Test::Eq(value),
                    SplitTest::Binary { value } => Test::Ne(value),
                };
                Condition {
                    attr: split.attr,
                    name: data.attributes()[split.attr].name.clone(),
                    test,
                    missing_fraction: Some(split.missing_fraction(*chosen)),
                }
            })
            .collect();
        // The label comes from the last split's bag (`dumpLabel`), or the leaf for an empty rule.
        let (label_dist, bag) = match self.steps.last() {
            Some((split, chosen)) => (&split.dist, *chosen),
            None => (self.leaf, 0),
        };
        let class = label_dist.max_class_in(bag);
        Rule {
            conditions,
            class,
            covered: label_dist.per_bag[bag],
            errors: label_dist.num_incorrect_in(bag),
            distribution: Some(self.leaf.per_class.clone()),
        }
    }
}

/// Rank of every row's value of numeric attribute `attr` among `vals` (its distinct known
/// values in `total_cmp` order); `MISSING_RANK` for a missing value.
fn ranks_of(col: &[f64], vals: &[f64]) -> Vec<u32> {
    col.iter()
        .map(|v| {
            if v.is_nan() {
                MISSING_RANK
            } else {
                vals.partition_point(|x| x.total_cmp(v).is_lt()) as u32
            }
        })
        .collect()
}

/// The histogram layout of the dense attributes (empty when there are none).
fn dense_layout(
    data: &Dataset,
    dense: &[usize],
    rank_values: &[Vec<f64>],
    nc: usize,
) -> DenseAttrs {
    let mut index = vec![None; data.attributes().len()];
    let mut cells = 0;
    for (k, &a) in dense.iter().enumerate() {
        index[a] = Some(k);
        cells += rank_values[a].len() * nc;
    }
    let columns = dense
        .iter()
        .map(|&a| {
            ranks_of(data.column(a), &rank_values[a])
                .into_iter()
                .map(|r| (r as usize * nc) as u16)
                .collect()
        })
        .collect();
    DenseAttrs {
        index,
        columns,
        cells,
        attrs: dense.to_vec(),
        pool: std::sync::Mutex::new(Vec::new()),
    }
}

/// The node lists of the root: one per numeric attribute, sorted on it (ties in `items`
/// order, missing values last); just `items` when there is no numeric attribute.
fn sorted_lists<I: NodeItem>(items: Vec<I>, ranks: &[Vec<u32>]) -> Vec<Vec<I>> {
    if ranks.is_empty() {
        return vec![items];
    }
    ranks
        .iter()
        .map(|rank| {
            let mut l: Vec<I> = items.iter().map(|it| it.with_rank(rank[it.id()])).collect();
            l.sort_by_key(|it| it.rank());
            l
        })
        .collect()
}

/// The separate-and-conquer loop (`MakeDecList`) on the grow (and prune) items.
fn make_dec_list<I: NodeItem>(
    learner: &Learner<'_>,
    data: &Dataset,
    mut lists: Vec<Vec<I>>,
    mut prune: Option<Vec<I>>,
) -> Vec<Rule> {
    let columns = &learner.sel.columns;
    let mut rules = Vec::new();
    let mut cov = vec![0.0f64; data.len()];
    while !lists[0].is_empty() {
        let node = learner.build(&lists, prune.as_deref(), false);
        let path = path_of(&node);
        let parallel = on_pool(lists[0].len());
        if parallel {
            let covered: Vec<f64> = lists[0]
                .par_iter()
                .map(|it| path.coverage(columns, it.id()))
                .collect();
            for (it, c) in lists[0].iter().zip(covered) {
                cov[it.id()] = c;
            }
        } else {
            for it in &lists[0] {
                cov[it.id()] = path.coverage(columns, it.id());
            }
        }
        let keep = |it: &mut I| {
            let c = cov[it.id()];
            if sm(c, 1.0) {
                if !I::UNIT {
                    *it = it.scaled(1.0 - c);
                }
                true
            } else {
                false
            }
        };
        if parallel {
            lists.par_iter_mut().for_each(|l| l.retain_mut(keep));
        } else {
            lists.iter_mut().for_each(|l| l.retain_mut(keep));
        }
        if let Some(p) = prune.as_mut() {
            p.retain_mut(|it| {
                let c = path.coverage(columns, it.id());
                if sm(c, 1.0) {
                    if !I::UNIT {
                        *it = it.scaled(1.0 - c);
                    }
                    true
                } else {
                    false
                }
            });
        }
        rules.push(path.to_rule(data));
    }
    rules
}

/// Learns a PART decision list from `data` (its class attribute must be nominal). Instances
/// with a missing class are dropped first, as Weka does.
///
/// The split selection of a large node evaluates its attributes on rayon's global pool (two
/// halves joined), so the build runs on a pool thread. The rules do not depend on the pool's
/// size or scheduling: every attribute's candidate is computed alone, and the choice among
/// them is made afterwards in attribute order.
pub fn learn(data: &Dataset, options: &PartOptions) -> RuleSet {
    rayon::scope(|_| learn_here(data, options, false))
}

/// `learn`; `every_cut` turns off the sweeps' running-sum filter (for the test that checks it
/// changes nothing).
fn learn_here(data: &Dataset, options: &PartOptions, every_cut: bool) -> RuleSet {
    let data: Cow<'_, Dataset> = if (0..data.len()).all(|r| data.class_of(r).is_some()) {
        Cow::Borrowed(data)
    } else {
        Cow::Owned(data.without_missing_class())
    };
    let data = data.as_ref();
    let class_idx = data.class_index();
    let nc = data.num_classes();
    let attrs = data.attributes();
    let kinds: Vec<Option<usize>> = attrs
        .iter()
        .enumerate()
        .map(|(i, a)| {
            if i == class_idx {
                None
            } else {
                Some(match &a.kind {
                    AttributeKind::Numeric => 0,
                    AttributeKind::Nominal { values } => values.len().max(1),
                })
            }
        })
        .collect();
    // One sort per numeric column gives both lists: the values distinct by `==` (0.0 and -0.0
    // are one) and the ranks, distinct by `total_cmp`.
    let (all_values, rank_values): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (0..attrs.len())
        .map(|a| {
            if kinds[a] != Some(0) {
                return (Vec::new(), Vec::new());
            }
            let mut ranks: Vec<f64> = data
                .column(a)
                .iter()
                .copied()
                .filter(|x| !x.is_nan())
                .collect();
            ranks.sort_by(f64::total_cmp);
            ranks.dedup_by(|x, y| x.total_cmp(y).is_eq());
            let mut values = ranks.clone();
            values.dedup();
            (values, ranks)
        })
        .unzip();
    let separated: Vec<bool> = rank_values
        .iter()
        .map(|v| v.windows(2).all(|w| w[0] + 1e-5 < w[1]))
        .collect();
    let n = data.len();
    // Without weights and missing values every weight stays 1 (coverage is 0 or 1, no item is
    // split over branches), so the compact unit items and the dense histograms apply.
    let unit = n < UnitItem::MAX_ROWS.min(10_000_000)
        && nc <= UnitItem::MAX_CLASSES
        && data.weights().iter().all(|&w| w == 1.0)
        && (0..attrs.len())
            .filter(|&a| a != class_idx)
            .all(|a| data.column(a).iter().all(|v| !v.is_nan()));
    let numeric: Vec<usize> = (0..attrs.len()).filter(|&i| kinds[i] == Some(0)).collect();
    let (dense_attrs, sorted_attrs): (Vec<usize>, Vec<usize>) = numeric.iter().partition(|&&a| {
        let values = rank_values[a].len();
        unit && values <= DenseAttrs::MAX_VALUES && values * nc <= DenseAttrs::MAX_CELLS
    });
    let mut list_index = vec![0; attrs.len()];
    for (k, &a) in sorted_attrs.iter().enumerate() {
        list_index[a] = k;
    }
    let (grow_ids, prune_ids): (Vec<usize>, Option<Vec<usize>>) = match options.pruning {
        Pruning::ReducedError { folds, seed } => {
            let mut rnd = JavaRandom::new(seed);
            let mut order: Vec<usize> = (0..n).collect();
            randomize(&mut order, &mut rnd);
            stratify(&mut order, folds as usize, |r| data.class_of(r));
            let k = folds as usize;
            let grow = train_fold(&order, k, k - 1, &mut rnd);
            let prune = order[test_fold_range(order.len(), k, k - 1)].to_vec();
            (grow, Some(prune))
        }
        _ => ((0..n).collect(), None),
    };
    // Unit data is renumbered so that row ids follow the first sorted list: the node base
    // lists (subsets of it, in order) then read every row-indexed table in increasing order.
    // With unit weights every sum is an exact integer, so the order of ties cannot change any
    // result; weighted data keeps its rows as they are.
    let renumbered: Option<Dataset>;
    let (data, grow_ids, prune_ids) = match sorted_attrs.first() {
        Some(&first) if unit => {
            let key = ranks_of(data.column(first), &rank_values[first]);
            let mut grow = grow_ids;
            grow.sort_by_key(|&r| key[r]);
            let mut order = grow;
            let grow_len = order.len();
            if let Some(p) = &prune_ids {
                order.extend(p);
            }
            let n_prune = order.len() - grow_len;
            renumbered = Some(data.subset(&order));
            (
                renumbered.as_ref().unwrap_or(data),
                (0..grow_len).collect::<Vec<usize>>(),
                prune_ids.map(|_| (grow_len..grow_len + n_prune).collect::<Vec<usize>>()),
            )
        }
        _ => (data, grow_ids, prune_ids),
    };
    let dense = dense_layout(data, &dense_attrs, &rank_values, nc);
    let multi_val = (0..attrs.len())
        .filter(|&i| i != class_idx)
        .all(|i| kinds[i] != Some(0) && !sm(attrs[i].num_values() as f64, 0.3 * n as f64));
    let total_weight: f64 = data.weights().iter().sum();
    let columns: Vec<&[f64]> = (0..attrs.len()).map(|a| data.column(a)).collect();
    let learner = Learner {
        sel: Selector {
            columns: columns.clone(),
            kinds,
            nc,
            min_obj: f64::from(options.min_obj),
            binary: options.binary_splits,
            all_values,
            rank_values,
            separated,
            all_count: n,
            multi_val,
            list_index,
            dense,
            logs: LogTable::new(total_weight.clamp(0.0, 1e7) as usize + 1),
            every_cut,
        },
        pruning: options.pruning,
        min_obj: f64::from(options.min_obj),
        route_pool: RefCell::new(Vec::new()),
    };

    let ranks: Vec<Vec<u32>> = sorted_attrs
        .iter()
        .map(|&a| ranks_of(data.column(a), &learner.sel.rank_values[a]))
        .collect();
    let cls_of = |r: usize| data.value(r, class_idx) as usize;
    let rules = if unit {
        let item = |r: usize| UnitItem::new(r, cls_of(r));
        let lists = sorted_lists(grow_ids.iter().map(|&r| item(r)).collect(), &ranks);
        let prune = prune_ids.map(|ids| ids.iter().map(|&r| item(r)).collect());
        make_dec_list(&learner, data, lists, prune)
    } else {
        let item = |r: usize| WeightedItem {
            w: data.weight(r),
            id: r as u32,
            cls: cls_of(r) as u32,
            rank: 0,
        };
        let lists = sorted_lists(grow_ids.iter().map(|&r| item(r)).collect(), &ranks);
        let prune = prune_ids.map(|ids| ids.iter().map(|&r| item(r)).collect());
        make_dec_list(&learner, data, lists, prune)
    };
    RuleSet {
        relation: data.relation.clone(),
        attributes: attrs.to_vec(),
        class_index: class_idx,
        rules,
        threshold_format: if options.binary_splits {
            ThresholdFormat::JavaDouble
        } else {
            ThresholdFormat::Weka6
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Attribute;
    use proptest::prelude::*;

    /// Unit data (no weights, no missing values) over 4,100–4,600 rows (so the root's
    /// attributes are pool tasks): `fine` has up to 4,000 distinct values, so it is swept from
    /// a sorted list; `coarse` has 40 and goes to the histogram; `colour` is nominal. The class
    /// depends on them, with noise.
    fn unit_dataset() -> impl Strategy<Value = Dataset> {
        let row = (0u16..4000, 0u8..40, 0u8..3, 0u8..8, 0u8..4);
        proptest::collection::vec(row, 4100..4600).prop_map(|rows| {
            let attrs = vec![
                Attribute::numeric("fine"),
                Attribute::numeric("coarse"),
                Attribute::nominal("colour", &["red", "green", "blue"]),
                Attribute::nominal("class", &["a", "b", "c", "d"]),
            ];
            let mut d = Dataset::new("unit", attrs).expect("valid header");
            for (fine, coarse, colour, noise, flip) in rows {
                let (f, c) = (f64::from(fine) * 0.01, f64::from(coarse) * 0.5);
                let mut class = if f > 20.0 {
                    0.0
                } else if c > 9.5 {
                    1.0
                } else {
                    2.0
                };
                if colour == 2 && f < 5.0 {
                    class = 3.0;
                }
                if noise == 0 {
                    class = f64::from(flip);
                }
                d.push(&[f, c, f64::from(colour), class], 1.0)
                    .expect("row fits the header");
            }
            d
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6))]

        /// The running-sum filter and the pool change nothing: evaluating every cut exactly,
        /// and building on one thread or two, give the same rules.
        #[test]
        fn prop_filter_and_pool_leave_the_rules_unchanged(d in unit_dataset(), m in 2u32..6) {
            let options = PartOptions { min_obj: m, ..PartOptions::default() };
            let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool");
            let filtered = pool(1).install(|| learn_here(&d, &options, false));
            let every_cut = pool(1).install(|| learn_here(&d, &options, true));
            let two = pool(2).install(|| learn(&d, &options));
            prop_assert!(filtered.rules.len() > 1);
            prop_assert_eq!(filtered.to_weka_text(), every_cut.to_weka_text());
            prop_assert_eq!(filtered.to_weka_text(), two.to_weka_text());
        }
    }
}
