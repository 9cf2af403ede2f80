//! Nelder–Mead's simplex search for a minimum inside the unit box, for objectives that may be undefined.
//!
//! The classic moves (reflect, expand, contract outside or inside, shrink towards the best
//! vertex; coefficients 1, 2, 1/2, 1/2 as in Nelder and Mead 1965 and Lagarias et al. 1998)
//! with every trial point clipped to [0, 1]^d. A point where the objective is undefined (a
//! constraint broken, a solver that fails) has the value +infinity, so the simplex
//! retreats from it: the search is a barrier method for feasible regions that need not be
//! convex. Only ordering of values is used, so the objective may be any real function.

/// Where a search stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stopping {
    /// Stop when every vertex is within this distance (max norm, unit-box coordinates) of
    /// the best one.
    pub size: f64,
    /// Stop after this many evaluations of the objective.
    pub max_evaluations: usize,
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct SimplexMinimum {
    /// The best point met (unit-box coordinates).
    pub x: Vec<f64>,
    /// The objective there (+infinity if no point met was defined).
    pub value: f64,
    /// Evaluations of the objective.
    pub evaluations: usize,
    /// Whether the simplex shrank below [`Stopping::size`] (else the budget ran out).
    pub converged: bool,
}

/// A point inside the unit box: each coordinate clipped to [0, 1].
fn clipped(x: Vec<f64>) -> Vec<f64> {
    x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect()
}

/// `a + t (b - a)`, clipped to the box.
fn along(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    clipped(a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect())
}

/// The vertices of a simplex with their values, best first after [`sort`].
type Vertices = Vec<(Vec<f64>, f64)>;

fn sort(simplex: &mut Vertices) {
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
}

/// The first simplex: `start`, and `start` moved by `step` along each axis (towards the
/// box's inside where that would leave it).
fn first_simplex(eval: &mut dyn FnMut(&[f64]) -> f64, start: &[f64], step: f64) -> Vertices {
    let start = clipped(start.to_vec());
    let mut simplex = vec![(start.clone(), eval(&start))];
    for i in 0..start.len() {
        let mut x = start.clone();
        x[i] = if x[i] + step <= 1.0 {
            x[i] + step
        } else {
            x[i] - step
        };
        let x = clipped(x);
        let v = eval(&x);
        simplex.push((x, v));
    }
    simplex
}

/// One move of the sorted simplex: reflect the worst vertex through the others' centroid,
/// expand, contract (outside or inside) or, when nothing beats the worst, shrink.
fn one_move(eval: &mut dyn FnMut(&[f64]) -> f64, simplex: &mut Vertices) {
    let d = simplex.len() - 1;
    let centroid: Vec<f64> = (0..d)
        .map(|i| simplex[..d].iter().map(|(x, _)| x[i]).sum::<f64>() / d as f64)
        .collect();
    let (worst, f_worst) = simplex[d].clone();
    let (f_best, f_second) = (simplex[0].1, simplex[d - 1].1);
    let reflected = along(&centroid, &worst, -1.0);
    let f_r = eval(&reflected);
    if f_r < f_best {
        let expanded = along(&centroid, &worst, -2.0);
        let f_e = eval(&expanded);
        simplex[d] = if f_e < f_r {
            (expanded, f_e)
        } else {
            (reflected, f_r)
        };
        return;
    }
    if f_r < f_second {
        simplex[d] = (reflected, f_r);
        return;
    }
    // Contract: outside when the reflection beat the worst vertex, else inside.
    let (t, bar) = if f_r < f_worst {
        (-0.5, f_r)
    } else {
        (0.5, f_worst)
    };
    let contracted = along(&centroid, &worst, t);
    let f_c = eval(&contracted);
    if f_c < bar || (t < 0.0 && f_c == bar) {
        simplex[d] = (contracted, f_c);
        return;
    }
    // Shrink every vertex halfway towards the best.
    let best = simplex[0].0.clone();
    for vertex in simplex.iter_mut().skip(1) {
        let x = along(&best, &vertex.0, 0.5);
        let v = eval(&x);
        *vertex = (x, v);
    }
}

/// Minimise `f` over the unit box from `start`, the first simplex `start` and `start` moved
/// by `step` along each axis (towards the box's inside where `start` is on its far face).
/// NaN values count as +infinity.
pub fn minimize(
    f: &mut dyn FnMut(&[f64]) -> f64,
    start: &[f64],
    step: f64,
    stopping: Stopping,
) -> SimplexMinimum {
    let evaluations = std::cell::Cell::new(0usize);
    let mut eval = |x: &[f64]| {
        evaluations.set(evaluations.get() + 1);
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut simplex = first_simplex(&mut eval, start, step);
    let mut converged = false;
    while evaluations.get() < stopping.max_evaluations {
        sort(&mut simplex);
        let best = &simplex[0].0;
        let size = simplex[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(best).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < stopping.size {
            converged = true;
            break;
        }
        if simplex.len() < 2 {
            break;
        }
        one_move(&mut eval, &mut simplex);
    }
    sort(&mut simplex);
    let (x, value) = simplex.swap_remove(0);
    SimplexMinimum {
        x,
        value,
        evaluations: evaluations.get(),
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance on the minimiser's position: the simplex stops at size 1e-7, and on a
    /// smooth bowl its best vertex is then within a few sizes of the minimum.
    const POSITION_TOLERANCE: f64 = 1e-6;

    const STOP: Stopping = Stopping {
        size: 1e-7,
        max_evaluations: 2000,
    };

    #[test]
    fn finds_the_minimum_of_a_tilted_bowl_inside_the_box() {
        // Minimum at (0.3, 0.7) by construction.
        let mut f = |x: &[f64]| {
            let (a, b) = (x[0] - 0.3, x[1] - 0.7);
            a * a + 3.0 * b * b + a * b
        };
        let m = minimize(&mut f, &[0.9, 0.1], 0.1, STOP);
        assert!(m.converged);
        assert!((m.x[0] - 0.3).abs() < POSITION_TOLERANCE, "{:?}", m.x);
        assert!((m.x[1] - 0.7).abs() < POSITION_TOLERANCE, "{:?}", m.x);
    }

    #[test]
    fn a_minimum_outside_the_box_is_found_on_its_face() {
        // Unconstrained minimum at (1.5, 0.4): the box's minimum is (1, 0.4).
        let mut f = |x: &[f64]| (x[0] - 1.5).powi(2) + (x[1] - 0.4).powi(2);
        let m = minimize(&mut f, &[0.2, 0.2], 0.2, STOP);
        assert!((m.x[0] - 1.0).abs() < POSITION_TOLERANCE, "{:?}", m.x);
        assert!((m.x[1] - 0.4).abs() < POSITION_TOLERANCE, "{:?}", m.x);
    }

    #[test]
    fn undefined_points_act_as_a_barrier() {
        // Defined only where x + y <= 1: the minimum of (x - 1)² + (y - 1)² there is at
        // (0.5, 0.5), on the barrier.
        let mut f = |x: &[f64]| {
            if x[0] + x[1] > 1.0 {
                f64::NAN
            } else {
                (x[0] - 1.0).powi(2) + (x[1] - 1.0).powi(2)
            }
        };
        let m = minimize(&mut f, &[0.1, 0.2], 0.1, STOP);
        assert!(m.x[0] + m.x[1] <= 1.0);
        // Along a barrier the simplex slides slowly: 1e-3 of the true value is what a few
        // hundred evaluations reach.
        assert!((m.value - 0.5).abs() < 1e-3, "{m:?}");
    }
}
