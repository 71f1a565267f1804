//! The step of the relaxed fixed point and the rules that shorten it.

/// Iterations without a new smallest change after which the relaxation is halved.
const STAGNATION: usize = 8;

/// Smallest relaxation factor of the fixed point.
const MIN_RELAXATION: f64 = 1.0 / 1048576.0;

/// The relaxation r of the fixed point f <- f + r (g - f), g the reaction to the forces f,
/// and its rules: halve r when the change sum |g - f| stops shrinking, that is three growing
/// changes in a row, or no new smallest change in STAGNATION iterations (a two-cycle of a
/// grit at the end of the band, whose entry unloads the others enough to lift the face past
/// it); never below MIN_RELAXATION.
#[derive(Debug, Clone)]
pub(super) struct Relaxation {
    /// r [-].
    factor: f64,
    /// The change of the last iteration [N].
    previous_change: f64,
    /// Iterations in a row whose change did not shrink.
    growing: usize,
    /// The smallest change so far [N].
    best_change: f64,
    /// Iterations since the smallest change.
    since_best: usize,
}

impl Relaxation {
    /// A pass's relaxation, starting at r = `factor`.
    pub fn new(factor: f64) -> Self {
        Self { factor, previous_change: f64::INFINITY, growing: 0, best_change: f64::INFINITY, since_best: 0 }
    }

    /// r [-].
    pub fn factor(&self) -> f64 {
        self.factor
    }

    /// Takes the change of one iteration and halves r by the rules, unless r is already at
    /// most `floor`.
    pub fn observe(&mut self, change: f64, floor: f64) {
        if change < self.best_change {
            self.best_change = change;
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        if change >= self.previous_change {
            self.growing += 1;
        } else {
            self.growing = 0;
        }
        if (self.growing >= 3 || self.since_best >= STAGNATION) && self.factor > floor {
            self.factor = (self.factor * 0.5_f64).max(MIN_RELAXATION);
            self.growing = 0;
            self.since_best = 0;
        }
        self.previous_change = change;
    }

    /// One relaxed step of the forces towards the reaction: f <- f + r (g - f).
    pub fn step(&self, forces: &mut [f64], reaction: &[f64]) {
        for (f, g) in forces.iter_mut().zip(reaction) {
            *f += self.factor * (g - *f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_growing_changes_halve_the_step() {
        let mut r = Relaxation::new(1.0);
        for change in [1.0, 2.0, 3.0] {
            r.observe(change, 0.0);
        }
        assert_eq!(r.factor(), 1.0);
        r.observe(4.0, 0.0);
        assert_eq!(r.factor(), 0.5);
    }

    #[test]
    fn a_stagnating_change_halves_the_step_but_not_below_the_floor() {
        let mut r = Relaxation::new(1.0);
        // Alternating changes: never three growing in a row, no new smallest after the first.
        for k in 0..=STAGNATION {
            r.observe(if k % 2 == 0 { 1.0 } else { 1.5 }, 0.0);
        }
        assert_eq!(r.factor(), 0.5);
        let mut floored = Relaxation::new(0.5);
        for change in [1.0, 2.0, 3.0, 4.0] {
            floored.observe(change, 0.5);
        }
        assert_eq!(floored.factor(), 0.5);
    }
}
