//! The orbit family around the folds of a resonance, as the page shows it: where the
//! resonance bends over, the branch of periodic orbits folds back on itself, two stable
//! orbits coexist with an unstable one between them, and the bot jumps from one to the other
//! at a fold (hysteresis). Built on the pseudo-arclength continuation in f
//! ([`crate::orbit::arclength`]) and the Floquet multipliers ([`crate::orbit::floquet`]).
//!
//! - [`fold_windows`]: where folds can be, from the finished sweep: where its mean velocity
//!   is rough (a jump between neighbouring frequencies, or a sharp resonance peak), widened
//!   by [`WINDOW_FACTOR`]; a smooth curve gives none, so an ordinary bot costs nothing.
//! - [`BranchJob`]: follows the branch across each window (up, and down again when the
//!   branch did not cross the whole window), one continuation per [`BranchJob::step`] (for a
//!   Web Worker that looks at its messages in between), then [`BranchJob::finish`] gives the
//!   small result ([`Branches`]): polylines of (f, mean_w, stable), the folds in contact and
//!   the orbits in contact at the current frequency, never whole orbits.
//! - [`point_from`]: the current point's orbit continued from the previous setting's, so
//!   that the bot stays on its branch while f moves across the band (and jumps only where
//!   its orbit ends).
//! - [`coexistence`]: the read-out saying when two stable orbits coexist at f.

use crate::draw::branches::{BranchOverlay, BranchPiece, Jump};
use crate::draw::FullSample;
use crate::error::ParamError;
use crate::model::groups::velocity_scale_mm_s;
use crate::model::params::{Amplitude, BotParams, Drive, FREQUENCY};
use crate::orbit::arclength::{continue_branch, Branch, BranchEnd};
use crate::orbit::collocation::{
    periodic_orbit_bounded_with, periodic_orbit_predicted_with, Effort, PeriodicOrbit,
    SweepPredictor, Workspaces,
};
use crate::orbit::floquet::floquet;
use crate::report::point::{evaluate_point_with_solver, BotSummary, PointReport};
use crate::report::Units;
use std::fmt;

/// A window reaches from f / WINDOW_FACTOR to f WINDOW_FACTOR around a rough sample: the
/// folds of a bent resonance lie within a few percent of the jump in the sweep.
pub const WINDOW_FACTOR: f64 = 1.15;
/// A sample is rough when its second difference exceeds this fraction of the curve's
/// range of mean velocity (a smooth 256-point curve stays far below it).
pub const ROUGHNESS: f64 = 0.05;
/// Most samples without a value between two values whose jump is looked at.
pub const MAX_GAP: usize = 2;
/// Most windows continued for one curve (the roughest ones).
pub const MAX_WINDOWS: usize = 3;
/// The stability of the branch is probed at frequencies this factor apart across a
/// window (each probe the branch crosses costs one orbit at reference accuracy and its
/// Floquet multipliers).
pub const PROBE_RATIO: f64 = 1.01;
/// Two orbits at one frequency are the same when their states at tau = 0 differ by less
/// than this, relative to 1 + the state's size (as in `report::orbits`).
const SAME_ORBIT: f64 = 1e-6;
/// Two folds are the same when they are this close, relative (the two directions of
/// continuation locate one fold from different points).
const SAME_FOLD: f64 = 1e-3;
/// The current point is continued from the previous orbit when f moved by at most this
/// factor (a slider's step); farther, the orbit is solved afresh.
pub const CONTINUATION_FACTOR: f64 = 1.05;

/// Why a result of the branch job could not be read back from its numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum BranchesError {
    /// The record ended before `needed` numbers (it has `len`).
    Truncated {
        /// Numbers the record needs so far.
        needed: usize,
        /// Numbers it has.
        len: usize,
    },
    /// A number that must be a count, a flag or a finite value is not.
    BadNumber {
        /// Where in the record.
        index: usize,
        /// The number found.
        value: f64,
    },
}

impl fmt::Display for BranchesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BranchesError::Truncated { needed, len } => write!(
                f,
                "the branches' record has {len} numbers, fewer than the {needed} it announces"
            ),
            BranchesError::BadNumber { index, value } => write!(
                f,
                "the branches' record has {value} at position {index}, where a count, a flag \
                 or a finite value belongs"
            ),
        }
    }
}

