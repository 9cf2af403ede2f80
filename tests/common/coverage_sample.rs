//! The coverage sample: random bots and drives over the sliders' ranges, drawn by a fixed
//! generator so that each index is the same point on every machine, and the coverage run
//! over any of its indices through the CLI's `point` path (the outcome of each point, the
//! not-converged fraction, the cost). Used by tests/edges.rs and by the diagnostics in
//! examples/ (`coverage_sample`, `classify_not_converged`, `stage_costs`, `work_budget`).

use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive};
use std::collections::BTreeSet;

/// The size of the whole sample.
pub const SAMPLE_SIZE: usize = 10_000;

/// A small xorshift generator: the coverage sample is the same on every machine.
pub struct Xorshift(u64);

impl Xorshift {
    /// The generator at the start of the sample (seed 1).
    pub fn at_start() -> Self {
        Xorshift(1)
    }

    /// The generator from seed `seed` (0, which xorshift cannot leave, is taken as 1).
    pub fn seeded(seed: u64) -> Self {
        Xorshift(seed.max(1))
    }

    /// The next number, uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// A random point over the sliders' ranges (k 0.5-50 mN·m, alpha 5-75°, M 1-100 g, L
    /// 1-30 mm, mu 0.1-50 s/m, f 0.5-100 Hz) with eta 0-2.
    pub fn point(&mut self) -> (BotParams, Drive) {
        let bot = BotParams {
            stiffness_nm: self.uniform(0.5, 50.0) * 1e-3,
            alpha_rad: self.uniform(5.0, 75.0).to_radians(),
            mass_kg: self.uniform(1.0, 100.0) * 1e-3,
            length_m: self.uniform(1.0, 30.0) * 1e-3,
            mu: self.uniform(0.1, 50.0),
            ..BotParams::default()
        };
        let drive = Drive {
            freq_hz: self.uniform(0.5, 100.0),
            amplitude: Amplitude::Eta(self.uniform(0.0, 2.0)),
        };
        (bot, drive)
    }
}

/// The bot of the coverage sample's index `index` ([`Xorshift::point`]).
pub fn sample_point(index: usize) -> (BotParams, Drive) {
    let mut rng = Xorshift::at_start();
    (0..index).for_each(|_| {
        rng.point();
    });
    rng.point()
}

