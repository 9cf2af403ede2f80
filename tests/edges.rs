//! The edges of the model's domain (issue 15): the singular force balance named as such
//! (not "not converged", not contact loss), in `point`, the contact limit and the CLI.

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::contact_limit::{contact_limit, LimitKind, ETA_TOLERANCE};
use bristlebot::orbit::shooting::periodic_orbit_shooting_continued;
use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive, SolveError};
use serde_json::Value;
use std::process::Command;

/// A stiff, strongly damped bot at a small angle (one of the random bots of issue 15's
/// audit, its values rounded): as eta grows at 14.15 Hz the orbit's force-balance
/// denominator S - xi u C falls to 0 near eta = 0.3907 while n_min is still about 0.55.
fn singular_bot() -> BotParams {
    BotParams {
        stiffness_nm: 20e-3,
        alpha_rad: 16.7_f64.to_radians(),
        mass_kg: 30e-3,
        length_m: 7e-3,
        mu: 36.6,
        ..BotParams::default()
    }
}
const SINGULAR_F_HZ: f64 = 14.15;

fn drive(eta: f64) -> Drive {
    Drive {
        freq_hz: SINGULAR_F_HZ,
        amplitude: Amplitude::Eta(eta),
    }
}

/// Past the singular set `point` reports `force_balance_singular` with its message, not
/// `not_converged` and not `contact_lost`; just below it the orbit exists, keeps contact
/// (n_min > 0.5) and agrees with RK4 shooting of the same bot.
#[test]
fn singular_force_balance_is_its_own_status() {
    let bot = singular_bot();
    let (report, orbit) = evaluate_point(&bot, &drive(1.0), None).unwrap();
    assert_eq!(report.full.status, FullStatus::ForceBalanceSingular);
    assert!(orbit.is_none());
    assert!(!report.full.contact);
    let message = report.full.message.unwrap_or_default();
    assert!(message.contains("grows without bound"), "{message}");
    assert!(message.contains("beyond the model's reach"), "{message}");
    assert!(message.contains("S(theta) - xi u C(theta)"), "{message}");

    let g = Groups::new(&bot, SINGULAR_F_HZ, 1.0);
    match periodic_orbit(&g, None) {
        Err(SolveError::ForceBalanceSingular {
            eta_reached,
            eta_target,
            margin,
            n_min,
            ..
        }) => {
            assert!((0.38..0.392).contains(&eta_reached), "{eta_reached}");
            assert_eq!(eta_target, 1.0);
            assert!(margin > 0.0 && margin < 0.1, "{margin}");
            assert!(n_min > 0.5, "{n_min}");
        }
        other => panic!("expected ForceBalanceSingular, got {other:?}"),
    }
    assert!(!SolveError::ForceBalanceSingular {
        eta_reached: 0.39,
        eta_target: 1.0,
        margin: 1e-3,
        n_max: 2.0,
        n_min: 0.55
    }
    .is_not_converged());

    let below = Groups::new(&bot, SINGULAR_F_HZ, 0.35);
    let o = periodic_orbit(&below, None).unwrap();
    assert!(o.n_min > 0.5, "{}", o.n_min);
    let s = periodic_orbit_shooting_continued(&below, 20_000).unwrap();
    assert!(
        (s.mean_w - o.mean_w).abs() <= 1e-6 * o.mean_w.abs(),
        "collocation {} shooting {}",
        o.mean_w,
        s.mean_w
    );
}

/// The contact limit there is the singular set, labelled `force_balance_singular`; at the
/// prototype's 25 Hz it is a true contact loss, labelled `contact_lost`.
#[test]
fn contact_limit_names_the_boundary_that_ends_the_family() {
    let g = Groups::new(&singular_bot(), SINGULAR_F_HZ, 0.0);
    let limit = contact_limit(&g, ETA_TOLERANCE).unwrap();
    let eta_max = limit.eta_max.unwrap();
    assert!((0.385..0.395).contains(&eta_max), "{eta_max}");
    assert_eq!(limit.limit_kind, Some(LimitKind::ForceBalanceSingular));

    let g = Groups::new(&BotParams::default(), 25.0, 0.0);
    let limit = contact_limit(&g, ETA_TOLERANCE).unwrap();
    assert!(limit.eta_max.is_some());
    assert_eq!(limit.limit_kind, Some(LimitKind::ContactLost));
}

fn cli_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_bristlebot"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The CLI's `point --contact-limit` carries the status and `limit_kind`.
#[test]
fn cli_reports_status_and_limit_kind() {
    let bot = [
        "--stiffness-mnm",
        "20",
        "--alpha-deg",
        "16.7",
        "--mass-g",
        "30",
        "--length-mm",
        "7",
        "--mu",
        "36.6",
        "--freq-hz",
        "14.15",
    ];
    let mut args = vec!["point"];
    args.extend(bot);
    args.extend(["--eta", "1", "--contact-limit"]);
    let v = cli_json(&args);
    assert_eq!(v["full"]["status"], "force_balance_singular");
    assert!(v["full"]["mean_w"].is_null());
    assert_eq!(v["contact_limit"]["limit_kind"], "force_balance_singular");

    let v = cli_json(&[
        "point",
        "--freq-hz",
        "25",
        "--eta",
        "0.5",
        "--contact-limit",
    ]);
    assert_eq!(v["full"]["status"], "ok");
    assert_eq!(v["contact_limit"]["limit_kind"], "contact_lost");
}