impl std::error::Error for BranchesError {}

/// A run of a branch in contact with one stability: (f in Hz, mean_w) along the branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchRun {
    /// Whether its orbits are stable (every Floquet multiplier inside the unit circle).
    pub stable: bool,
    /// Its points, in order along the branch: (f in Hz, mean_w normalised).
    pub points: Vec<(f64, f64)>,
}

/// A fold in contact: where two orbits merge and vanish, so the bot jumps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoldPoint {
    /// Its frequency (Hz).
    pub f_hz: f64,
    /// The mean velocity there (normalised).
    pub mean_w: f64,
}

/// One orbit in contact at the current frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitAtF {
    /// Mean velocity `<w>` (normalised).
    pub mean_w: f64,
    /// Smallest normal force n over the period.
    pub n_min: f64,
    /// Whether it is stable.
    pub stable: bool,
    /// The largest |Floquet multiplier|.
    pub floquet_max: f64,
}

/// What the branch job found: small enough to cross from a worker as numbers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Branches {
    /// The frequency of [`Branches::at_f`] (Hz).
    pub f_hz: f64,
    /// The windows continued: (from, to) in Hz.
    pub windows: Vec<(f64, f64)>,
    /// The runs of the branches in contact, each of one stability.
    pub runs: Vec<BranchRun>,
    /// The folds in contact within the chart's range, by increasing f, each once.
    pub folds: Vec<FoldPoint>,
    /// The orbits in contact at `f_hz` that the branches cross, by increasing mean_w
    /// (empty when f is outside every window).
    pub at_f: Vec<OrbitAtF>,
    /// Points computed along all branches (the cost).
    pub points: usize,
    /// Continuations run.
    pub continuations: usize,
}

impl Branches {
    /// Whether the orbits at `f_hz` are known from these branches: `f_hz` is their
    /// frequency and inside a window.
    pub fn covers(&self, f_hz: f64) -> bool {
        self.f_hz == f_hz && in_windows(&self.windows, f_hz)
    }

    /// The stable orbits at the current frequency.
    pub fn stable_at_f(&self) -> impl Iterator<Item = &OrbitAtF> {
        self.at_f.iter().filter(|o| o.stable)
    }

    /// The fold frequencies (Hz) as the page writes them in `data-folds`: comma separated.
    pub fn folds_text(&self) -> String {
        let folds: Vec<String> = self.folds.iter().map(|f| format!("{}", f.f_hz)).collect();
        folds.join(",")
    }

    /// As flat numbers: f_hz, counts (windows, runs, folds, orbits), points, continuations;
    /// each window (from, to); each run (stable, length, then f and mean_w of each point);
    /// each fold (f, mean_w); each orbit (mean_w, n_min, stable, floquet_max).
    pub fn to_numbers(&self) -> Vec<f64> {
        let mut out = vec![
            self.f_hz,
            self.windows.len() as f64,
            self.runs.len() as f64,
            self.folds.len() as f64,
            self.at_f.len() as f64,
            self.points as f64,
            self.continuations as f64,
        ];
        for (a, b) in &self.windows {
            out.extend([*a, *b]);
        }
        for run in &self.runs {
            out.extend([f64::from(u8::from(run.stable)), run.points.len() as f64]);
            out.extend(run.points.iter().flat_map(|(f, w)| [*f, *w]));
        }
        out.extend(self.folds.iter().flat_map(|f| [f.f_hz, f.mean_w]));
        for o in &self.at_f {
            out.extend([
                o.mean_w,
                o.n_min,
                f64::from(u8::from(o.stable)),
                o.floquet_max,
            ]);
        }
        out
    }

