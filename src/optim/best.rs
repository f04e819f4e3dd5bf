//! The best point seen so far.

/// Best position and value seen by a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Best {
    /// Position.
    pub position: Vec<f64>,
    /// Objective value.
    pub fitness: f64,
}

impl Best {
    /// Nothing seen yet.
    pub fn none(dim: usize) -> Self {
        Self {
            position: vec![0.0; dim],
            fitness: f64::INFINITY,
        }
    }

    /// Keeps `x` if it beats the current best (ties keep the older point).
    pub fn consider(&mut self, x: &[f64], f: f64) {
        if f < self.fitness {
            self.fitness = f;
            self.position.clear();
            self.position.extend_from_slice(x);
        }
    }
}
