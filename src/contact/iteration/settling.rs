//! Where relaxed forces that no longer move are a balance of the discontinuous law: on the
//! segment between two alternating reactions, or in the convex hull of the reactions they
//! cycle through.

/// Reactions a recovery pass keeps to test the forces against their convex hull.
const RECENT_REACTIONS: usize = 8;

/// Frank-Wolfe steps of [`hull_distance`].
const HULL_STEPS: usize = 200;

/// A grit whose entry into the band moves the balance past its own entry has no
/// single-valued reaction: the reactions of two neighbouring iterates alternate, and the
/// relaxed forces settle between them. They are balanced (the set-valued reading of the
/// discontinuous law, as at a jump of the face level in the reaction) once they lie, to the
/// tolerance, on the segment between the two reactions, and the relaxed step has become
/// smaller than the tolerance (so that the two iterates are neighbours to it). In a recovery
/// pass, several grits on the edge of the band can make the reactions cycle through more
/// than two states, and the settled forces lie in the hull of the last reactions rather than
/// on a segment.
#[derive(Debug, Clone, Default)]
pub(super) struct Settling {
    /// Whether this is a recovery pass (that also tests the hull).
    recovery: bool,
    /// The previous iteration's reaction.
    previous: Option<Vec<f64>>,
    /// In a recovery pass, the last reactions.
    recent: Vec<Vec<f64>>,
}

impl Settling {
    /// The test of one pass; `recovery` for a pass after one that did not balance.
    pub fn new(recovery: bool) -> Self {
        Self { recovery, previous: None, recent: Vec::new() }
    }

    /// The distance of `forces` from the set-valued balance of the reactions, if they have
    /// settled on it within `bound` [N]: `reaction` is the reaction to `forces`, and
    /// `small_step` whether the relaxed step has become smaller than the tolerance.
    pub fn settled(&mut self, forces: &[f64], reaction: &[f64], small_step: bool, bound: f64) -> Option<f64> {
        if let Some(previous) = &self.previous {
            let gap = segment_distance(forces, previous, reaction);
            if small_step && gap <= bound {
                return Some(gap);
            }
        }
        if self.recovery {
            if self.recent.len() == RECENT_REACTIONS {
                self.recent.remove(0);
            }
            self.recent.push(reaction.to_vec());
            if self.recent.len() == RECENT_REACTIONS && small_step {
                let gap = hull_distance(forces, &self.recent);
                if gap <= bound {
                    return Some(gap);
                }
            }
        }
        None
    }

    /// Keeps the reaction of this iteration for the next one's test.
    pub fn remember(&mut self, reaction: Vec<f64>) {
        self.previous = Some(reaction);
    }
}

/// L1 norm of `x` less its nearest point (Euclidean, by Frank-Wolfe steps on the weights) in
/// the convex hull of `points`: an upper bound of the L1 distance from the hull (0 points: the
/// L1 norm of `x`).
fn hull_distance(x: &[f64], points: &[Vec<f64>]) -> f64 {
    let Some(first) = points.first() else { return x.iter().map(|v| v.abs()).sum() };
    let mut nearest = first.clone();
    for step in 0..HULL_STEPS {
        // The vertex that most lowers |x - nearest|^2 along it.
        let slope =
            |p: &Vec<f64>| p.iter().zip(&nearest).zip(x).map(|((p, q), x)| (p - q) * (q - x)).sum::<f64>();
        let Some(vertex) = points.iter().min_by(|a, b| slope(a).total_cmp(&slope(b))) else { break };
        if slope(vertex) >= 0.0 {
            break;
        }
        let (mut along, mut length) = (0.0, 0.0);
        for ((p, q), x) in vertex.iter().zip(&nearest).zip(x) {
            along += (x - q) * (p - q);
            length += (p - q) * (p - q);
        }
        let t = if length > 0.0 { (along / length).clamp(0.0, 1.0) } else { 0.0 };
        if t == 0.0 && step > 0 {
            break;
        }
        for (q, p) in nearest.iter_mut().zip(vertex) {
            *q += t * (p - *q);
        }
    }
    x.iter().zip(&nearest).map(|(x, q)| (x - q).abs()).sum()
}

/// L1 distance of `x` from the nearest point of the segment [a, b] in the Euclidean sense
/// (an upper bound of the L1 distance from the segment).
fn segment_distance(x: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let (mut along, mut length) = (0.0, 0.0);
    for ((x, a), b) in x.iter().zip(a).zip(b) {
        along += (x - a) * (b - a);
        length += (b - a) * (b - a);
    }
    let t = if length > 0.0 { (along / length).clamp(0.0, 1.0) } else { 0.0 };
    x.iter().zip(a).zip(b).map(|((x, a), b)| (x - (a + t * (b - a))).abs()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forces_between_two_alternating_reactions_have_settled() {
        let mut settling = Settling::new(false);
        assert_eq!(settling.settled(&[0.5, 0.5], &[1.0, 0.0], true, 1e-9), None);
        settling.remember(vec![1.0, 0.0]);
        let gap = settling.settled(&[0.5, 0.5], &[0.0, 1.0], true, 1e-9).expect("on the segment");
        assert!(gap < 1e-15, "{gap}");
        // Not while the relaxed step is still large.
        assert_eq!(settling.settled(&[0.5, 0.5], &[0.0, 1.0], false, 1e-9), None);
    }

    #[test]
    fn a_point_inside_a_triangle_is_in_the_hull_and_one_outside_is_not() {
        let corners = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]];
        assert!(hull_distance(&[0.25, 0.25], &corners) < 1e-9);
        assert!((hull_distance(&[1.0, 1.0], &corners) - 1.0).abs() < 1e-9);
    }
}
