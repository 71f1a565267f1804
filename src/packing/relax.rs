//! Soft-sphere relaxation in a triply periodic box: harmonic repulsion between overlapping
//! spheres, energy minimised with FIRE (Bitzek et al. 2006), pairs from a Verlet list built
//! on a cell grid. Lengths are in units of the mean grain diameter, stiffness and masses 1.

/// Skin of the Verlet list [mean diameters].
const SKIN: f64 = 0.3;

/// FIRE parameters (Bitzek et al. 2006, the usual values).
const DT_START: f64 = 0.1;
const DT_MAX: f64 = 0.6;
const N_MIN: u32 = 5;
const F_INC: f64 = 1.1;
const F_DEC: f64 = 0.5;
const ALPHA_START: f64 = 0.1;
const F_ALPHA: f64 = 0.99;

/// Result of one relaxation.
#[derive(Debug, Clone, Copy)]
pub(super) struct Relaxation {
    /// Whether the rms force fell below the tolerance.
    pub converged: bool,
    /// Mean over overlapping pairs of overlap / (a_i + a_j).
    pub mean_overlap: f64,
    /// Number of overlapping pairs.
    pub contacts: usize,
}

/// The spheres, their dynamics state and the neighbour structures (no allocation per step).
pub(super) struct SoftSpheres {
    /// Centre (x, y, z), wrapped into the box at every list build, and base radius (the
    /// fourth entry): a partner's data in one aligned 32-byte load in the force loop.
    pub pos: Vec<[f64; 4]>,
    vel: Vec<[f64; 3]>,
    force: Vec<[f64; 3]>,
    /// Radius at scale 1 (final radius / mean diameter); the radius at scale s is s * this.
    pub base_radius: Vec<f64>,
    pub box_len: [f64; 3],
    max_base_radius: f64,
    /// Verlet list in compressed rows (each unordered pair once): partners of i are
    /// `partners[partner_start[i]..partner_start[i + 1]]`.
    partner_start: Vec<u32>,
    partners: Vec<u32>,
    pairs: Vec<[u32; 2]>,
    pos_at_build: Vec<[f64; 4]>,
    scale_at_build: f64,
    list_valid: bool,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
    /// Slot of sphere i in `cell_items`.
    slot_of: Vec<u32>,
    /// Centre and base radius of `cell_items[k]` at slot k: the candidates of a cell are read
    /// contiguously, not gathered.
    cell_sorted: Vec<[f64; 4]>,
}

/// Minimum image of a separation, valid for |d| < 1.5 len: positions are wrapped at every
/// list build and move less than the skin between builds.
#[inline]
fn min_image(d: f64, len: f64) -> f64 {
    if d > 0.5 * len {
        d - len
    } else if d < -0.5 * len {
        d + len
    } else {
        d
    }
}

#[inline]
fn wrap(x: f64, len: f64) -> f64 {
    let u = x - len * (x / len).floor();
    if u >= len {
        0.0
    } else {
        u
    }
}

impl SoftSpheres {
    pub fn new(pos: Vec<[f64; 3]>, base_radius: Vec<f64>, box_len: [f64; 3]) -> Self {
        let n = pos.len();
        let max_base_radius = base_radius.iter().fold(0.0_f64, |m, &r| m.max(r));
        let pos: Vec<[f64; 4]> = pos.iter().zip(&base_radius).map(|(p, &r)| [p[0], p[1], p[2], r]).collect();
        Self {
            vel: vec![[0.0; 3]; n],
            force: vec![[0.0; 3]; n],
            pos_at_build: pos.clone(),
            pos,
            base_radius,
            box_len,
            max_base_radius,
            partner_start: Vec::new(),
            partners: Vec::new(),
            pairs: Vec::new(),
            scale_at_build: 0.0,
            list_valid: false,
            cell_start: Vec::new(),
            cell_items: Vec::new(),
            cell_of: Vec::new(),
            slot_of: Vec::new(),
            cell_sorted: Vec::new(),
        }
    }

    /// Centres wrapped into [0, L) per axis.
    pub fn wrapped(&self, i: usize) -> [f64; 3] {
        let p = self.pos[i];
        [wrap(p[0], self.box_len[0]), wrap(p[1], self.box_len[1]), wrap(p[2], self.box_len[2])]
    }

