//! ARAP local/global iterations (Liu et al. 2008) on a chart's layout.
//!
//! # Notation
//!
//! Every face has an isometric 2D copy `x` of its 3D triangle. The half-edge opposite corner
//! `k` runs from corner `k + 1` to corner `k + 2`; its weight is `w_k = ½ cot θ_k`, and its UV
//! difference is `Δu = z_j − z_i + (s_j − s_i) T` (`s` the sheets, `T` the period). The
//! energy of a face with rotation `R` is `Σ_k w_k |Δu_k − R Δx_k|²`, which equals
//! `area · ‖J − R‖²_F` for the face's Jacobian `J` ([`energy_by_jacobians`] checks this).
//!
//! - **Local step**: the best rotation of `S = Σ_k w_k Δu_k Δx_kᵀ` (the one maximising
//!   `tr(Rᵀ S)`) is the rotation by the angle of the vector `(S₀₀ + S₁₁, S₁₀ − S₀₁)`: the
//!   closed form of the 2×2 polar decomposition, with no SVD and no trigonometry. It is a
//!   rotation even when `det S < 0`, where an SVD would need its sign fixed.
//! - **Global step**: the least-squares `z` (and `T`) for fixed rotations, unknown 0 pinned at
//!   the origin. Its matrix, the cotangent Laplacian (with the period row and column), does
//!   not change: it is factored once.
//!
//! Sliver faces (see the parent module) get weight [`SLIVER_WEIGHT`] on each side instead of
//! cotangents and are left out of the energy and the flip check. When the cotangent Laplacian
//! is not positive definite (an edge whose two opposite angles sum to more than π on a mesh far
//! from Delaunay, or layout parts that meet only at a vertex), its factorisation fails; then
//! every weight is raised to at least [`SLIVER_WEIGHT`] ([`Faces::make_weights_positive`])
//! and one unknown of each part that no term ties to the pinned one is pinned where the
//! initial map puts it, which makes it so.

use super::cut::Layout;
use super::init::InitialMap;
use super::linear::{System, Term};
use super::region::Region;
use super::{ChartError, ChartOptions, StopReason};
use glam::{DMat2, DVec2};
use rayon::prelude::*;
use std::time::Instant;

/// The weight of each side of a sliver face, in place of its cotangents.
pub const SLIVER_WEIGHT: f64 = 1e-4;

/// Cotangent weights above this (angles below about 1e-6 rad) are clamped; a face that needs
/// it is a sliver by quality first, so this only guards rounding.
const MAX_COT: f64 = 1e8;

/// What ARAP produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// One UV per unknown of the layout.
    pub uv: Vec<DVec2>,
    /// The period of a periodic layout.
    pub period: Option<DVec2>,
    /// Iterations run.
    pub iterations: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// The energy of the initial map.
    pub initial_energy: f64,
    /// The energy of the returned map.
    pub energy: f64,
    /// Whether the last iterate folded and an earlier one was returned.
    pub fell_back: bool,
    /// Faces with non-positive UV area in the returned map (slivers not counted).
    pub flipped: usize,
    /// The relative residual of the last global solve.
    pub residual: f64,
    /// Seconds to build and factor the global matrix.
    pub factor_seconds: f64,
    /// Seconds per iteration, on average.
    pub iteration_seconds: f64,
}

/// The per-face data of the energy.
pub struct Faces {
    /// The isometric 2D copy of each face.
    pub x: Vec<[DVec2; 3]>,
    /// The weight of the half-edge opposite each corner.
    pub w: Vec<[f64; 3]>,
    /// Whether each face is a sliver.
    pub sliver: Vec<bool>,
    /// The 3D area of each face.
    pub area: Vec<f64>,
}