    /// Read [`Branches::to_numbers`] back (from a worker: every count, flag and value is
    /// checked).
    pub fn from_numbers(numbers: &[f64]) -> Result<Branches, BranchesError> {
        let mut r = Reader { numbers, at: 0 };
        let f_hz = r.finite()?;
        let (windows, runs, folds, orbits) = (r.count()?, r.count()?, r.count()?, r.count()?);
        let mut out = Branches {
            f_hz,
            points: r.count()?,
            continuations: r.count()?,
            ..Branches::default()
        };
        for _ in 0..windows {
            out.windows.push((r.finite()?, r.finite()?));
        }
        for _ in 0..runs {
            let stable = r.flag()?;
            let n = r.count()?;
            let points = (0..n)
                .map(|_| Ok((r.finite()?, r.finite()?)))
                .collect::<Result<_, BranchesError>>()?;
            out.runs.push(BranchRun { stable, points });
        }
        for _ in 0..folds {
            let (f_hz, mean_w) = (r.finite()?, r.finite()?);
            out.folds.push(FoldPoint { f_hz, mean_w });
        }
        for _ in 0..orbits {
            out.at_f.push(OrbitAtF {
                mean_w: r.finite()?,
                n_min: r.finite()?,
                stable: r.flag()?,
                floquet_max: r.finite()?,
            });
        }
        Ok(out)
    }

    /// The chart's overlay in `units` (mm/s scaled at each point's f for `bot`): the runs,
    /// and at each fold the jump to the other stable branch there, if one spans it.
    pub fn overlay(&self, bot: &BotParams, units: Units) -> BranchOverlay {
        let scaled = |f: f64, w: f64| w * unit_factor(bot, f, units);
        let pieces = self
            .runs
            .iter()
            .map(|run| BranchPiece {
                stable: run.stable,
                points: run.points.iter().map(|&(f, w)| (f, scaled(f, w))).collect(),
            })
            .collect();
        let jumps = self
            .folds
            .iter()
            .map(|fold| Jump {
                f_hz: fold.f_hz,
                from: scaled(fold.f_hz, fold.mean_w),
                to: self.jump_target(fold).map(|w| scaled(fold.f_hz, w)),
            })
            .collect();
        BranchOverlay { pieces, jumps }
    }

    /// The mean_w of the stable run at the fold's frequency farthest from the fold's own
    /// (the branch the bot lands on), if a stable run spans it.
    fn jump_target(&self, fold: &FoldPoint) -> Option<f64> {
        self.runs
            .iter()
            .filter(|r| r.stable)
            .flat_map(|r| r.points.windows(2))
            .filter_map(|p| {
                let ((fa, wa), (fb, wb)) = (p[0], p[1]);
                let inside = (fa.min(fb)..=fa.max(fb)).contains(&fold.f_hz) && fa != fb;
                inside.then(|| wa + (wb - wa) * (fold.f_hz - fa) / (fb - fa))
            })
            .max_by(|a, b| (a - fold.mean_w).abs().total_cmp(&(b - fold.mean_w).abs()))
            .filter(|w| (w - fold.mean_w).abs() > 1e-3 * fold.mean_w.abs().max(1e-12))
    }
}

/// mm/s per unit of normalised w at `f` (1 in normalised units).
fn unit_factor(bot: &BotParams, f: f64, units: Units) -> f64 {
    units.per_normalised_w(bot, f)
}

/// Reads a record of numbers in order.
struct Reader<'a> {
    numbers: &'a [f64],
    at: usize,
}

impl Reader<'_> {
    fn next(&mut self) -> Result<f64, BranchesError> {
        let v = *self.numbers.get(self.at).ok_or(BranchesError::Truncated {
            needed: self.at + 1,
            len: self.numbers.len(),
        })?;
        self.at += 1;
        Ok(v)
    }

    fn bad(&self, value: f64) -> BranchesError {
        BranchesError::BadNumber {
            index: self.at - 1,
            value,
        }
    }

    fn finite(&mut self) -> Result<f64, BranchesError> {
        let v = self.next()?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.bad(v))
        }
    }

    fn count(&mut self) -> Result<usize, BranchesError> {
        let v = self.next()?;
        // A count cannot exceed the record's own length (no huge allocation from a bad one).
        if v >= 0.0 && v.fract() == 0.0 && v <= self.numbers.len() as f64 * 4.0 {
            Ok(v as usize)
        } else {
            Err(self.bad(v))
        }
    }

    fn flag(&mut self) -> Result<bool, BranchesError> {
        match self.next()? {
            0.0 => Ok(false),
            1.0 => Ok(true),
            v => Err(self.bad(v)),
        }
    }
}