/// This thread's CPU time (s), from /proc/thread-self/schedstat (Linux), for costs that do
/// not depend on how loaded the machine is; None where it cannot be read.
pub fn cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The cost of `run`: CPU seconds where they can be read, else wall-clock seconds.
pub fn cost_of<T>(run: impl FnOnce() -> T) -> (T, f64) {
    let (cpu, wall) = (cpu_seconds(), std::time::Instant::now());
    let out = run();
    let seconds = match (cpu, cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    (out, seconds)
}

/// The coverage figure of the sample's points `indices` ([`Xorshift::point`]) through the
/// CLI's `point` path: `evaluate_point` (reference effort), then [`complete_regime`] (the orbit by integration where collocation does not converge, the
/// hybrid model's regime where contact is lost). Each point's outcome is counted: `ok`
/// (an orbit in contact, by collocation or by integration), `hopping`, `irregular`,
/// `contact` (contact lost by the permanent-contact orbit, but the hybrid model settles on
/// a coexisting motion in contact), `contact_lost` (no regime: the hybrid model finds no
/// motion, its `regime_message` says why, typically a singular touchdown), `singular`
/// (`force_balance_singular`: the orbits in contact end at the singular set),
/// `not_converged` and `invalid` (bristles that collapse). Every point gives a number or a
/// named status with its message. Prints the counts, the not-converged fraction of the
/// valid points and the costliest point, and returns (fraction, worst seconds). Each
/// not-converged point is printed the moment it is found (its index in the sample, the bot,
/// the drive, the message), so a long run is useful before it ends. `indices` selects the
/// sample's indices solved (every point up to the last is drawn in sequence, the others
/// skipped, so each index is the same point in every run). Each point costlier than
/// [`COSTLY_SECONDS`] is printed too (its CPU time in `evaluate_point` and in
/// `complete_regime`), and a [`CostHistogram`] at the end; with `every_outcome`, every
/// valid point's status, `<w>` and cost, to compare two runs point by point.
pub fn coverage(indices: &[usize], every_outcome: bool) -> (f64, f64) {
    let mut rng = Xorshift::at_start();
    let mut counts = std::collections::BTreeMap::<&'static str, usize>::new();
    let mut worst = (0.0_f64, String::new());
    let mut costs = CostHistogram::default();
    let listed: BTreeSet<usize> = indices.iter().copied().collect();
    let n = listed.len();
    let end = listed.last().map_or(0, |last| last + 1);
    for i in 0..end {
        let (bot, drive) = rng.point();
        if !listed.contains(&i) {
            continue;
        }
        let work_before = MachineCost::now();
        let (evaluated, collocation_seconds) = cost_of(|| evaluate_point(&bot, &drive, None));
        let (evaluated, completion_seconds) = cost_of(|| {
            evaluated.map(|(mut report, _)| {
                complete_regime(&mut report, &bot, None);
                report
            })
        });
        let seconds = collocation_seconds + completion_seconds;
        let work = MachineCost::now().since(work_before);
        let status = match evaluated {
            Ok(report) => {
                let full = &report.full;
                if every_outcome {
                    println!(
                        "outcome at index {i}: {} {:?} {seconds:.3} s {work}",
                        full.status, full.mean_w
                    );
                }
                match full.status {
                    FullStatus::Ok => assert!(full.mean_w.is_some_and(f64::is_finite)),
                    _ => assert!(full.message.as_ref().is_some_and(|m| !m.is_empty())),
                }
                if full.status == FullStatus::NotConverged {
                    println!(
                        "not converged at index {i} ({seconds:.2} s): {bot:?} {drive:?}: {}",
                        full.message.as_deref().unwrap_or_default()
                    );
                }
                match (full.status, full.hybrid.regime) {
                    (FullStatus::ContactLost, Some(regime)) => regime.as_str(),
                    (FullStatus::ForceBalanceSingular, _) => "singular",
                    (status, _) => status.as_str(),
                }
            }
            // Bristles that collapse under the weight: no bot to solve (named by the
            // error).
            Err(_) => "invalid",
        };
        if seconds > worst.0 {
            worst = (seconds, format!("index {i}, {bot:?} {drive:?}: {status}"));
        }
        if seconds > COSTLY_SECONDS {
            println!(
                "costly point at index {i}: {seconds:.2} s ({collocation_seconds:.2} s in \
                 evaluate_point, {completion_seconds:.2} s in complete_regime; {work}): \
                 {status}"
            );
        }
        costs.record(seconds, work, i);
        *counts.entry(status).or_default() += 1;
        if (i + 1) % PROGRESS_EVERY == 0 && i + 1 < end {
            println!("after index {i}: {counts:?}");
        }
    }
    let valid = n - counts.get("invalid").copied().unwrap_or(0);
    let not_converged = counts.get("not_converged").copied().unwrap_or(0);
    let share = not_converged as f64 / valid as f64;
    println!(
        "coverage over {n} random points ({}, {valid} valid bots): {counts:?}; not converged \
         {not_converged} = {:.3}% of the valid points; the costliest point took {:.2} s of CPU ({})",
        describe_indices(&listed),
        100.0 * share,
        worst.0,
        worst.1
    );
    println!("{costs}");
    (share, worst.0)
}

/// A point costlier than this (s of CPU) is printed as it is found: the bound aimed at for
/// a point natively (docs/MODEL.md, "Effort budgets").
pub const COSTLY_SECONDS: f64 = 1.0;

/// How many points of a coverage run cost more than each of [`CostHistogram::BOUNDS`],
/// and their cost in units that do not depend on the machine's load ([`MachineCost`]):
/// in all, and the largest at one point with its index.
#[derive(Default)]
pub struct CostHistogram {
    points: usize,
    over: [usize; 4],
    total: MachineCost,
    most_lu: (f64, usize),
    most_rk4: (usize, usize),
}

impl CostHistogram {
    /// The thresholds counted (s of CPU).
    const BOUNDS: [f64; 4] = [0.25, 0.5, 1.0, 2.0];

    /// Counts the point of sample index `index` that cost `seconds` and `work`.
    pub fn record(&mut self, seconds: f64, work: MachineCost, index: usize) {
        self.points += 1;
        for (count, bound) in self.over.iter_mut().zip(Self::BOUNDS) {
            *count += usize::from(seconds > bound);
        }
        self.total.lu_work += work.lu_work;
        self.total.shooting_rk4_steps += work.shooting_rk4_steps;
        if work.lu_work > self.most_lu.0 {
            self.most_lu = (work.lu_work, index);
        }
        if work.shooting_rk4_steps > self.most_rk4.0 {
            self.most_rk4 = (work.shooting_rk4_steps, index);
        }
    }
}

impl std::fmt::Display for CostHistogram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cost of the {} points:", self.points)?;
        for (count, bound) in self.over.iter().zip(Self::BOUNDS) {
            write!(f, " {count} over {bound} s;")?;
        }
        write!(
            f,
            " in all {}; the most LU work {:.2} at index {}, the most shooting RK4 steps {} \
             at index {}",
            self.total, self.most_lu.0, self.most_lu.1, self.most_rk4.0, self.most_rk4.1
        )
    }
}