impl Faces {
    /// The isometric copies and cotangent weights of `region`'s faces.
    pub fn new(region: &Region) -> Faces {
        let n = region.mesh.triangles.len();
        let (mut x, mut w, mut area) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for f in 0..n {
            let [a, b, c] = region.mesh.corners(f);
            let (ab, ac) = (b - a, c - a);
            let l = ab.length();
            let cross = ab.cross(ac).length();
            let x2 = if l > 0.0 {
                DVec2::new(ab.dot(ac) / l, cross / l)
            } else {
                DVec2::ZERO
            };
            let p = [DVec2::ZERO, DVec2::new(l, 0.0), x2];
            x.push(p);
            area.push(0.5 * cross);
            w.push(if region.sliver[f] {
                [SLIVER_WEIGHT; 3]
            } else {
                std::array::from_fn(|k| {
                    let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
                    let cot = u.dot(v) / u.perp_dot(v);
                    0.5 * cot.clamp(-MAX_COT, MAX_COT)
                })
            });
        }
        Faces {
            x,
            w,
            sliver: region.sliver.clone(),
            area,
        }
    }

    /// Every weight at least [`SLIVER_WEIGHT`]: the fallback when the cotangent Laplacian is
    /// not positive definite.
    pub fn make_weights_positive(&mut self) {
        for w in self.w.iter_mut().flatten() {
            *w = w.max(SLIVER_WEIGHT);
        }
    }
}

/// One unknown of each part of the layout that the terms do not tie to unknown 0 (the
/// period, shared by all, ties nothing), by union–find over the `m` vertex unknowns.
fn loose_parts(terms: &[Term], m: usize) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..m).collect();
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    for t in terms {
        let (a, b) = (t.vars[0] as usize, t.vars[1] as usize);
        if a < m && b < m {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    (1..m).filter(|&v| root(&mut parent, v) == v).collect()
}

/// The UV of every corner of face `f`.
pub fn corner_uv(layout: &Layout, uv: &[DVec2], period: DVec2, f: usize) -> [DVec2; 3] {
    std::array::from_fn(|k| {
        let c = 3 * f + k;
        uv[layout.corner_unknown[c] as usize] + layout.corner_sheet[c] as f64 * period
    })
}

/// The rotation by the angle of the vector `(c, s)`, without trigonometry; the identity for
/// the zero vector.
fn rotation(c: f64, s: f64) -> DMat2 {
    let n = c.hypot(s);
    if n > 0.0 {
        DMat2::from_cols_array(&[c / n, s / n, -s / n, c / n])
    } else {
        DMat2::IDENTITY
    }
}

/// The best rotation of each face (local step).
pub fn local_step(faces: &Faces, layout: &Layout, uv: &[DVec2], period: DVec2) -> Vec<DMat2> {
    (0..faces.x.len())
        .into_par_iter()
        .map(|f| {
            let q = corner_uv(layout, uv, period, f);
            let p = &faces.x[f];
            let mut s = [[0.0; 2]; 2];
            for k in 0..3 {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let (du, dx) = (q[j] - q[i], p[j] - p[i]);
                let w = faces.w[f][k];
                s[0][0] += w * du.x * dx.x;
                s[0][1] += w * du.x * dx.y;
                s[1][0] += w * du.y * dx.x;
                s[1][1] += w * du.y * dx.y;
            }
            rotation(s[0][0] + s[1][1], s[1][0] - s[0][1])
        })
        .collect()
}

/// The ARAP energy `Σ_k w_k |Δu_k − R Δx_k|²` over the faces that are not slivers.
pub fn energy(faces: &Faces, layout: &Layout, uv: &[DVec2], period: DVec2, r: &[DMat2]) -> f64 {
    (0..faces.x.len())
        .into_par_iter()
        .filter(|&f| !faces.sliver[f])
        .map(|f| {
            let q = corner_uv(layout, uv, period, f);
            let p = &faces.x[f];
            (0..3)
                .map(|k| {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    faces.w[f][k] * ((q[j] - q[i]) - r[f] * (p[j] - p[i])).length_squared()
                })
                .sum::<f64>()
        })
        .sum()
}

/// The same energy as `Σ area · ‖J − R‖²_F`, with `J` the Jacobian of the face's map from its
/// isometric copy to UV: an independent check of [`energy`].
pub fn energy_by_jacobians(
    faces: &Faces,
    layout: &Layout,
    uv: &[DVec2],
    period: DVec2,
    r: &[DMat2],
) -> f64 {
    (0..faces.x.len())
        .filter(|&f| !faces.sliver[f])
        .map(|f| {
            let q = corner_uv(layout, uv, period, f);
            let p = &faces.x[f];
            let dx = DMat2::from_cols(p[1] - p[0], p[2] - p[0]);
            let du = DMat2::from_cols(q[1] - q[0], q[2] - q[0]);
            let d = du * dx.inverse() - r[f];
            faces.area[f] * (d.x_axis.length_squared() + d.y_axis.length_squared())
        })
        .sum()
}

/// Faces (not slivers) whose UV area is not positive.
pub fn flipped(faces: &Faces, layout: &Layout, uv: &[DVec2], period: DVec2) -> usize {
    (0..faces.x.len())
        .into_par_iter()
        .filter(|&f| {
            let q = corner_uv(layout, uv, period, f);
            !faces.sliver[f] && (q[1] - q[0]).perp_dot(q[2] - q[0]) <= 0.0
        })
        .count()
}

/// The global step's terms: one per half-edge.
fn terms(faces: &Faces, layout: &Layout) -> Vec<Term> {
    let period_var = layout.unknowns() as u32;
    let mut terms = Vec::with_capacity(3 * faces.x.len());
    for f in 0..faces.x.len() {
        for k in 0..3 {
            let (ci, cj) = (3 * f + (k + 1) % 3, 3 * f + (k + 2) % 3);
            let ds = layout.corner_sheet[cj] as i8 - layout.corner_sheet[ci] as i8;
            terms.push(Term::edge(
                layout.corner_unknown[ci],
                layout.corner_unknown[cj],
                ds,
                period_var,
                faces.w[f][k],
            ));
        }
    }
    terms
}

fn targets(faces: &Faces, r: &[DMat2], out: &mut Vec<[f64; 2]>) {
    out.clear();
    for (p, rf) in faces.x.iter().zip(r) {
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let t = *rf * (p[j] - p[i]);
            out.push([t.x, t.y]);
        }
    }
}