fn in_windows(windows: &[(f64, f64)], f_hz: f64) -> bool {
    windows.iter().any(|(a, b)| (*a..=*b).contains(&f_hz))
}

/// Where folds can be, from the sweep's samples (normalised mean_w, by increasing f):
/// around each value whose second difference with its neighbouring values (across at most
/// [`MAX_GAP`] samples without one: a branch can lose contact just before its jump)
/// exceeds [`ROUGHNESS`] of the curve's range, from f / [`WINDOW_FACTOR`] to f
/// [`WINDOW_FACTOR`] (within the frequency's range), merged where they overlap, the
/// [`MAX_WINDOWS`] roughest, by increasing f. A smooth curve gives none.
pub fn fold_windows(samples: &[(f64, FullSample)]) -> Vec<(f64, f64)> {
    // (index, f, value) of each valid value.
    let values: Vec<(usize, f64, f64)> = samples
        .iter()
        .enumerate()
        .filter_map(|(i, (f, s))| match s {
            FullSample::Value(v) if v.is_finite() => Some((i, *f, *v)),
            _ => None,
        })
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v.2), hi.max(v.2))
        });
    let range = hi - lo;
    if !(range > 0.0) {
        return Vec::new();
    }
    // (from, to, roughness) of each rough value's window.
    let mut windows: Vec<(f64, f64, f64)> = Vec::new();
    for w in values.windows(3) {
        let ((ia, _, a), (ib, f, b), (ic, _, c)) = (w[0], w[1], w[2]);
        if ib - ia > MAX_GAP + 1 || ic - ib > MAX_GAP + 1 {
            continue;
        }
        let rough = (c - 2.0 * b + a).abs() / range;
        if rough > ROUGHNESS {
            let from = (f / WINDOW_FACTOR).max(FREQUENCY.min);
            let to = (f * WINDOW_FACTOR).min(FREQUENCY.max);
            match windows.last_mut() {
                Some(last) if from <= last.1 => {
                    last.1 = last.1.max(to);
                    last.2 = last.2.max(rough);
                }
                _ => windows.push((from, to, rough)),
            }
        }
    }
    windows.sort_by(|a, b| b.2.total_cmp(&a.2));
    windows.truncate(MAX_WINDOWS);
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    windows.into_iter().map(|(a, b, _)| (a, b)).collect()
}

/// A branch followed across a window, with the stability of the orbits at its probes.
struct Followed {
    branch: Branch,
    /// Per orbit of `branch.orbits`: its stability (None when the multipliers could not be
    /// computed).
    stable: Vec<Option<(bool, f64)>>,
}

/// Follows the branches across the windows, one continuation per step (see the module's
/// description).
#[derive(Debug)]
pub struct BranchJob {
    bot: BotParams,
    amplitude: Amplitude,
    /// The chart's range (Hz): folds outside it are left out.
    f_range: (f64, f64),
    /// The current frequency (Hz).
    f_hz: f64,
    windows: Vec<(f64, f64)>,
    /// The next continuation: (window, downwards).
    next: (usize, bool),
    followed: Vec<FollowedBranch>,
    continuations: usize,
}

/// A followed branch (kept opaque in the job's Debug output).
struct FollowedBranch(Followed);

impl fmt::Debug for FollowedBranch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "branch of {} points", self.0.branch.points.len())
    }
}

impl BranchJob {
    /// A job for `bot` at `amplitude` (held along f), with the chart's range `f_range`
    /// (Hz), the current frequency `f_hz` and the `windows` of [`fold_windows`]. Errors: an
    /// invalid bot.
    pub fn new(
        bot: &BotParams,
        amplitude: Amplitude,
        f_range: (f64, f64),
        f_hz: f64,
        windows: &[(f64, f64)],
    ) -> Result<BranchJob, ParamError> {
        bot.validate()?;
        let windows = windows
            .iter()
            .filter(|(a, b)| a.is_finite() && b.is_finite() && a < b)
            .map(|&(a, b)| (a.max(FREQUENCY.min), b.min(FREQUENCY.max)))
            .take(MAX_WINDOWS)
            .collect();
        Ok(BranchJob {
            bot: *bot,
            amplitude,
            f_range,
            f_hz,
            windows,
            next: (0, false),
            followed: Vec::new(),
            continuations: 0,
        })
    }