/// Issue 15's missed orbits: a soft, weakly damped bot whose branch of orbits in eta folds
/// back (near eta = 0.013 at 7.5 Hz) before the requested eta = 0.02. `point` now finds the
/// orbit at 7.50-7.58 Hz (n_min about 0.24-0.33, far from contact loss), each within a
/// second, and it is the orbit RK4 shooting of the same bot finds from the state the bot
/// settles into from rest (1500 periods of plain RK4, then Newton on the period map).
#[test]
fn weakly_damped_bot_past_a_fold_in_eta_gives_its_orbits() {
    let bot = BotParams {
        mass_kg: 10.5e-3,
        length_m: 8e-3,
        stiffness_nm: 1.5e-3,
        alpha_rad: 35.2_f64.to_radians(),
        mu: 0.5,
        ..BotParams::default()
    };
    const STEPS: usize = 4000;
    for f_hz in [7.50, 7.52, 7.54, 7.56, 7.58] {
        let drive = Drive {
            freq_hz: f_hz,
            amplitude: Amplitude::Eta(0.02),
        };
        let start = std::time::Instant::now();
        let (report, _) = evaluate_point(&bot, &drive, None).unwrap();
        let elapsed = start.elapsed().as_secs_f64();
        assert_eq!(
            report.full.status,
            FullStatus::Ok,
            "{f_hz} Hz: {:?}",
            report.full.message
        );
        // Generous for a loaded test machine; alone it takes 0.1-0.5 s.
        assert!(elapsed < 5.0, "{f_hz} Hz took {elapsed} s");
        let (mean_w, n_min) = (report.full.mean_w.unwrap(), report.full.n_min.unwrap());
        assert!((0.2..0.35).contains(&n_min), "{f_hz} Hz: n_min {n_min}");

        let g = Groups::new(&bot, f_hz, 0.02);
        let m = bristlebot::model::rhs::Model::new(&g);
        let theta_e = bristlebot::model::loaded::loaded_equilibrium_groups(g.alpha, g.epsilon)
            .unwrap()
            .theta_e;
        let h = std::f64::consts::TAU / STEPS as f64;
        let settled = bristlebot::orbit::shooting::rk4_integrate(
            |tau, y: &[f64; 3]| m.rhs(tau, *y),
            0.0,
            [theta_e, 0.0, 0.0],
            h,
            1500 * STEPS,
            |_, _| {},
        );
        let s = bristlebot::orbit::shooting::shoot_from(&g, 20_000, settled).unwrap();
        assert!(
            (s.mean_w - mean_w).abs() <= 1e-7 * mean_w.abs(),
            "{f_hz} Hz: collocation {mean_w}, shooting {}",
            s.mean_w
        );
        assert!((s.n_min - n_min).abs() <= 1e-5, "{f_hz} Hz");
    }
}

/// A small xorshift generator: the coverage sample is the same on every machine.
struct Xorshift(u64);

