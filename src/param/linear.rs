//! Weighted linear least squares over a chart's unknowns, factored once.
//!
//! A problem is a sum of terms `w (a · z − c)²`, each `a` with at most three non-zero
//! coefficients (two vertex unknowns and the period), and `c` a 2D target (the two UV
//! coordinates share the matrix). Some variables are fixed at given values. The normal
//! equations `Σ w a aᵀ z = Σ w a c` over the free variables are symmetric positive definite
//! when every free variable is tied to a fixed one through terms of positive weight; they are
//! factored once with faer's sparse Cholesky and solved for any targets.

use super::ChartError;
use crate::index::OptIndex;
use faer::prelude::*;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

/// One term `w (a · z − c)²`; `c` is given per solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term {
    /// The variables of `a`'s non-zero coefficients (only the first `len`).
    pub vars: [u32; 3],
    /// Their coefficients.
    pub coef: [f64; 3],
    /// How many entries are used.
    pub len: u8,
    /// The weight, positive.
    pub w: f64,
}

impl Term {
    /// The term `w (z_j − z_i + ds · z_period − c)²`, the period present when `ds != 0`.
    pub fn edge(i: u32, j: u32, ds: i8, period: u32, w: f64) -> Term {
        if ds == 0 {
            Term {
                vars: [j, i, 0],
                coef: [1.0, -1.0, 0.0],
                len: 2,
                w,
            }
        } else {
            Term {
                vars: [j, i, period],
                coef: [1.0, -1.0, ds as f64],
                len: 3,
                w,
            }
        }
    }

    /// The used variables and coefficients.
    pub fn entries(&self) -> impl Iterator<Item = (u32, f64)> + '_ {
        (0..self.len as usize).map(|k| (self.vars[k], self.coef[k]))
    }
}

/// Makes faer (which only this module calls) factor and solve on the calling thread. Its
/// default, rayon-parallel triangular solves for two right-hand sides spend most of their time
/// waking and parking threads: one ARAP iteration on a 100k-face chart took 143 ms with them
/// and 23 ms without, on two cores (the factorisation 0.19 s and 0.13 s). faer reads this
/// from a process-wide setting, so it is set once, to the same value, before any use.
fn sequential_solves() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| faer::set_global_parallelism(faer::Par::Seq));
}

/// A factored least-squares problem.
pub struct System {
    /// Per variable, its row among the free ones; none for a fixed variable.
    row: Vec<OptIndex>,
    rows: usize,
    llt: Llt<usize, f64>,
}

impl System {
    /// Factors the normal equations of `terms` over `vars` variables, of which those with
    /// `fixed[v]` are known.
    pub fn new(
        vars: usize,
        fixed: &[bool],
        terms: &[Term],
        stage: &'static str,
    ) -> Result<System, ChartError> {
        let mut rows = 0u32;
        let row: Vec<OptIndex> = fixed[..vars]
            .iter()
            .map(|&fixed| {
                if fixed {
                    return OptIndex::NONE;
                }
                rows += 1;
                OptIndex::some(rows - 1)
            })
            .collect();
        let rows = rows as usize;
        let mut triplets = Vec::with_capacity(terms.len() * 6);
        for t in terms {
            for (p, a) in t.entries() {
                let Some(rp) = row[p as usize].index() else {
                    continue;
                };
                for (q, b) in t.entries() {
                    if let Some(rq) = row[q as usize].index()
                        && rq <= rp
                    {
                        triplets.push(Triplet::new(rp, rq, t.w * a * b));
                    }
                }
            }
        }
        sequential_solves();
        let failed = |reason: String| ChartError::Solver { stage, reason };
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(rows, rows, &triplets)
            .map_err(|e| failed(format!("{e:?}")))?;
        drop(triplets);
        let llt = matrix
            .sp_cholesky(Side::Lower)
            .map_err(|e| failed(format!("{e:?}")))?;
        Ok(System { row, rows, llt })
    }

    /// The right-hand side `Σ w a (c − a_fixed · z_fixed)` over the free rows.
    fn rhs(&self, terms: &[Term], targets: &[[f64; 2]], values: &[[f64; 2]]) -> Mat<f64> {
        let mut b = Mat::<f64>::zeros(self.rows, 2);
        for (t, c) in terms.iter().zip(targets) {
            let mut c = *c;
            for (v, a) in t.entries() {
                if self.row[v as usize].is_none() {
                    c[0] -= a * values[v as usize][0];
                    c[1] -= a * values[v as usize][1];
                }
            }
            for (v, a) in t.entries() {
                if let Some(r) = self.row[v as usize].index() {
                    b[(r, 0)] += t.w * a * c[0];
                    b[(r, 1)] += t.w * a * c[1];
                }
            }
        }
        b
    }