    /// Run the next continuation; false when there is none left. Downwards across a
    /// window only when the branch from its lower end did not reach its upper end.
    pub fn step(&mut self) -> bool {
        let (i, down) = self.next;
        let Some(&(lo, hi)) = self.windows.get(i) else {
            return false;
        };
        self.next = if down { (i + 1, false) } else { (i, true) };
        if down && self.crossed(i) {
            return self.next.0 < self.windows.len();
        }
        let (from, to) = if down { (hi, lo) } else { (lo, hi) };
        let mut targets = probes(lo, hi);
        if (lo..=hi).contains(&self.f_hz) {
            targets.push(self.f_hz);
        }
        self.continuations += 1;
        if let Ok(branch) = continue_branch(&self.bot, self.amplitude, from, to, &targets) {
            let stable = branch
                .orbits
                .iter()
                .map(|o| {
                    floquet(&o.groups, o.state)
                        .ok()
                        .map(|f| (f.stable, f.floquet_max))
                })
                .collect();
            self.followed
                .push(FollowedBranch(Followed { branch, stable }));
        }
        self.next.0 < self.windows.len()
    }

    /// Whether the last branch followed (upwards across window `i`) reached its upper end.
    fn crossed(&self, i: usize) -> bool {
        let hi = self.windows[i].1;
        match self.followed.last().map(|f| f.0.branch.end) {
            Some(BranchEnd::LeftWindow { f_hz }) => f_hz >= hi * (1.0 - 1e-9),
            _ => false,
        }
    }

    /// Run every continuation left.
    pub fn run(&mut self) {
        while self.step() {}
    }

    /// The result (see [`Branches`]).
    pub fn finish(&self) -> Branches {
        let mut out = Branches {
            f_hz: self.f_hz,
            windows: self.windows.clone(),
            continuations: self.continuations,
            ..Branches::default()
        };
        for FollowedBranch(f) in &self.followed {
            out.points += f.branch.points.len();
            out.runs.extend(runs_of(f));
            for fold in folds_in_contact(&f.branch) {
                let inside = fold.f_hz >= self.f_range.0 && fold.f_hz <= self.f_range.1;
                let known = out
                    .folds
                    .iter()
                    .any(|k| (k.f_hz - fold.f_hz).abs() <= SAME_FOLD * fold.f_hz);
                if inside && !known {
                    out.folds.push(fold);
                }
            }
        }
        out.folds.sort_by(|a, b| a.f_hz.total_cmp(&b.f_hz));
        out.at_f = self.orbits_at_f();
        out
    }

    /// The orbits in contact at the current frequency, each once, by increasing mean_w.
    fn orbits_at_f(&self) -> Vec<OrbitAtF> {
        let mut found: Vec<([f64; 3], OrbitAtF)> = Vec::new();
        for FollowedBranch(f) in &self.followed {
            for (o, s) in f.branch.orbits.iter().zip(&f.stable) {
                let Some((stable, floquet_max)) = *s else {
                    continue;
                };
                let same = |(state, _): &([f64; 3], OrbitAtF)| {
                    (0..3).all(|i| {
                        (state[i] - o.state[i]).abs() <= SAME_ORBIT * (1.0 + o.state[i].abs())
                    })
                };
                let at_f = (o.f_hz - self.f_hz).abs() <= 1e-12 * self.f_hz;
                if at_f && o.n_min > 0.0 && !found.iter().any(same) {
                    let orbit = OrbitAtF {
                        mean_w: o.mean_w,
                        n_min: o.n_min,
                        stable,
                        floquet_max,
                    };
                    found.push((o.state, orbit));
                }
            }
        }
        let mut orbits: Vec<OrbitAtF> = found.into_iter().map(|(_, o)| o).collect();
        orbits.sort_by(|a, b| a.mean_w.total_cmp(&b.mean_w));
        orbits
    }
}

