//! The search space, the objective trait and the evaluation budget.
//!
//! Every algorithm spends objective evaluations through [`Evaluator`], which
//! counts them, never exceeds the budget, maps NaN to +inf, and evaluates a
//! batch in parallel (rayon) while keeping results in input order, so the
//! outcome does not depend on the thread count.

use rand::Rng;
use rayon::prelude::*;

use crate::error::{Error, Result};

/// Something to minimise. Implemented for every `Fn(&[f64]) -> f64 + Sync`.
pub trait Objective: Sync {
    /// The objective value at `x` (lower is better). NaN counts as +inf.
    fn evaluate(&self, x: &[f64]) -> f64;

    /// The values at several points, in order, into `out` (as long as
    /// `xs`). An objective made of parts that candidates can share (the
    /// planner's two legs) overrides it to measure a shared part once; the
    /// values must equal [`Objective::evaluate`]'s bit for bit.
    fn evaluate_batch(&self, xs: &[Vec<f64>], out: &mut [f64]) {
        for (x, f) in xs.iter().zip(out) {
            *f = self.evaluate(x);
        }
    }
}

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for F {
    fn evaluate(&self, x: &[f64]) -> f64 {
        self(x)
    }
}

/// Box bounds of the decision vector.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchSpace {
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Consecutive groups of coordinates that interact mostly among
    /// themselves (empty: one group of all), see [`SearchSpace::with_groups`].
    groups: Vec<std::ops::Range<usize>>,
    /// The decision vector is a list of points of this many coordinates
    /// (waypoints: 3), see [`SearchSpace::with_point_dim`].
    point_dim: Option<usize>,
    /// Points worth starting from, see [`SearchSpace::with_starts`].
    starts: Vec<Vec<f64>>,
}

impl SearchSpace {
    /// Bounds `lower[i] < upper[i]`, all finite, at least one dimension.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self> {
        if lower.is_empty() || lower.len() != upper.len() {
            return Err(Error::invalid(
                "bounds",
                format!(
                    "need as many lower as upper bounds, at least one: got {} and {}",
                    lower.len(),
                    upper.len()
                ),
            ));
        }
        for (i, (lo, hi)) in lower.iter().zip(&upper).enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::invalid(
                    format!("bounds[{i}]"),
                    format!("need finite lower < upper, got {lo} .. {hi}"),
                ));
            }
        }
        Ok(Self {
            lower,
            upper,
            groups: Vec::new(),
            point_dim: None,
            starts: Vec::new(),
        })
    }

    /// The same box with its coordinates split into consecutive groups of
    /// the given sizes, which must add up to the dimension: a hint that the
    /// objective is close to a sum of one term per group (the two legs of a
    /// mission, for instance). Cooperative CMA-ES optimises one group at a
    /// time; the other methods ignore it.
    pub fn with_groups(mut self, sizes: &[usize]) -> Result<Self> {
        if sizes.contains(&0) || sizes.iter().sum::<usize>() != self.dim() {
            return Err(Error::invalid(
                "groups",
                format!(
                    "group sizes must be > 0 and add up to the dimension {}, got {sizes:?}",
                    self.dim()
                ),
            ));
        }
        let mut start = 0;
        self.groups = sizes
            .iter()
            .map(|n| {
                start += n;
                start - n..start
            })
            .collect();
        Ok(self)
    }

    /// The same box read as a list of points of `point_dim` coordinates each
    /// (every group holding whole points): cooperative CMA-ES then restarts a
    /// group (once the space's starts are used) with all its points at one
    /// random point of the box.
    pub fn with_point_dim(mut self, point_dim: usize) -> Result<Self> {
        if point_dim == 0 || self.groups().iter().any(|g| g.len() % point_dim != 0) {
            return Err(Error::invalid(
                "point_dim",
                format!(
                    "every group must hold whole points of {point_dim} coordinates; groups {:?}",
                    self.groups()
                ),
            ));
        }
        self.point_dim = Some(point_dim);
        Ok(self)
    }

    /// The same box with points that a problem-specific heuristic thinks
    /// worth starting from (for planning: the routes of a roadmap, see
    /// `planning::roadmap`). Cooperative CMA-ES's restarts take them, in
    /// order, before random points; the paper's methods ignore them. Each
    /// must have the box's dimension and lie inside it.
    pub fn with_starts(mut self, starts: Vec<Vec<f64>>) -> Result<Self> {
        for (k, x) in starts.iter().enumerate() {
            if x.len() != self.dim() {
                return Err(Error::invalid(
                    format!("starts[{k}]"),
                    format!("has {} coordinates, the box {}", x.len(), self.dim()),
                ));
            }
            let inside = x
                .iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (lo, hi))| (lo..=hi).contains(&v));
            if !inside {
                return Err(Error::invalid(
                    format!("starts[{k}]"),
                    "lies outside the box (or is not finite)",
                ));
            }
        }
        self.starts = starts;
        Ok(self)
    }

    /// The points set by [`SearchSpace::with_starts`] (none by default).
    pub fn starts(&self) -> &[Vec<f64>] {
        &self.starts
    }

    /// Coordinates per point, if the vector is a list of points.
    pub fn point_dim(&self) -> Option<usize> {
        self.point_dim
    }

    /// The groups of coordinates: one group of all unless set by [`SearchSpace::with_groups`].
    pub fn groups(&self) -> Vec<std::ops::Range<usize>> {
        if self.groups.is_empty() {
            std::iter::once(0..self.dim()).collect()
        } else {
            self.groups.clone()
        }
    }

    /// The same interval on every one of `dim` dimensions.
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Result<Self> {
        Self::new(vec![lower; dim], vec![upper; dim])
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Clamps `x` into the box, component by component.
    pub fn clamp(&self, x: &mut [f64]) {
        for ((v, lo), hi) in x.iter_mut().zip(&self.lower).zip(&self.upper) {
            *v = if v.is_nan() { 0.5 * (lo + hi) } else { v.clamp(*lo, *hi) };
        }
    }

    /// A uniformly random point of the box.
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(lo, hi)| lo + rng.random::<f64>() * (hi - lo))
            .collect()
    }
}