/// The global step's terms over `vars` unknowns, which unknowns are pinned (unknown 0, at
/// first), and their factored system.
///
/// Cotangents are negative at obtuse angles; where an edge's two sum below zero (a mesh far
/// from Delaunay: long slivers beside short edges, as CAD exports have), the Laplacian need
/// not be positive definite. When the first factorisation fails, every weight is made positive
/// and one unknown is pinned in every part of the layout that no term ties to the first (parts
/// that meet at a single vertex): then it is.
fn factored(
    faces: &mut Faces,
    layout: &Layout,
    vars: usize,
) -> Result<(Vec<Term>, Vec<bool>, System), ChartError> {
    let mut terms = terms(faces, layout);
    let mut fixed = vec![false; vars];
    fixed[0] = true;
    if let Ok(system) = System::new(vars, &fixed, &terms, "ARAP") {
        return Ok((terms, fixed, system));
    }
    faces.make_weights_positive();
    terms = self::terms(faces, layout);
    for v in loose_parts(&terms, layout.unknowns()) {
        fixed[v] = true;
    }
    let system = System::new(vars, &fixed, &terms, "ARAP")?;
    Ok((terms, fixed, system))
}

/// The initial map moved by −`origin`, with its period, its local step's rotations and its
/// energy.
fn initial_moved(
    faces: &Faces,
    layout: &Layout,
    init: &InitialMap,
    origin: DVec2,
) -> (Vec<DVec2>, DVec2, Vec<DMat2>, f64) {
    let mut u = init.uv.clone();
    u.iter_mut().for_each(|p| *p -= origin);
    let p = init.period.unwrap_or(DVec2::ZERO);
    let r = local_step(faces, layout, &u, p);
    let e = energy(faces, layout, &u, p, &r);
    (u, p, r, e)
}