/// The probe frequencies across (lo, hi): [`PROBE_RATIO`] apart, the ends left out.
fn probes(lo: f64, hi: f64) -> Vec<f64> {
    let n = ((hi / lo).ln() / PROBE_RATIO.ln()).ceil().max(1.0) as usize;
    let step = (hi / lo).ln() / n as f64;
    (1..n).map(|i| lo * (step * i as f64).exp()).collect()
}

/// The stability of each point of the branch: that of the nearest probed orbit between
/// the same two folds; where no orbit between them was probed, that of the nearest such
/// stretch, flipped once per fold in between (a real multiplier crosses +1 at a fold).
fn point_stability(f: &Followed) -> Vec<bool> {
    let b = &f.branch;
    let stretch = |point: usize| b.folds.iter().filter(|k| k.after_point < point).count();
    // (position along the branch, stretch, stable) of each probed orbit.
    let probed: Vec<(f64, usize, bool)> = b
        .orbits
        .iter()
        .zip(&f.stable)
        .filter_map(|(o, s)| {
            s.map(|(stable, _)| {
                (
                    o.after_point as f64 + 0.5,
                    stretch(o.after_point + 1),
                    stable,
                )
            })
        })
        .collect();
    (0..b.points.len())
        .map(|j| {
            let here = stretch(j);
            let nearest = probed.iter().min_by(|a, b| {
                let key = |p: &(f64, usize, bool)| (p.1.abs_diff(here), (p.0 - j as f64).abs());
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
            });
            match nearest {
                Some(&(_, s, stable)) => stable ^ (s.abs_diff(here) % 2 == 1),
                // Nothing probed: the branch starts on the orbit the solver finds, stable.
                None => here % 2 == 0,
            }
        })
        .collect()
}

/// The runs of a followed branch in contact (n_min > 0), split where the stability
/// changes; neighbouring runs share their boundary point, so the lines join.
fn runs_of(f: &Followed) -> Vec<BranchRun> {
    let stable = point_stability(f);
    let mut runs: Vec<BranchRun> = Vec::new();
    let mut previous: Option<(usize, bool)> = None;
    for (j, p) in f.branch.points.iter().enumerate() {
        if !(p.n_min > 0.0) {
            previous = None;
            continue;
        }
        let point = (p.f_hz, p.mean_w);
        match (previous, runs.last_mut()) {
            (Some((_, s)), Some(run)) if s == stable[j] => run.points.push(point),
            (Some((k, _)), _) => {
                let before = &f.branch.points[k];
                runs.push(BranchRun {
                    stable: stable[j],
                    points: vec![(before.f_hz, before.mean_w), point],
                });
            }
            (None, _) => runs.push(BranchRun {
                stable: stable[j],
                points: vec![point],
            }),
        }
        previous = Some((j, stable[j]));
    }
    runs.retain(|r| r.points.len() > 1);
    runs
}

/// The folds of `branch` where its orbits are in contact, with the mean velocity there
/// (the mean of the two points around it).
fn folds_in_contact(branch: &Branch) -> Vec<FoldPoint> {
    branch
        .folds
        .iter()
        .filter_map(|fold| {
            let a = branch.points.get(fold.after_point)?;
            let b = branch.points.get(fold.after_point + 1)?;
            (a.n_min > 0.0 && b.n_min > 0.0).then_some(FoldPoint {
                f_hz: fold.f_hz,
                mean_w: 0.5 * (a.mean_w + b.mean_w),
            })
        })
        .collect()
}

/// The current point, its orbit, and whether the orbit was continued from `previous`
/// (the previous setting's orbit and its frequency in Hz, for the same bot and held
/// amplitude).
///
/// The orbit is solved as the page always has (from the loaded equilibrium); when f moved
/// by at most [`CONTINUATION_FACTOR`] from the previous orbit's, it is also solved from
/// that orbit, and where the two differ (two orbits coexist) the continued one is shown if
/// it is stable: so the bot stays on its branch while f moves across the band, and jumps
/// only where its orbit ends. Where they agree the first one is kept, number for number.
pub fn point_from(
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    previous: Option<(&PeriodicOrbit, f64)>,
) -> Result<(PointReport, Option<PeriodicOrbit>, bool), ParamError> {
    let effort = Effort::PAGE_POINT;
    point_from_with(
        &mut Workspaces::new(),
        bot,
        summary,
        drive,
        previous,
        effort,
    )
}