/// How an evaluator holds its objective: borrowed for the length of a call,
/// or shared, so that a run can outlive the frame that started it (the web
/// app steps a run a few iterations per frame).
pub enum ObjectiveRef<'a, O: ?Sized> {
    /// Borrowed.
    Borrowed(&'a O),
    /// Shared ownership.
    Shared(std::sync::Arc<O>),
}

impl<O: ?Sized> std::ops::Deref for ObjectiveRef<'_, O> {
    type Target = O;
    fn deref(&self) -> &O {
        match self {
            ObjectiveRef::Borrowed(o) => o,
            ObjectiveRef::Shared(o) => o,
        }
    }
}

/// Counts and caps objective evaluations.
pub struct Evaluator<'a, O: ?Sized> {
    objective: ObjectiveRef<'a, O>,
    budget: usize,
    used: usize,
    parallel: bool,
}

impl<'a, O: Objective + ?Sized> Evaluator<'a, O> {
    /// An evaluator that allows `budget` evaluations.
    pub fn new(objective: &'a O, budget: usize, parallel: bool) -> Self {
        Self::with_ref(ObjectiveRef::Borrowed(objective), budget, parallel)
    }

    /// An evaluator on a borrowed or shared objective.
    pub fn with_ref(objective: ObjectiveRef<'a, O>, budget: usize, parallel: bool) -> Self {
        Self {
            objective,
            budget,
            used: 0,
            parallel,
        }
    }

    /// Evaluations spent so far.
    pub fn used(&self) -> usize {
        self.used
    }

    /// Evaluations left.
    pub fn remaining(&self) -> usize {
        self.budget.saturating_sub(self.used)
    }

    /// Evaluates the first `min(xs.len(), remaining)` points, in order.
    pub fn batch(&mut self, xs: &[Vec<f64>]) -> Vec<f64> {
        self.evaluate_batch(xs)
    }

    fn evaluate_batch(&mut self, xs: &[Vec<f64>]) -> Vec<f64> {
        let n = xs.len().min(self.remaining());
        self.used += n;
        let objective: &O = &self.objective;
        let mut out = vec![0.0; n];
        if self.parallel && n > 1 {
            // One contiguous chunk per thread, so a chunk's candidates can share parts.
            let chunk = n.div_ceil(rayon::current_num_threads().max(1));
            out.par_chunks_mut(chunk)
                .zip(xs[..n].par_chunks(chunk))
                .for_each(|(out, xs)| objective.evaluate_batch(xs, out));
        } else {
            objective.evaluate_batch(&xs[..n], &mut out);
        }
        for f in &mut out {
            if f.is_nan() {
                *f = f64::INFINITY;
            }
        }
        out
    }
}

/// What an optimiser engine sees of the evaluator: counted, capped batches.
/// Object-safe, so engines need not be generic over the objective.
pub trait Evaluate {
    /// Evaluates the first `min(xs.len(), remaining)` points, in order (NaN as +inf).
    fn batch(&mut self, xs: &[Vec<f64>]) -> Vec<f64>;
    /// Evaluations spent so far.
    fn used(&self) -> usize;
    /// The whole budget.
    fn budget(&self) -> usize;
}

impl<O: Objective + ?Sized> Evaluate for Evaluator<'_, O> {
    fn batch(&mut self, xs: &[Vec<f64>]) -> Vec<f64> {
        self.evaluate_batch(xs)
    }
    fn used(&self) -> usize {
        self.used
    }
    fn budget(&self) -> usize {
        self.budget
    }
}