/// Runs ARAP from `init` on `layout`.
pub fn solve(
    region: &Region,
    layout: &Layout,
    init: &InitialMap,
    options: &ChartOptions,
) -> Result<Outcome, ChartError> {
    let started = Instant::now();
    let mut faces = Faces::new(region);
    let m = layout.unknowns();
    let vars = m + layout.periodic as usize;
    let (terms, fixed, system) = factored(&mut faces, layout, vars)?;
    let factor_seconds = started.elapsed().as_secs_f64();

    // Pin unknown 0 at the origin, where the initial map is moved to start.
    let origin = init.uv[0];
    let (mut uv, mut period, mut r, initial_energy) = initial_moved(&faces, layout, init, origin);
    let area: f64 = faces.area.iter().sum();
    let zero = 1e-20 * area.max(f64::MIN_POSITIVE);
    let mut good =
        (flipped(&faces, layout, &uv, period) == 0).then(|| (uv.clone(), period, initial_energy));
    let mut previous = initial_energy;
    let mut current = initial_energy;
    let mut stop = StopReason::IterationLimit;
    let mut iterations = 0;
    let mut residual = 0.0;
    let mut target = Vec::with_capacity(terms.len());
    // The pinned unknowns stay where the initial map puts them.
    let values: Vec<[f64; 2]> = (0..vars)
        .map(|v| {
            uv.get(v)
                .filter(|_| fixed[v])
                .map_or([0.0; 2], |p| [p.x, p.y])
        })
        .collect();
    let loop_started = Instant::now();
    if initial_energy <= zero {
        stop = StopReason::ZeroEnergy;
    } else {
        for it in 1..=options.max_iterations {
            iterations = it;
            targets(&faces, &r, &mut target);
            let z = system.solve(&terms, &target, &values);
            if it == 1 || it == options.max_iterations {
                residual = system.residual(&terms, &target, &z);
            }
            uv = z[..m].iter().map(|&[x, y]| DVec2::new(x, y)).collect();
            if layout.periodic {
                period = DVec2::new(z[m][0], z[m][1]);
            }
            r = local_step(&faces, layout, &uv, period);
            current = energy(&faces, layout, &uv, period, &r);
            if flipped(&faces, layout, &uv, period) == 0 {
                good = Some((uv.clone(), period, current));
            }
            if current <= zero {
                stop = StopReason::ZeroEnergy;
                break;
            }
            if (previous - current).abs() <= options.tolerance * previous {
                stop = StopReason::Converged;
                break;
            }
            previous = current;
        }
    }
    let iteration_seconds = if iterations > 0 {
        loop_started.elapsed().as_secs_f64() / iterations as f64
    } else {
        0.0
    };

    let final_flips = flipped(&faces, layout, &uv, period);
    let (uv, period, energy, fell_back) = match (final_flips, good) {
        (0, _) => (uv, period, current, false),
        (_, Some((g, p, e))) => (g, p, e, true),
        (_, None) => {
            // Not even the initial map is fold-free: return it as it is, as the least bad.
            let (u, p, _, e) = initial_moved(&faces, layout, init, origin);
            (u, p, e, true)
        }
    };
    let flips = flipped(&faces, layout, &uv, period);
    Ok(Outcome {
        uv,
        period: layout.periodic.then_some(period),
        iterations,
        stop,
        initial_energy,
        energy,
        fell_back,
        flipped: flips,
        residual,
        factor_seconds,
        iteration_seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loose_parts_are_the_parts_not_tied_to_unknown_0() {
        // Unknowns 0–2 form one triangle, 3–5 another that shares none of them (two fans
        // meeting at a vertex, split in the layout); the period (unknown 6) ties nothing.
        let edge = |i, j| Term::edge(i, j, 0, 6, 1.0);
        let mut terms = vec![edge(0, 1), edge(1, 2), edge(2, 0), edge(3, 4), edge(4, 5)];
        terms.push(Term::edge(5, 3, 1, 6, 1.0));
        assert_eq!(loose_parts(&terms, 6), vec![3]);
        terms.push(edge(2, 4));
        assert!(loose_parts(&terms, 6).is_empty());
    }
}