/// [`point_from`] at `effort` (each of its two solves within it), solved with the grids'
/// buffers in `workspaces` (which then count the LU work done, see
/// [`Workspaces::factorisation_work`]).
pub fn point_from_with(
    workspaces: &mut Workspaces,
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    previous: Option<(&PeriodicOrbit, f64)>,
    effort: Effort,
) -> Result<(PointReport, Option<PeriodicOrbit>, bool), ParamError> {
    let (point, orbit) = evaluate_point_with_solver(bot, summary, drive, |g| {
        periodic_orbit_bounded_with(workspaces, g, None, effort)
    })?;
    let Some((prev, _)) = previous.filter(|(_, f_prev)| {
        let ratio = drive.freq_hz / f_prev;
        *f_prev != drive.freq_hz && ratio.max(1.0 / ratio) <= CONTINUATION_FACTOR
    }) else {
        return Ok((point, orbit, false));
    };
    // The previous orbit at its own resolution (a guess cut to few harmonics can fall
    // into the other orbit's basin), continued in smaller steps of f if need be.
    let predictor = SweepPredictor {
        last: prev,
        before: None,
        earlier: None,
    };
    let (cont_point, cont_orbit) = evaluate_point_with_solver(bot, summary, drive, |g| {
        periodic_orbit_predicted_with(workspaces, g, Some(predictor), effort)
    })?;
    let Some(cont) = cont_orbit else {
        return Ok((point, orbit, false));
    };
    if orbit.as_ref().is_some_and(|o| same_orbit(o, &cont)) {
        return Ok((point, orbit, true));
    }
    let state = [cont.theta[0], cont.p[0], cont.w[0]];
    if !floquet(&cont.groups, state).is_ok_and(|f| f.stable) {
        return Ok((point, orbit, false));
    }
    Ok((cont_point, Some(cont), true))
}

fn same_orbit(a: &PeriodicOrbit, b: &PeriodicOrbit) -> bool {
    let (sa, sb) = ([a.theta[0], a.p[0], a.w[0]], [b.theta[0], b.p[0], b.w[0]]);
    (0..3).all(|i| (sa[i] - sb[i]).abs() <= SAME_ORBIT * (1.0 + sa[i].abs()))
}

/// The read-out `#coexistence`: how many stable orbits in contact are known at f, their
/// speeds (mm/s) and the sentence (empty unless two or more coexist).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Coexistence {
    /// Stable orbits in contact at f (None while they are being computed).
    pub count: Option<usize>,
    /// Their mean speeds (mm/s), increasing.
    pub speeds_mm_s: Vec<f64>,
    /// Which of them the bot shows (index into `speeds_mm_s`), if one.
    pub shown: Option<usize>,
    /// The sentence.
    pub text: String,
}

/// The read-out [`Coexistence`] at `f_hz` for `bot`: from `branches` when they cover f,
/// else one stable orbit if the point has its orbit (`shown_mean_w`), none otherwise;
/// `pending` while branches covering f are being computed. `continued`: the bot's orbit
/// was continued from the previous setting.
pub fn coexistence(
    branches: Option<&Branches>,
    bot: &BotParams,
    f_hz: f64,
    shown_mean_w: Option<f64>,
    continued: bool,
    pending: bool,
) -> Coexistence {
    let scale = velocity_scale_mm_s(bot, f_hz);
    let Some(b) = branches.filter(|b| b.covers(f_hz)) else {
        return Coexistence {
            count: (!pending).then_some(usize::from(shown_mean_w.is_some())),
            speeds_mm_s: shown_mean_w.map(|w| w * scale).into_iter().collect(),
            shown: shown_mean_w.map(|_| 0),
            text: String::new(),
        };
    };
    let speeds: Vec<f64> = b.stable_at_f().map(|o| o.mean_w * scale).collect();
    let shown = shown_mean_w.and_then(|w| {
        b.stable_at_f()
            .position(|o| (o.mean_w - w).abs() <= 1e-6 * w.abs().max(1e-12))
    });
    Coexistence {
        count: Some(speeds.len()),
        text: coexistence_text(&speeds, shown, continued),
        speeds_mm_s: speeds,
        shown,
    }
}