    /// Minimizes `Σ w (a · z − c)²` with the fixed variables at `values`; returns every
    /// variable (the fixed ones at their values).
    pub fn solve(
        &self,
        terms: &[Term],
        targets: &[[f64; 2]],
        values: &[[f64; 2]],
    ) -> Vec<[f64; 2]> {
        let mut x = self.rhs(terms, targets, values);
        self.llt.solve_in_place(x.as_mut());
        (0..self.row.len())
            .map(|v| match self.row[v].index() {
                None => values[v],
                Some(r) => [x[(r, 0)], x[(r, 1)]],
            })
            .collect()
    }

    /// The relative residual ‖A z − b‖ / ‖b‖ of a solution, with `A` applied term by term
    /// (independently of the factored matrix).
    pub fn residual(&self, terms: &[Term], targets: &[[f64; 2]], solution: &[[f64; 2]]) -> f64 {
        let b = self.rhs(terms, targets, solution);
        let mut ax = Mat::<f64>::zeros(self.rows, 2);
        for t in terms {
            let mut free = [0.0; 2];
            for (v, a) in t.entries() {
                if self.row[v as usize].is_some() {
                    free[0] += a * solution[v as usize][0];
                    free[1] += a * solution[v as usize][1];
                }
            }
            for (v, a) in t.entries() {
                if let Some(r) = self.row[v as usize].index() {
                    ax[(r, 0)] += t.w * a * free[0];
                    ax[(r, 1)] += t.w * a * free[1];
                }
            }
        }
        let (mut num, mut den) = (0.0, 0.0);
        for r in 0..self.rows {
            for k in 0..2 {
                num += (ax[(r, k)] - b[(r, k)]).powi(2);
                den += b[(r, k)].powi(2);
            }
        }
        if den > 0.0 {
            (num / den).sqrt()
        } else {
            num.sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_with_one_end_fixed_solves_exactly_and_the_residual_is_small() {
        // z1 - z0 = 1, z2 - z1 = 2, z2 - z0 = 3 (consistent), z0 fixed at 5.
        let terms = [
            Term::edge(0, 1, 0, 0, 1.0),
            Term::edge(1, 2, 0, 0, 2.0),
            Term::edge(0, 2, 0, 0, 0.5),
        ];
        let targets = [[1.0, -1.0], [2.0, 0.0], [3.0, -1.0]];
        let fixed = [true, false, false];
        let values = [[5.0, 0.0], [0.0; 2], [0.0; 2]];
        let system = System::new(3, &fixed, &terms, "test").expect("factor");
        let z = system.solve(&terms, &targets, &values);
        for (got, want) in z.iter().zip([[5.0, 0.0], [6.0, -1.0], [8.0, -1.0]]) {
            assert!((got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12);
        }
        assert!(system.residual(&terms, &targets, &z) < 1e-12);
        // A wrong solution has a large residual: the check is not vacuous.
        let mut wrong = z.clone();
        wrong[2][0] += 1.0;
        assert!(system.residual(&terms, &targets, &wrong) > 0.1);
    }

    #[test]
    fn a_period_term_couples_the_period_unknown() {
        // A ring of three unknowns, each step 1 with the last crossing a seam: z0 -> z1 -> z2
        // -> z0 + T. With z0 fixed, the least-squares period is 3.
        let terms = [
            Term::edge(0, 1, 0, 3, 1.0),
            Term::edge(1, 2, 0, 3, 1.0),
            Term::edge(2, 0, 1, 3, 1.0),
        ];
        let targets = [[1.0, 0.0]; 3];
        let system = System::new(4, &[true, false, false, false], &terms, "test").expect("factor");
        let z = system.solve(&terms, &targets, &[[0.0; 2]; 4]);
        assert!((z[3][0] - 3.0).abs() < 1e-12, "{z:?}");
    }

    #[test]
    fn a_free_floating_system_is_a_solver_error() {
        // Nothing fixed: the matrix is singular.
        let terms = [Term::edge(0, 1, 0, 0, 1.0)];
        let err = System::new(2, &[false, false], &terms, "test").err();
        assert!(
            matches!(err, Some(ChartError::Solver { stage: "test", .. })),
            "{:?}",
            err.is_some()
        );
    }
}