    /// Fills `out` with the pairs (each once, grouped by first index in increasing order) whose
    /// min-image centre distance is below `factor * s (b_i + b_j) + extra`, using a cell grid
    /// (cells at least that large).
    pub(crate) fn collect_pairs(&mut self, scale: f64, factor: f64, extra: f64, out: &mut Vec<[u32; 2]>) {
        out.clear();
        let n = self.pos.len();
        for i in 0..n {
            let u = self.wrapped(i);
            self.pos[i][..3].copy_from_slice(&u);
        }
        let cutoff = 2.0 * factor * scale * self.max_base_radius + extra;
        let mut nc = [1usize; 3];
        let mut cell_size = [0.0; 3];
        for k in 0..3 {
            nc[k] = ((self.box_len[k] / cutoff).floor() as usize).max(1);
            cell_size[k] = self.box_len[k] / nc[k] as f64;
        }
        let n_cells = nc[0] * nc[1] * nc[2];
        // Counting sort of the particles by cell, stable in particle index.
        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for i in 0..n {
            let u = self.wrapped(i);
            let c: [usize; 3] = std::array::from_fn(|k| ((u[k] / cell_size[k]) as usize).min(nc[k] - 1));
            let idx = (c[0] * nc[1] + c[1]) * nc[2] + c[2];
            self.cell_of.push(idx as u32);
            self.cell_start[idx + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        self.slot_of.clear();
        self.slot_of.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..n_cells].to_vec();
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.cell_items[fill[c] as usize] = i as u32;
            self.slot_of[i] = fill[c];
            fill[c] += 1;
        }
        let pos = &self.pos;
        self.cell_sorted.clear();
        self.cell_sorted.extend(self.cell_items.iter().map(|&i| pos[i as usize]));
        // Distinct neighbour offsets per axis (fewer than 3 cells: no duplicates).
        let offsets = |m: usize| -> &'static [isize] {
            match m {
                1 => &[0],
                2 => &[0, 1],
                _ => &[-1, 0, 1],
            }
        };
        // With at least 3 cells per axis, each unordered pair is met once by visiting the home
        // cell (j > i) and the 13 "forward" neighbour cells; otherwise every distinct
        // neighbour cell is visited and j > i selects the pair once.
        let half_shell = nc.iter().all(|&m| m >= 3);
        let mut row: Vec<u32> = Vec::new();
        // The slot ranges to search around i, and whether j > i must be tested in each.
        let mut cells = [(0usize, 0usize, false); 27];
        let box_len = self.box_len;
        let reach_factor = factor * scale;
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            let cz = c % nc[2];
            let cy = (c / nc[2]) % nc[1];
            let cx = c / (nc[1] * nc[2]);
            let mut n_cells_around = 0;
            let mut candidates = 0;
            for &ox in offsets(nc[0]) {
                let x = (cx as isize + ox).rem_euclid(nc[0] as isize) as usize;
                for &oy in offsets(nc[1]) {
                    let y = (cy as isize + oy).rem_euclid(nc[1] as isize) as usize;
                    for &oz in offsets(nc[2]) {
                        if half_shell && (ox, oy, oz) < (0, 0, 0) {
                            continue;
                        }
                        let z = (cz as isize + oz).rem_euclid(nc[2] as isize) as usize;
                        let cell = (x * nc[1] + y) * nc[2] + z;
                        let (mut a, b) = (self.cell_start[cell] as usize, self.cell_start[cell + 1] as usize);
                        // Pairs in this cell need j > i unless it is a forward half-shell cell.
                        // In the half shell's home cell those are the slots after i's (a cell's
                        // slots are in increasing index): no test.
                        let home = (ox, oy, oz) == (0, 0, 0);
                        if half_shell && home {
                            a = self.slot_of[i] as usize + 1;
                        }
                        cells[n_cells_around] = (a, b, !half_shell);
                        n_cells_around += 1;
                        candidates += b - a;
                    }
                }
            }
            row.clear();
            row.resize(candidates, 0);
            let mut len = 0;
            let pi = self.pos[i];
            let ri = self.base_radius[i];
            let within = |q: &[f64; 4]| {
                let d: [f64; 3] = std::array::from_fn(|k| min_image(q[k] - pi[k], box_len[k]));
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                // factor * scale * (r_i + r_j) + extra, factor * scale taken first: the packing's bits
                // depend on the order of the products.
                let reach = reach_factor * (ri + q[3]) + extra;
                r2 < reach * reach
            };
            for &(a, b, need_greater) in &cells[..n_cells_around] {
                let slots = self.cell_items[a..b].iter().zip(&self.cell_sorted[a..b]);
                // Branch-free append: write always, keep if within reach.
                if need_greater {
                    for (&j, q) in slots {
                        row[len] = j;
                        len += usize::from(within(q) && j as usize > i);
                    }
                } else {
                    for (&j, q) in slots {
                        row[len] = j;
                        len += usize::from(within(q));
                    }
                }
            }
            out.extend(row[..len].iter().map(|&j| [i as u32, j]));
        }
    }

    fn ensure_list(&mut self, scale: f64) {
        if self.list_valid {
            // Two centres approach by at most the sum of the two largest displacements.
            let (mut first, mut second) = (0.0_f64, 0.0_f64);
            for (p, q) in self.pos.iter().zip(&self.pos_at_build) {
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if d2 > second {
                    second = d2.min(first);
                    first = d2.max(first);
                }
            }
            let growth = 2.0 * (scale - self.scale_at_build).max(0.0) * self.max_base_radius;
            if first.sqrt() + second.sqrt() + growth < SKIN {
                return;
            }
        }
        let mut pairs = std::mem::take(&mut self.pairs);
        self.collect_pairs(scale, 1.0, SKIN, &mut pairs);
        // Pairs come out grouped by i in increasing order: compress them into rows.
        self.partner_start.clear();
        self.partner_start.resize(self.pos.len() + 1, 0);
        self.partners.clear();
        for &[i, j] in &pairs {
            self.partner_start[i as usize + 1] += 1;
            self.partners.push(j);
        }
        for i in 0..self.pos.len() {
            self.partner_start[i + 1] += self.partner_start[i];
        }
        self.pairs = pairs;
        self.pos_at_build.copy_from_slice(&self.pos);
        self.scale_at_build = scale;
        self.list_valid = true;
    }

    /// Harmonic repulsive forces at scale s.
    fn compute_forces(&mut self, scale: f64) {
        // Local slices: the stores into `force` cannot alias the other arrays' pointers, so
        // they are not reloaded through `self` at every pair.
        let box_len = self.box_len;
        let pos = &self.pos[..];
        let base_radius = &self.base_radius[..];
        let partners = &self.partners[..];
        let force = &mut self.force[..];
        force.fill([0.0; 3]);
        for (i, row) in self.partner_start.windows(2).enumerate() {
            let pi = pos[i];
            let ri = scale * base_radius[i];
            // The force on i is summed in registers: no store-load chain through memory.
            let mut fi = [0.0; 3];
            for &j in &partners[row[0] as usize..row[1] as usize] {
                let j = j as usize;
                let pj = pos[j];
                let d: [f64; 3] = std::array::from_fn(|k| min_image(pj[k] - pi[k], box_len[k]));
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                let sum = ri + scale * pj[3];
                // Branch-free: about half the listed pairs touch, at random, so a branch on
                // contact would be mispredicted half the time; non-touching pairs add zeros.
                let r = r2.sqrt().max(1e-12);
                let overlap = (sum - r).max(0.0);
                let k = overlap / r;
                let fj = &mut force[j];
                for c in 0..3 {
                    let f = k * d[c];
                    fi[c] -= f;
                    fj[c] += f;
                }
            }
            for (f, g) in force[i].iter_mut().zip(fi) {
                *f += g;
            }
        }
    }

    /// (Mean of overlap / (a_i + a_j) over touching pairs, number of touching pairs) at scale s.
    fn overlap_statistics(&self, scale: f64) -> (f64, usize) {
        let (mut sum_rel, mut contacts) = (0.0, 0usize);
        for i in 0..self.pos.len() {
            let pi = self.pos[i];
            let (a, b) = (self.partner_start[i] as usize, self.partner_start[i + 1] as usize);
            for &j in &self.partners[a..b] {
                let pj = self.pos[j as usize];
                let d: [f64; 3] = std::array::from_fn(|k| min_image(pj[k] - pi[k], self.box_len[k]));
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let sum = scale * (self.base_radius[i] + self.base_radius[j as usize]);
                if r < sum {
                    sum_rel += (sum - r) / sum;
                    contacts += 1;
                }
            }
        }
        (if contacts > 0 { sum_rel / contacts as f64 } else { 0.0 }, contacts)
    }

    /// FIRE minimisation of the overlap energy at scale s, until the rms force is below
    /// `force_tol` or `max_steps` is reached.
    pub(crate) fn relax(&mut self, scale: f64, force_tol: f64, max_steps: usize) -> Relaxation {
        let n = self.pos.len().max(1) as f64;
        for v in &mut self.vel {
            *v = [0.0; 3];
        }
        let (mut dt, mut alpha, mut n_positive) = (DT_START, ALPHA_START, 0u32);
        let mut steps = 0;
        loop {
            self.ensure_list(scale);
            self.compute_forces(scale);
            let (mut f2, mut v2, mut power) = (0.0, 0.0, 0.0);
            for (f, v) in self.force.iter().zip(&self.vel) {
                for a in 0..3 {
                    f2 += f[a] * f[a];
                    v2 += v[a] * v[a];
                    power += f[a] * v[a];
                }
            }
            let converged = (f2 / n).sqrt() < force_tol;
            if converged || steps >= max_steps {
                let (mean_overlap, contacts) = self.overlap_statistics(scale);
                return Relaxation { converged, mean_overlap, contacts };
            }
            if power > 0.0 {
                let mix = if f2 > 0.0 { alpha * (v2 / f2).sqrt() } else { 0.0 };
                for (v, f) in self.vel.iter_mut().zip(&self.force) {
                    for a in 0..3 {
                        v[a] = (1.0 - alpha) * v[a] + mix * f[a];
                    }
                }
                n_positive += 1;
                if n_positive > N_MIN {
                    dt = (dt * F_INC).min(DT_MAX);
                    alpha *= F_ALPHA;
                }
            } else {
                for v in &mut self.vel {
                    *v = [0.0; 3];
                }
                dt *= F_DEC;
                alpha = ALPHA_START;
                n_positive = 0;
            }
            for ((p, v), f) in self.pos.iter_mut().zip(&mut self.vel).zip(&self.force) {
                for a in 0..3 {
                    v[a] += f[a] * dt;
                    p[a] += v[a] * dt;
                }
            }
            steps += 1;
        }
    }
}