/// "two stable motions coexist here: 0.19 mm/s and 1.29 mm/s; the bot shows the one
/// continued from your previous setting (the slower)"; empty for fewer than two.
fn coexistence_text(speeds: &[f64], shown: Option<usize>, continued: bool) -> String {
    if speeds.len() < 2 {
        return String::new();
    }
    let count = match speeds.len() {
        2 => "two".to_string(),
        3 => "three".to_string(),
        n => n.to_string(),
    };
    let list: Vec<String> = speeds
        .iter()
        .map(|v| format!("{} mm/s", crate::format::significant(*v, 3)))
        .collect();
    let which = match shown {
        Some(0) => " (the slower)".to_string(),
        Some(i) if i + 1 == speeds.len() => " (the faster)".to_string(),
        Some(i) => format!(" ({})", list[i]),
        None => String::new(),
    };
    let origin = if continued {
        "the one continued from your previous setting"
    } else {
        "the one the solver finds from the loaded equilibrium"
    };
    let (last, rest) = list
        .split_last()
        .map_or(("", &[][..]), |(l, r)| (l.as_str(), r));
    format!(
        "{count} stable motions coexist here: {} and {last}; the bot shows {origin}{which}",
        rest.join(", ")
    )
}

/// Solve the branches for `bot` at `drive` over the chart's range `f_range` with the
/// given windows, all at once (tests and the CLI-side cost figure; the page steps a
/// [`BranchJob`] in a worker).
pub fn branches_at(
    bot: &BotParams,
    drive: &Drive,
    f_range: (f64, f64),
    windows: &[(f64, f64)],
) -> Result<Branches, ParamError> {
    let mut job = BranchJob::new(bot, drive.amplitude, f_range, drive.freq_hz, windows)?;
    job.run();
    Ok(job.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_bad_records_are_named() {
        let b = Branches {
            f_hz: 7.65,
            windows: vec![(6.6, 8.8)],
            runs: vec![BranchRun {
                stable: false,
                points: vec![(7.6, 0.01), (7.7, 0.009)],
            }],
            folds: vec![FoldPoint {
                f_hz: 7.59,
                mean_w: 0.005,
            }],
            at_f: vec![OrbitAtF {
                mean_w: 0.002,
                n_min: 0.7,
                stable: true,
                floquet_max: 0.9,
            }],
            points: 40,
            continuations: 2,
        };
        let n = b.to_numbers();
        assert_eq!(Branches::from_numbers(&n), Ok(b.clone()));
        assert!(matches!(
            Branches::from_numbers(&n[..n.len() - 1]),
            Err(BranchesError::Truncated { .. })
        ));
        let mut bad = n.clone();
        bad[1] = 0.5;
        assert_eq!(
            Branches::from_numbers(&bad),
            Err(BranchesError::BadNumber {
                index: 1,
                value: 0.5
            })
        );
        assert_eq!(b.folds_text(), "7.59");
        assert!(b.covers(7.65) && !b.covers(7.7));
    }

    #[test]
    fn a_smooth_curve_has_no_windows_and_a_jump_has_one() {
        let smooth: Vec<(f64, FullSample)> = (0..50)
            .map(|i| {
                let f = 5.0 + i as f64 * 0.5;
                (f, FullSample::Value((f / 10.0).sin()))
            })
            .collect();
        assert!(fold_windows(&smooth).is_empty());
        let mut jump = smooth.clone();
        for s in jump.iter_mut().skip(20) {
            if let FullSample::Value(v) = &mut s.1 {
                *v += 1.0;
            }
        }
        let w = fold_windows(&jump);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].0 < 14.5 && w[0].1 > 15.0, "{w:?}");
    }

    #[test]
    fn the_text_names_both_speeds_and_the_branch_shown() {
        let t = coexistence_text(&[0.192, 1.29], Some(1), true);
        assert_eq!(
            t,
            "two stable motions coexist here: 0.192 mm/s and 1.29 mm/s; the bot shows the one \
             continued from your previous setting (the faster)"
        );
        assert_eq!(coexistence_text(&[0.2], Some(0), true), "");
    }
}