/// The cost of solving on this thread in units that do not depend on the machine's load:
/// the collocation's LU work (factorisations of the largest grid's Newton matrix, about
/// 0.1 s each natively) and the RK4 steps of RK4 shooting's Newton iterations.
#[derive(Debug, Default, Clone, Copy)]
pub struct MachineCost {
    lu_work: f64,
    shooting_rk4_steps: usize,
}

impl MachineCost {
    /// The totals on this thread so far.
    pub fn now() -> Self {
        MachineCost {
            lu_work: bristlebot::orbit::collocation::thread_lu_work(),
            shooting_rk4_steps: bristlebot::orbit::shooting::thread_shooting_rk4_steps(),
        }
    }

    /// The cost since `before`.
    pub fn since(self, before: MachineCost) -> Self {
        MachineCost {
            lu_work: self.lu_work - before.lu_work,
            shooting_rk4_steps: self.shooting_rk4_steps - before.shooting_rk4_steps,
        }
    }
}

impl std::fmt::Display for MachineCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "LU work {:.2}, shooting RK4 steps {}",
            self.lu_work, self.shooting_rk4_steps
        )
    }
}

/// Counts are printed along the way every this many points.
pub const PROGRESS_EVERY: usize = 500;

/// The coverage target: "not converged" in fewer than 0.1% of the valid points.
pub const NOT_CONVERGED_TARGET: f64 = 1e-3;

/// The sample indices of a coverage run in a few words: `indices a..b` when they are
/// contiguous, else how many are listed and the first and last.
pub fn describe_indices(listed: &BTreeSet<usize>) -> String {
    match (listed.first(), listed.last()) {
        (Some(&first), Some(&last)) if last - first + 1 == listed.len() => {
            format!("indices {:?}", first..last + 1)
        }
        (Some(first), Some(last)) => {
            format!("{} listed indices from {first} to {last}", listed.len())
        }
        _ => "no indices".to_owned(),
    }
}

/// The sample indices listed in `text`, comma-separated (`3,17,42`), or a range `a..b`.
pub fn parse_indices(text: &str) -> Result<Vec<usize>, String> {
    let index = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("{t:?} is not a sample index"))
    };
    match text.split_once("..") {
        Some((from, to)) => Ok((index(from)?..index(to)?).collect()),
        None => text.split(',').map(index).collect(),
    }
}

/// The command-line arguments of the sample's diagnostics in examples/: `--indices LIST`
/// (see [`parse_indices`]), `--every-outcome`, `--max-work W`.
#[derive(Debug, Default)]
pub struct DiagnosticArguments {
    /// The sample indices to solve, if given.
    pub indices: Option<Vec<usize>>,
    /// Print every valid point's outcome.
    pub every_outcome: bool,
    /// A budget of LU work (factorisations of the largest grid's Newton matrix).
    pub max_work: Option<f64>,
}

impl DiagnosticArguments {
    /// The arguments in `args` (the program's, without its name); a flag not in `accepted`
    /// or a value that does not parse is refused with a sentence saying so.
    pub fn parse(
        args: impl IntoIterator<Item = String>,
        accepted: &[&str],
    ) -> Result<Self, String> {
        let mut parsed = DiagnosticArguments::default();
        let mut args = args.into_iter();
        while let Some(flag) = args.next() {
            if !accepted.contains(&flag.as_str()) {
                return Err(format!(
                    "unknown argument {flag:?}; accepted: {}",
                    accepted.join(", ")
                ));
            }
            let mut value = || args.next().ok_or_else(|| format!("{flag} needs a value"));
            match flag.as_str() {
                "--indices" => parsed.indices = Some(parse_indices(&value()?)?),
                "--every-outcome" => parsed.every_outcome = true,
                "--max-work" => {
                    let text = value()?;
                    let work = text
                        .trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|w| w.is_finite() && *w > 0.0)
                        .ok_or_else(|| format!("--max-work {text:?} is not a positive number"))?;
                    parsed.max_work = Some(work);
                }
                _ => return Err(format!("{flag} is accepted but not known")),
            }
        }
        Ok(parsed)
    }
}