impl Xorshift {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// A random point over the sliders' ranges (k 0.5-50 mN·m, alpha 5-75°, M 1-100 g, L
    /// 1-30 mm, mu 0.1-50 s/m, f 0.5-100 Hz) with eta 0-2.
    fn point(&mut self) -> (BotParams, Drive) {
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

/// Issue 15 item 1: the points of the coverage sample that collocation leaves not
/// converged, one row each: the bot, the drive, the harmonics K and Newton iterations
/// reached, the CPU time, and what two independent methods say there: RK4 shooting of
/// the contact model continued in eta (`contact_orbit_by_shooting`: its `<w>`, n_min,
/// periodicity defect and force-balance margin, or why it stops; plain RK4 from rest
/// meets the singular force balance on all nine, so the orbit is not reached by settling)
/// and the hybrid model's attractor; and what `point` and `curve` now report there.
#[test]
#[ignore = "a diagnostic table: cargo test --release --test edges -- --ignored --nocapture"]
fn classify_not_converged_points() {
    use bristlebot::orbit::collocation::{periodic_orbit_bounded, Effort};
    use bristlebot::orbit::hybrid::hybrid_attractor_continued;
    use bristlebot::orbit::integrated::contact_orbit_by_shooting;
    let indices = indices_from_env("COVERAGE_INDICES", 0..300);
    let last = indices.iter().copied().max().unwrap_or(0);
    let mut rng = Xorshift(1);
    println!(
        "k_mNm alpha_deg M_g L_mm mu f_hz eta | K iterations CPU-seconds error | shooting: \
         mean_w n_min residual | hybrid: regime mean_w flight_fraction"
    );
    for i in 0..=last {
        let (bot, drive) = rng.point();
        if !indices.contains(&i) {
            continue;
        }
        let Ok(eta) = drive.eta(&bot) else { continue };
        let g = Groups::new(&bot, drive.freq_hz, eta);
        if bristlebot::model::loaded::loaded_equilibrium_groups(g.alpha, g.epsilon).is_none() {
            continue;
        }
        let (result, seconds) = cost_of(|| periodic_orbit_bounded(&g, None, Effort::REFERENCE));
        let Err(e) = &result else { continue };
        if !e.is_not_converged() {
            continue;
        }
        let (k_reached, iterations) = match e {
            SolveError::NotConverged {
                harmonics,
                iterations,
                ..
            }
            | SolveError::IterationBudgetExhausted {
                harmonics,
                iterations,
                ..
            }
            | SolveError::ContinuationStalled {
                harmonics,
                iterations,
                ..
            }
            | SolveError::HarmonicsExhausted {
                harmonics,
                iterations,
                ..
            }
            | SolveError::WorkBudgetExhausted {
                harmonics,
                iterations,
                ..
            } => (*harmonics, *iterations),
            _ => (0, 0),
        };
        let (by_shooting, shooting_seconds) = cost_of(|| contact_orbit_by_shooting(&g));
        let shooting = match by_shooting {
            Ok(s) => format!(
                "{:.6e} {:.4} {:.1e} margin {:.3} ({:.2} s)",
                s.orbit.mean_w, s.orbit.n_min, s.orbit.residual, s.margin, shooting_seconds
            ),
            Err(e) => format!("fails ({e}) ({shooting_seconds:.2} s)"),
        };
        let (by_hybrid, hybrid_seconds) = cost_of(|| hybrid_attractor_continued(&g, None));
        let hybrid = match by_hybrid {
            Ok(h) => format!("{} {:.6e} {:.3}", h.regime, h.mean_w, h.flight_fraction),
            Err(e) => format!("fails ({e})"),
        };
        let hybrid = format!("{hybrid} ({hybrid_seconds:.2} s)");
        let verdict = evaluate_point(&bot, &drive, None).map(|(mut report, _)| {
            complete_regime(&mut report, &bot, None);
            format!(
                "{} {:?} ({})",
                report.full.status,
                report.full.mean_w,
                report.full.message.unwrap_or_default()
            )
        });
        println!("index {i}, point and curve now: {verdict:?}");
        println!(
            "{:.2} {:.1} {:.1} {:.1} {:.2} {:.2} {:.3} | {k_reached} {iterations} {seconds:.2} \
             {e} | {shooting} | {hybrid}",
            bot.stiffness_nm * 1e3,
            bot.alpha_rad.to_degrees(),
            bot.mass_kg * 1e3,
            bot.length_m * 1e3,
            bot.mu,
            drive.freq_hz,
            eta
        );
    }
}

/// This thread's CPU time (s), from /proc/thread-self/schedstat (Linux), for costs that do
/// not depend on how loaded the machine is; None where it cannot be read.
fn cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The cost of `run`: CPU seconds where they can be read, else wall-clock seconds.
fn cost_of<T>(run: impl FnOnce() -> T) -> (T, f64) {
    let (cpu, wall) = (cpu_seconds(), std::time::Instant::now());
    let out = run();
    let seconds = match (cpu, cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    (out, seconds)
}

/// The coverage figure of `n` random points (seed 1, [`Xorshift::point`]) through the CLI's
/// `point` path: `evaluate_point` (reference effort), then
/// [`complete_regime`] (the orbit by integration where collocation does not converge, the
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
/// skipped, so each index is the same point in every run). Each point costlier than [`COSTLY_SECONDS`] is
/// printed too (its CPU time in `evaluate_point` and in `complete_regime`), and a
/// [`CostHistogram`] at the end; with `COVERAGE_EVERY_OUTCOME` set, every valid point's
/// status, `<w>` and cost, to compare two runs point by point.
fn coverage(indices: &[usize]) -> (f64, f64) {
    let mut rng = Xorshift(1);
    let mut counts = std::collections::BTreeMap::<&'static str, usize>::new();
    let mut worst = (0.0_f64, String::new());
    let mut costs = CostHistogram::default();
    let every_outcome = std::env::var_os("COVERAGE_EVERY_OUTCOME").is_some();
    let listed: std::collections::BTreeSet<usize> = indices.iter().copied().collect();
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
            // Bristles that collapse under the weight: no bot to solve (named by the error).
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

/// A point costlier than this (s of CPU) is printed as it is found: issue 15 item 1's
/// bound of about 1 s a point natively.
const COSTLY_SECONDS: f64 = 1.0;

/// How many points of a coverage run cost more than each of [`CostHistogram::BOUNDS`],
/// and their cost in units that do not depend on the machine's load ([`MachineCost`]):
/// in all, and the largest at one point with its index.
#[derive(Default)]
struct CostHistogram {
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
    fn record(&mut self, seconds: f64, work: MachineCost, index: usize) {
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
struct MachineCost {
    lu_work: f64,
    shooting_rk4_steps: usize,
}

impl MachineCost {
    /// The totals on this thread so far.
    fn now() -> Self {
        MachineCost {
            lu_work: bristlebot::orbit::collocation::thread_lu_work(),
            shooting_rk4_steps: bristlebot::orbit::shooting::thread_shooting_rk4_steps(),
        }
    }

    /// The cost since `before`.
    fn since(self, before: MachineCost) -> Self {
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
const PROGRESS_EVERY: usize = 500;

/// Issue 15 item 5's target, "not converged" in fewer than 0.1% of the valid points.
const NOT_CONVERGED_TARGET: f64 = 1e-3;

/// Issue 15 item 5, the coverage figure on a CI-sized sample: 300 random points over the
/// sliders' ranges (k 0.5-50 mN·m, alpha 5-75°, M 1-100 g, L 1-30 mm, mu 0.1-50 s/m, f
/// 0.5-100 Hz) with eta 0-2 (before the integration fallback: ok 191, contact_lost 30,
/// force_balance_singular 9, not_converged 9, invalid 61; with it, on 2026-12-14: ok
/// 194, contact_lost 25, hopping 8, irregular 1, singular 11, not_converged 0, invalid 61,
/// the costliest point 1.5 s of CPU; with the variational Newton matrix in the shooting
/// fallback, the same counts and the costliest point 1.04-1.13 s in two runs, index 231,
/// where it was 1.43 s: over issue 15 item 1's 1 s, so no bound on the cost is asserted
/// here; with `complete_regime`'s bounded hybrid search, on 2026-12-14 on a machine
/// running 5 jobs on 2 cores, the same counts and the costliest point 1.36 s, index 188,
/// 1.29 s of it in `evaluate_point`'s collocation, 0.72 s in all in the run before: still
/// over 1 s, so still no bound asserted). None of
/// the 239 valid points may be left not converged (the target, < 0.1%, allows none of
/// them). About 15 s of CPU.
#[test]
fn coverage_of_random_points() {
    coverage_meets_the_target(0..300);
}

/// [`coverage`] of the sample's indices `range`, asserting [`NOT_CONVERGED_TARGET`].
fn coverage_meets_the_target(range: std::ops::Range<usize>) -> f64 {
    coverage_of_listed_points_meets_the_target(&range.collect::<Vec<_>>())
}

/// [`coverage`] of the sample's indices `indices`, asserting [`NOT_CONVERGED_TARGET`];
/// returns the costliest point's CPU seconds.
fn coverage_of_listed_points_meets_the_target(indices: &[usize]) -> f64 {
    let (share, worst_seconds) = coverage(indices);
    assert!(
        share < NOT_CONVERGED_TARGET,
        "not converged in {:.3}% of the points ({})",
        100.0 * share,
        describe_indices(&indices.iter().copied().collect())
    );
    worst_seconds
}

/// The sample indices of a coverage run in a few words: `indices a..b` when they are
/// contiguous, else how many are listed and the first and last.
fn describe_indices(listed: &std::collections::BTreeSet<usize>) -> String {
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

/// The sample indices listed (comma-separated) in the environment variable `name`, or
/// those of `default` when unset.
fn indices_from_env(name: &str, default: std::ops::Range<usize>) -> Vec<usize> {
    match std::env::var(name) {
        Ok(text) => text
            .split(',')
            .map(|t| {
                t.trim()
                    .parse()
                    .unwrap_or_else(|_| panic!("{name}: {t:?} is not an index"))
            })
            .collect(),
        Err(_) => default.collect(),
    }
}

/// The sample index read from the environment variable `name`, or `default` when unset.
fn index_from_env(name: &str, default: usize) -> usize {
    match std::env::var(name) {
        Ok(text) => text
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={text:?} is not an index")),
        Err(_) => default,
    }
}

/// The coverage figure over 10,000 random points (the first 300 are the CI test's), run
/// by hand: `cargo test --release --test edges coverage_of_10000 -- --ignored
/// --nocapture` (about 25 min of CPU). `COVERAGE_FROM` and `COVERAGE_TO` select a
/// sub-range of the sample's indices (the same points: those before are drawn and
/// skipped), `COVERAGE_LIST=i,j,...` a list of them instead (e.g. the costly points of
/// an earlier run, drawn in the same sequence, only the listed ones solved); each not-converged point is printed with its index as it is found, and
/// `COVERAGE_INDICES=i,j,...` gives `classify_not_converged_points` the ones to classify.
///
/// Run in full on 2026-12-14 at main 64d2622: 7,986 valid bots of 10,000; ok 6269,
/// contact_lost 1027, hopping 216, irregular 40, singular 425, not_converged 9 = 0.113% of
/// the valid points (above the target), all 9 below index 8,000 (1257, 2896, 4911, 5292,
/// 5846, 6520, 6809, 6930, 7853); the costliest point 2.17 s of CPU (contact_lost). Each
/// of the 9 was classified (collocation, RK4 shooting continued in eta, hybrid model)
/// and the shooting fallback fixed so that it names what ends the family of orbits in
/// contact: 5 `force_balance_singular` (2896: no first step from rest, restarted nearer;
/// 4911, 5292: the coarse RK4 step stalled at a margin of 0.17-0.2, the fine one reaches
/// 0.03-0.04; 7853: the margin falls 0.06 per 0.0044 in eta; 6809: a fold whose end meets
/// the singular force balance in the hybrid model), 4 `contact_lost` (6930: n_min
/// reaches 0 at eta 1.18; 1257: a fold of an unstable family at eta 1.641, the hybrid
/// model from its end meets a singular touchdown; 5846, 6520: folds of the stable family
/// at eta 0.048 and 0.045, the bot leaves it for a hopping motion). Rerun in full with
/// the fix on 2026-12-14 (in three ranges, 0-5,000, 5,000-8,000, 8,000-10,000): ok 6269
/// as before, contact_lost 1029 (+2), hopping 218 (+2), irregular 40, singular 430 (+5),
/// not_converged 0 = 0% of the 7,986 valid points; every other point's outcome as before.
/// The costliest point 3.88 s of CPU (6930, in the fine shooting stage; 4911 2.58 s):
/// issue 15 item 1's bound of about 1 s is not met there.
///
/// Rerun in full on 2026-12-14 with the shooting's Newton matrix from the variational
/// equations (coarse continuation, neighbour and polish; docs/MODEL.md, "Fallback by
/// integration"), on a machine shared with other jobs: ok 6269, contact_lost 1030,
/// hopping 218, irregular 40, singular 429, not_converged 0 = 0% of the 7,986 valid
/// points. Compared point by point with a run of the code before (indices 0-6,928): the
/// 72 `ok` orbits found by shooting have the same `<w>` to 3e-14 relative; 5 points where
/// the family of orbits in contact meets both boundaries within 0.3-2% in eta change
/// between `force_balance_singular` and `contact_lost` (931, 4155, 5264 one way, 2848,
/// 3515 the other). Cost (CPU, [`CostHistogram`] over the 10,000): 803 over 0.25 s, 599
/// over 0.5 s, 91 over 1 s, 5 over 2 s; the costliest 3.55 s (5292, in the fine stage at
/// central differences; 6930 3.5 s, 6809 2.8 s, 5264 2.5 s, 4911 2.2 s). Over 1 s on
/// indices 0-6,928: 87 before, 71 after. Issue 15 item 1's bound is still not met: the
/// points over 1 s are mostly `contact_lost` at eta 1-2, the collocation's bounded
/// attempt (0.4-0.6 s) and the hybrid model from rest (up to 0.8 s) in turn.
///
/// With `complete_regime`'s hybrid search bounded (docs/MODEL.md, "Effort budgets"),
/// rerun on 2026-12-14 on the 599 points that cost more than 0.5 s in the run above
/// (`COVERAGE_LIST`, `COVERAGE_EVERY_OUTCOME`; not the whole sample, for lack of time),
/// on a machine running about 5 jobs on 2 cores: every status and `<w>` as before (0 of
/// 599 changed; contact_lost 299 of which 2 irregular, ok 149, singular 149, not
/// converged 0); of the 599, 353 over 0.5 s, 7 over 1 s and 4 over 2 s (91 and 5
/// before), their CPU time 344 s in all (482 s before); the costliest 3.58 s (5292, in the
/// fine shooting stage; 6930 2.3 s, 6809 2.1 s, 4911 2.0 s, 1257 1.5 s past a fold, 2344
/// 1.3 s and 5766 1.1 s). The points under 0.5 s before were not rerun: the bounds only
/// remove work, and `stage_costs_of_listed_points` over every contact-lost point costlier
/// than 0.05 s found no motion that they would lose, so the sample's counts should stand and its
/// points over 1 s be those 7 (not checked by a whole rerun).
///
/// The whole sample rerun with these bounds on 2026-12-14 (main e3dacf7, with
/// `COVERAGE_EVERY_OUTCOME`, beside the test suite on the other core): ok 6269,
/// contact_lost 1030, hopping 218, irregular 40, singular 429, not converged 0 (0% of the
/// 7,986 valid points); all 7,986 outcomes (status and `<w>` as printed) the same as in the
/// run with the variational Newton matrix above; cost 755 over 0.25 s, 390 over 0.5 s, 13
/// over 1 s and 3 over 2 s (5292 3.43 s, 6930 2.28 s and 6809 2.19 s in the fine shooting
/// stage; the other ten 1.01-1.64 s, most of it the collocation's bounded attempt).
///
/// With the fine stage's variational Newton matrix first (`FineStage::VariationalFirst`;
/// docs/MODEL.md, "Fallback by integration"), rerun on 2026-12-14 on the 92 points over
/// 0.7 s in the run above and 5264 (`COVERAGE_LIST`, `COVERAGE_EVERY_OUTCOME`; load about 9
/// on 2 cores): 0 of 92 outcomes changed (status and printed `<w>`); the fine stage runs
/// at 5 of them: 5292 3.43 -> 1.06 s, 6809 2.19 -> 0.85 s, 4911 1.64 -> 0.90 s, but 6930
/// 2.28 -> 2.69 s and 7853 1.15 -> 1.59 s (near both boundaries: central differences still
/// decide, after the variational attempt). Still over 1 s: those two, and the points whose
/// time is the collocation's bounded attempt or the hybrid model past a fold (1257).
///
/// With issue 15 item 1's bounds (docs/MODEL.md, the cost paragraph: the spectral forecast
/// of the ladder, the LU budget within Newton, `FAR_FROM_CONTACT_LOSS`,
/// `FINE_CENTRAL_DIFFERENCES_RK4_STEPS`, `PAST_FOLD_CONTINUATION_RK4_STEPS`), rerun on
/// 2026-12-14 at a load of 6-15 on 2 cores, not in full (indices 0-2,842 and 6,000-6,734:
/// 2,834 valid points, ok 2230, contact_lost 457, singular 147, not converged 0; 6 over
/// 1 s, the costliest 1.09 s) and, with the code before, on the 710 points the change can
/// act on (19 over 1 s before, the costliest 6930 2.88 s): 0 of the 245 of them in those
/// ranges changed, nor the others checked one by one, except 6930 (`not_converged`: the
/// central differences' budget, named in its message): counts expected ok 6269,
/// contact_lost 1029, hopping 218, irregular 40, singular 429, not converged 1 (0.013%).
///
/// The whole sample then rerun with those bounds (2026-12-14, main 5644853,
/// `COVERAGE_EVERY_OUTCOME`, one process at load about 3 on 2 cores, 655 s): ok 6269,
/// contact_lost 1029, hopping 218, irregular 40, singular 429, not converged 1 (6930,
/// 0.013%), as expected; each of the other 7,985 valid points' outcomes (status and printed
/// `<w>`) the same as in the e3dacf7 run above. Cost: 666 over 0.25 s, 340 over 0.5 s, 7
/// over 1 s, none over 2 s (6930 1.43 s, 4911 1.34 s, 6809 1.17 s, 3434 1.12 s, 9296
/// 1.08 s, 1533 1.02 s, 1257 1.00 s); at most 7.99 LU factorisations (9734) and 3.5 million
/// shooting RK4 steps (6930) at one point.
#[test]
#[ignore = "10,000 points take several minutes: run by hand"]
fn coverage_of_10000_random_points() {
    let from = index_from_env("COVERAGE_FROM", 0);
    let to = index_from_env("COVERAGE_TO", 10_000);
    let indices = indices_from_env("COVERAGE_LIST", from..to);
    coverage_of_listed_points_meets_the_target(&indices);
}

/// The bot of the coverage sample's index `index` ([`Xorshift::point`], seed 1).
fn sample_point(index: usize) -> (BotParams, Drive) {
    let mut rng = Xorshift(1);
    (0..index).for_each(|_| {
        rng.point();
    });
    rng.point()
}

/// Issue 15 item 1: the continuation at `FINE_STEPS` with the variational Newton matrix
/// only ([`FineStage::Variational`]; `point` runs it first and keeps its verdict where it
/// is decisive) against central differences only ([`FineStage::CentralDifferences`], the
/// code before), at two of the coverage
/// sample's costliest points, where the coarse continuation stalls short of any boundary:
/// index 4911 (eta 1.81), where both end the family at the singular force balance, and
/// index 6809 (eta 0.554), where both find it folding back. The verdicts are the same
/// kind, their last orbits' eta within [`SAME_END`] of each other, and at the singular
/// set both margins below `SINGULAR_MARGIN`. About 4 s of CPU, most of it the central
/// differences.
///
/// [`FineStage::Variational`]: bristlebot::orbit::integrated::FineStage::Variational
/// [`FineStage::CentralDifferences`]: bristlebot::orbit::integrated::FineStage::CentralDifferences
#[test]
fn fine_stage_with_variational_matrix_ends_the_family_as_central_differences() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_shooting_with, ContactOrbitError, FineStage, SINGULAR_MARGIN,
    };
    /// The largest relative difference allowed between the two last orbits' eta.
    const SAME_END: f64 = 1e-3;
    let groups_at = |index| {
        let (bot, drive) = sample_point(index);
        let Amplitude::Eta(eta) = drive.amplitude else {
            panic!("the sample gives eta")
        };
        Groups::new(&bot, drive.freq_hz, eta)
    };
    let end = |e: &ContactOrbitError| match e {
        ContactOrbitError::Solve(SolveError::ForceBalanceSingular {
            eta_reached,
            margin,
            ..
        }) => ("singular", *eta_reached, *margin),
        ContactOrbitError::Fold { eta_reached, .. } => ("fold", *eta_reached, f64::NAN),
        other => panic!("{other}"),
    };
    for (index, kind) in [(4911, "singular"), (6809, "fold")] {
        let g = groups_at(index);
        let ends = [FineStage::Variational, FineStage::CentralDifferences].map(|fine| {
            match contact_orbit_by_shooting_with(&g, fine) {
                Ok(o) => panic!("index {index}, {fine:?}: an orbit {o:?}"),
                Err(e) => end(&e),
            }
        });
        let [(variational, eta_v, margin_v), (central, eta_c, margin_c)] = ends;
        assert_eq!((variational, central), (kind, kind), "index {index}");
        assert!(
            (eta_v - eta_c).abs() <= SAME_END * eta_c,
            "index {index}: eta {eta_v} and {eta_c}"
        );
        if kind == "singular" {
            assert!(
                margin_v < SINGULAR_MARGIN && margin_c < SINGULAR_MARGIN,
                "index {index}: margins {margin_v}, {margin_c}"
            );
        }
    }
}

/// Issue 15 item 1: where the variational stage names the singular force balance with its
/// last orbit far from contact loss (n_min at least `FAR_FROM_CONTACT_LOSS`), its verdict
/// is kept without the central differences (`decisive_end`): on the coverage sample's
/// index 7853 (eta 1.77, the margin 0.149 named by its extrapolation, n_min 0.52) the
/// central differences alone end the family the same way, at the same eta (within
/// [`SAME_END`]), their last orbit also far from contact loss. About 1.3 s of CPU.
#[test]
fn variational_verdict_far_from_contact_loss_is_the_central_differences_one() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_shooting_with, ContactOrbitError, FineStage, FAR_FROM_CONTACT_LOSS,
    };
    /// The largest relative difference allowed between the two last orbits' eta.
    const SAME_END: f64 = 1e-3;
    let (bot, drive) = sample_point(7853);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    let ends = [FineStage::VariationalFirst, FineStage::CentralDifferences].map(|fine| {
        match contact_orbit_by_shooting_with(&g, fine) {
            Err(ContactOrbitError::Solve(SolveError::ForceBalanceSingular {
                eta_reached,
                n_min,
                ..
            })) => (eta_reached, n_min),
            other => panic!("{fine:?}: {other:?}"),
        }
    });
    let [(eta_v, n_min_v), (eta_c, n_min_c)] = ends;
    assert!(
        (eta_v - eta_c).abs() <= SAME_END * eta_c,
        "eta {eta_v} and {eta_c}"
    );
    assert!(
        n_min_v >= FAR_FROM_CONTACT_LOSS && n_min_c >= FAR_FROM_CONTACT_LOSS,
        "n_min {n_min_v}, {n_min_c}"
    );
}

/// Issue 15 item 1: where the family of orbits in contact ends near both boundaries at
/// once and the variational stage's verdict is not decisive, the central differences
/// get a budget of RK4 steps (`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`); on the coverage
/// sample's index 6930 (eta 1.50) it runs out (they needed about 1.9 s of CPU to name
/// contact loss at eta 1.1809), and `point` says so: `not_converged`, its message naming
/// the budget and what the variational stage found. About 1.2 s of CPU.
#[test]
fn central_differences_out_of_budget_are_named() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_shooting, ContactOrbitError, FINE_CENTRAL_DIFFERENCES_RK4_STEPS,
    };
    let (bot, drive) = sample_point(6930);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    match contact_orbit_by_shooting(&g) {
        Err(ContactOrbitError::FineBudgetSpent {
            rk4_steps,
            max_rk4_steps,
            eta_reached,
            variational,
            ..
        }) => {
            assert_eq!(max_rk4_steps, FINE_CENTRAL_DIFFERENCES_RK4_STEPS);
            assert!(rk4_steps >= max_rk4_steps, "{rk4_steps}");
            assert!(eta_reached > 1.1 && eta_reached < g.eta, "{eta_reached}");
            assert!(
                matches!(
                    *variational,
                    ContactOrbitError::Solve(SolveError::ForceBalanceSingular { .. })
                ),
                "{variational}"
            );
        }
        other => panic!("{other:?}"),
    }
    let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
    complete_regime(&mut report, &bot, None);
    let message = report.full.message.clone().unwrap_or_default();
    assert_eq!(report.full.status, FullStatus::NotConverged, "{message}");
    assert!(message.contains("ran out of its budget"), "{message}");
}

/// Issue 15 item 1: the reference collocation's budget of LU work bounds a Newton solve
/// too, not only the levels it starts: on the coverage sample's index 2344 (eta 1.60) the
/// solve that used to spend 11.4 factorisations' worth (a failing Newton solve at K = 248
/// started with 5.9 spent) stops within the budget and its overshoot (`OVERSHOOT_WORK`),
/// and says so. About 0.8 s of CPU.
#[test]
fn collocation_stops_within_its_budget_of_lu_work() {
    use bristlebot::orbit::collocation::OVERSHOOT_WORK;
    let (bot, drive) = sample_point(2344);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    match periodic_orbit(&g, None) {
        Err(SolveError::WorkBudgetExhausted { work, max_work, .. }) => {
            assert!(work <= max_work + OVERSHOOT_WORK, "{work} of {max_work}")
        }
        other => panic!("{other:?}"),
    }
}

/// Index 5846 of the coverage sample (k 9.97 mN·m, alpha 60.4°, M 55.5 g, L 5.8 mm, mu
/// 10.46 s/m, 11.88 Hz, eta 0.271), not converged on main: the family of orbits in contact
/// from rest folds back at eta ≈ 0.0477 (a stable orbit, n_min 0.19, whose Floquet
/// multiplier reaches +1). `point` names the fold and reports the hybrid model's motion
/// from the family's end (hopping). Checked by an independent method: Fourier collocation
/// converges just below the fold, and the Floquet multipliers of its orbit (variational
/// equations at 8 times the flow's step) have one within [`NEAR_ONE`] of +1; collocation's
/// own continuation in eta stalls within [`SAME_FOLD`] of the same eta.
#[test]
fn a_fold_of_the_family_in_eta_is_named_and_the_bot_leaves_it() {
    use bristlebot::orbit::floquet::floquet;
    use bristlebot::orbit::integrated::{contact_orbit_by_shooting, ContactOrbitError};
    /// A multiplier this near +1 just below a fold (0.5% in eta below it).
    const NEAR_ONE: f64 = 0.1;
    /// Collocation's stall and the fold named by shooting agree to this relative to eta
    /// (the continuation stalls within its smallest steps of the fold).
    const SAME_FOLD: f64 = 0.01;
    let (bot, drive) = sample_point(5846);
    let eta = drive.eta(&bot).unwrap();
    let g = Groups::new(&bot, drive.freq_hz, eta);
    let Err(ContactOrbitError::Fold { eta_fold, .. }) = contact_orbit_by_shooting(&g) else {
        panic!("no fold named");
    };
    let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
    complete_regime(&mut report, &bot, None);
    let message = report.full.message.clone().unwrap_or_default();
    assert_eq!(report.full.status, FullStatus::ContactLost, "{message}");
    assert!(message.contains("folds back"), "{message}");
    assert_eq!(
        report.full.hybrid.regime,
        Some(bristlebot::report::hopping::Regime::Hopping)
    );
    let below = g.with_eta(0.995 * eta_fold);
    let orbit = periodic_orbit(&below, None).expect("the family exists below the fold");
    let multipliers = floquet(&below, [orbit.theta[0], orbit.p[0], orbit.w[0]])
        .unwrap()
        .multipliers;
    let nearest = multipliers
        .iter()
        .map(|m| (m.re - 1.0).hypot(m.im))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest <= NEAR_ONE, "{multipliers:?}");
    match periodic_orbit(&g, None) {
        Err(SolveError::ContinuationStalled { eta_reached, .. }) => {
            assert!(
                (eta_reached - eta_fold).abs() <= SAME_FOLD * eta_fold,
                "{eta_reached}"
            )
        }
        other => panic!("collocation: {other:?}"),
    }
}

/// Where the CPU time of the listed coverage points goes (`COVERAGE_LIST=i,j,...`, else
/// the first 300): per point, `evaluate_point` and its status, then the stages of
/// `complete_regime` run one by one: RK4 shooting continued in eta (where collocation
/// did not converge) and its verdict, the collocation allowing contact loss (the hybrid
/// model's start where collocation lost contact) and the hybrid model's search from the
/// start `complete_regime` gives it (and the RK4 steps its continuation in eta spent),
/// each with its CPU seconds.
#[test]
#[ignore = "a diagnostic table: cargo test --release --test edges stage_costs -- --ignored --nocapture"]
fn stage_costs_of_listed_points() {
    use bristlebot::orbit::collocation::{periodic_orbit_allowing_contact_loss, Effort};
    use bristlebot::orbit::hybrid::{
        hybrid_attractor_continued_within, MAX_CONTINUATION_RK4_STEPS,
    };
    use bristlebot::orbit::integrated::contact_orbit_by_shooting;
    let listed: std::collections::BTreeSet<usize> = indices_from_env("COVERAGE_LIST", 0..300)
        .into_iter()
        .collect();
    let mut rng = Xorshift(1);
    for i in 0..listed.last().map_or(0, |l| l + 1) {
        let (bot, drive) = rng.point();
        if !listed.contains(&i) {
            continue;
        }
        let (evaluated, evaluate_s) = cost_of(|| evaluate_point(&bot, &drive, None));
        let Ok((report, _)) = evaluated else { continue };
        let g = Groups::new(&bot, report.f_hz, report.eta);
        let mut line = format!(
            "stages at index {i} (eta {:.3}): evaluate_point {evaluate_s:.2} s {}",
            report.eta, report.full.status
        );
        let mut start = None;
        match report.full.status {
            FullStatus::NotConverged => {
                let (shot, s) = cost_of(|| contact_orbit_by_shooting(&g));
                let verdict = match &shot {
                    Ok(o) => {
                        start = Some(o.orbit.y0);
                        format!("orbit n_min {:.3}", o.orbit.n_min)
                    }
                    Err(e) => e.to_string().chars().take(60).collect(),
                };
                line += &format!("; shooting {s:.2} s: {verdict}");
            }
            FullStatus::ContactLost => {
                let (o, s) =
                    cost_of(|| periodic_orbit_allowing_contact_loss(&g, None, Effort::REFERENCE));
                start = o.as_ref().ok().map(|o| [o.theta[0], o.p[0], o.w[0]]);
                line += &format!(
                    "; collocation allowing contact loss {s:.2} s ({})",
                    o.is_ok()
                );
            }
            _ => {}
        }
        if report.full.status != FullStatus::Ok {
            let ((h, spent), s) = cost_of(|| {
                hybrid_attractor_continued_within(&g, start, MAX_CONTINUATION_RK4_STEPS)
            });
            let verdict = match &h {
                Ok(o) => o.regime.to_string(),
                Err(e) => e.to_string().chars().take(50).collect(),
            };
            let from = if start.is_some() { "orbit" } else { "rest" };
            line += &format!(
                "; hybrid from {from} {s:.2} s, continuation {spent} RK4 steps: {verdict}"
            );
        }
        println!("{line}");
    }
}

/// What a smaller LU-work budget of the reference collocation would change at the listed
/// coverage points (`COVERAGE_LIST=i,j,...`, else the first 300): per point, the status,
/// `<w>` and CPU seconds of `evaluate_point` at [`Effort::REFERENCE`] and with its
/// `max_work` set to `COVERAGE_MAX_WORK` (default 3 factorisations), and whether they
/// differ. A diagnostic for issue 15 item 1's cost bound.
///
/// [`Effort::REFERENCE`]: bristlebot::orbit::collocation::Effort::REFERENCE
#[test]
#[ignore = "a diagnostic table: cargo test --release --test edges smaller_work_budget -- --ignored --nocapture"]
fn smaller_work_budget_at_listed_points() {
    use bristlebot::orbit::collocation::Effort;
    use bristlebot::report::point::{evaluate_point_with_effort, BotSummary};
    let max_work: f64 = std::env::var("COVERAGE_MAX_WORK")
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(3.0);
    let smaller = Effort {
        max_work,
        ..Effort::REFERENCE
    };
    let listed: std::collections::BTreeSet<usize> = indices_from_env("COVERAGE_LIST", 0..300)
        .into_iter()
        .collect();
    let mut rng = Xorshift(1);
    let (mut points, mut differ) = (0, 0);
    for i in 0..listed.last().map_or(0, |l| l + 1) {
        let (bot, drive) = rng.point();
        if !listed.contains(&i) {
            continue;
        }
        let Ok(summary) = BotSummary::new(&bot) else {
            continue;
        };
        let run = |effort| {
            cost_of(|| {
                evaluate_point_with_effort(&bot, &summary, &drive, None, effort)
                    .map(|(r, _)| (r.full.status, r.full.mean_w))
            })
        };
        let (reference, reference_s) = run(Effort::REFERENCE);
        let (bounded, bounded_s) = run(smaller);
        let same = reference == bounded;
        points += 1;
        differ += usize::from(!same);
        println!(
            "budget at index {i}: reference {reference:?} {reference_s:.2} s, max_work \
             {max_work} {bounded:?} {bounded_s:.2} s{}",
            if same { "" } else { ": DIFFERS" }
        );
    }
    println!("{differ} of {points} points differ at max_work {max_work}");
}

/// Where the singular force balance is named with n_min below [`NEAR_CONTACT_LOSS`], or
/// contact loss with the force balance's margin near 0 too, the two boundaries end the
/// family of orbits in contact within a few per cent of eta of each other, and which one
/// a continuation names depends on where it stalls (docs/MODEL.md): the message says the
/// other is about as near. The threshold is the
/// one the continuation uses to call contact loss reached; a singular verdict far from
/// contact loss (n_min 0.55, the bot of [`singular_force_balance_is_its_own_status`])
/// does not say it.
#[test]
fn a_boundary_named_with_the_other_as_near_says_both() {
    use bristlebot::error::NEAR_CONTACT_LOSS;
    let singular = |n_min: f64| SolveError::ForceBalanceSingular {
        eta_reached: 1.17,
        eta_target: 1.2,
        margin: 0.09,
        n_max: 3.0,
        n_min,
    };
    const AS_NEAR: &str = "contact loss is about as near";
    let tie = singular(0.9 * NEAR_CONTACT_LOSS).to_string();
    assert!(tie.contains(AS_NEAR), "{tie}");
    assert!(tie.contains("not resolved"), "{tie}");
    let apart = singular(0.55).to_string();
    assert!(!apart.contains(AS_NEAR), "{apart}");
    assert!(apart.contains("beyond the model's reach"), "{apart}");
    let lost_near = SolveError::ContactLost {
        n_min: None,
        eta_reached: 1.1,
        singular_as_near: true,
    }
    .to_string();
    const SINGULAR_AS_NEAR: &str = "the singular force balance is about as near";
    assert!(lost_near.contains(SINGULAR_AS_NEAR), "{lost_near}");
    // Two of the coverage sample's points whose label changed between two runs of the
    // sample (docs/MODEL.md): 3515 (named singular at eta 1.184 with n_min 0.0177) and
    // 5264 (named contact loss at eta 1.116). Whichever boundary is named, the message
    // names the other as about as near.
    for index in [3515, 5264] {
        let (bot, drive) = sample_point(index);
        let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
        complete_regime(&mut report, &bot, None);
        let message = report.full.message.clone().unwrap_or_default();
        match report.full.status {
            FullStatus::ForceBalanceSingular => assert!(message.contains(AS_NEAR), "{message}"),
            FullStatus::ContactLost => assert!(message.contains(SINGULAR_AS_NEAR), "{message}"),
            other => panic!("{index}: {other} ({message})"),
        }
    }
}
