//! Command-line front end: `bristlebot point`, `inversion`, `design` and `sensitivities`
//! (JSON), `bristlebot curve` (CSV, also against any parameter with `--vary`) and
//! `bristlebot map` (CSV over two parameters).

use bristlebot::cli::{
    design_json, help, inversion_json, parse_invocation, sensitivities_json, Command,
    DesignCommand, DesignOutcome, Invocation, MapCommand, OptimizeCommand, VaryRequest,
};
use bristlebot::jobs::map::{cli_base, solve_map, MapSpec};
use bristlebot::jobs::optimize::{optimize, OptimizeProgress};
use bristlebot::jobs::{axis_csv, axis_points};
use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::PeriodicOrbit;
use bristlebot::orbit::hybrid::State;
use bristlebot::orbit::shooting::periodic_orbit_shooting;
use bristlebot::report::hopping::cli_point_report;
use bristlebot::report::orbits::all_motions;
use bristlebot::report::point::{FrictionLaw, PointReport, CSV_HEADER};
use bristlebot::report::sweep::frequency_sweep_with_hopping;
use bristlebot::{Amplitude, BotParams, Drive};
use serde_json::{json, Value};
use std::io::{IsTerminal, Write};
use std::process::ExitCode;

/// RK4 steps per period for `point --check`.
const CHECK_STEPS: usize = 20_000;

fn fail(message: &str) -> ExitCode {
    eprintln!("bristlebot: {message}");
    ExitCode::from(2)
}

fn orbit_json(orbit: &PeriodicOrbit) -> Value {
    json!({
        "tau": orbit.tau, "theta": orbit.theta, "p": orbit.p, "w": orbit.w, "n": orbit.n,
        "harmonics": orbit.harmonics, "spectral_tail": orbit.spectral_tail,
    })
}

/// `point --all-orbits`: every orbit in contact at the point, or `{"error": ...}`.
fn orbits_json(
    bot: &BotParams,
    drive: &Drive,
    known: Option<&PeriodicOrbit>,
    motion: Option<State>,
) -> Value {
    match all_motions(bot, drive, known, motion) {
        Ok(all) => serde_json::to_value(&all.orbits).unwrap_or(Value::Null),
        Err(e) => json!({ "error": e.to_string() }),
    }
}

fn curve_csv(rows: &[PointReport], bot: &BotParams) -> String {
    let law = FrictionLaw::of(bot.friction_limit).csv_comment();
    let mut out = format!("{law}{CSV_HEADER}\n");
    for r in rows {
        out.push_str(&r.csv_row());
        out.push('\n');
    }
    out
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let command = match parse_invocation(&args) {
        Ok(Invocation::Run(c)) => c,
        Ok(Invocation::Design(d)) => return run_design(d),
        Ok(Invocation::Vary(v)) => return run_vary(&v),
        Ok(Invocation::Map(m)) => return run_map(&m),
        Ok(Invocation::Optimize(o)) => return run_optimize(&o),
        Err(e) => return fail(&e.to_string()),
    };
    let text = match command {
        Command::Help => help(),
        Command::Point {
            bot,
            freq_hz,
            amplitude,
            check,
            orbit,
            contact_limit,
            all_orbits,
        } => {
            let drive = Drive { freq_hz, amplitude };
            let (report, solved, motion) = match cli_point_report(&bot, &drive) {
                Ok(point) => (point.report, point.solved, point.hybrid_start),
                Err(e) => return fail(&e.to_string()),
            };
            let mut value = match serde_json::to_value(&report) {
                Ok(v) => v,
                Err(e) => return fail(&format!("internal error: {e}")),
            };
            if orbit {
                value["orbit"] = solved.as_ref().map(orbit_json).unwrap_or(Value::Null);
            }
            if contact_limit {
                let g = Groups::new(&bot, freq_hz, report.eta);
                value["contact_limit"] = match bristlebot::orbit::contact_limit::contact_limit(
                    &g,
                    bristlebot::orbit::contact_limit::ETA_TOLERANCE,
                ) {
                    Ok(c) => json!({
                        "eta_max": c.eta_max,
                        "limit_kind": c.limit_kind.map(|k| k.as_str()),
                        "amplitude_max_mm": c.eta_max.map(|e| Amplitude::Eta(e).amplitude_mm_at(freq_hz, bot.gravity)),
                        "eta_linear": c.eta_linear,
                        "evaluations": c.evaluations,
                        "method": c.method,
                    }),
                    Err(e) => json!({ "error": e.to_string() }),
                };
            }
            if all_orbits {
                value["orbits"] = orbits_json(&bot, &drive, solved.as_ref(), motion);
            }
            if check {
                let g = Groups::new(&bot, freq_hz, report.eta);
                value["check"] = match periodic_orbit_shooting(&g, CHECK_STEPS) {
                    Ok(s) => json!({
                        "method": "shooting, RK4", "steps_per_period": CHECK_STEPS,
                        "mean_w": s.mean_w, "n_min": s.n_min, "residual": s.residual,
                        "iterations": s.iterations,
                    }),
                    Err(e) => json!({ "method": "shooting, RK4", "error": e.to_string() }),
                };
            }
            format!("{value:#}\n")
        }
        Command::Curve {
            bot,
            amplitude,
            frequencies,
        } => match frequency_sweep_with_hopping(&bot, amplitude, &frequencies) {
            Ok(rows) => curve_csv(&rows, &bot),
            Err(e) => return fail(&e.to_string()),
        },
    };
    print(&text)
}

/// Run `inversion` or `design` and print its JSON.
fn run_design(command: DesignCommand) -> ExitCode {
    let text = match command {
        DesignCommand::Inversion {
            bot,
            amplitude,
            f_min_hz,
            f_max_hz,
        } => match inversion_json(&bot, amplitude, (f_min_hz, f_max_hz)) {
            Ok(json) => json,
            Err(e) => return fail(&e),
        },
        DesignCommand::Design(request) => match design_json(&request) {
            DesignOutcome::Solved(json) => json,
            DesignOutcome::Unsolved(e) => return fail(&e.to_string()),
        },
        DesignCommand::Sensitivities(request) => match sensitivities_json(&request) {
            Ok(json) => json,
            Err(e) => return fail(&e),
        },
    };
    print(&text)
}

/// Run `curve --vary`: build the points (checked, naming the parameter) and print the CSV.
fn run_vary(r: &VaryRequest) -> ExitCode {
    let range = (r.from, r.to, r.points);
    let (parameter, points) = match axis_points(&r.name, range, r.bot, r.freq_hz, r.amplitude) {
        Ok(p) => p,
        Err(e) => {
            return fail(&format!(
                "--vary {}",
                e.to_string().replace(char::is_control, " ")
            ))
        }
    };
    match axis_csv(parameter, &points) {
        Ok(csv) => print(&csv),
        Err(e) => fail(&e.to_string()),
    }
}

/// Run `map`: every cell on every core (rows interleaved among the threads), the CSV on
/// stdout, and progress on stderr when stderr is a terminal.
fn run_map(command: &MapCommand) -> ExitCode {
    let base = cli_base(&command.bot, command.amplitude, command.freq_hz);
    let spec = match MapSpec::parse(&command.x, &command.y, base) {
        Ok(spec) => spec,
        Err(e) => return fail(&e.to_string()),
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let total = spec.cell_count();
    let show = std::io::stderr().is_terminal();
    let progress = |done: usize| {
        if show && (done % 64 == 0 || done == total) {
            eprint!("\rbristlebot map: {done} of {total} cells on {threads} threads");
            if done == total {
                eprintln!();
            }
        }
    };
    let grid = solve_map(&spec, threads, &progress);
    print(&grid.to_csv())
}

/// Run `optimize` and print its JSON: the request's objective and frequency, then the
/// optimum ([`Optimum`]).
fn run_optimize(command: &OptimizeCommand) -> ExitCode {
    let request = match command.request() {
        Ok(r) => r,
        Err(e) => return fail(&e.to_string()),
    };
    let show = std::io::stderr().is_terminal();
    let mut progress = |p: OptimizeProgress| {
        if show {
            eprint!(
                "\rbristlebot optimize: {:?}, {} of {} scanned, {} orbits",
                p.phase, p.scanned, p.scan_total, p.orbits_solved
            );
        }
    };
    let optimum = match optimize(&request, &mut progress) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    if show {
        eprintln!();
    }
    let mut value = match serde_json::to_value(&optimum) {
        Ok(v) => v,
        Err(e) => return fail(&format!("internal error: {e}")),
    };
    value["frequency"] = serde_json::to_value(request.frequency).unwrap_or(Value::Null);
    value["constraints"] = serde_json::to_value(request.constraints).unwrap_or(Value::Null);
    value["active_constraints_text"] = optimum
        .active_constraints
        .iter()
        .map(|c| Value::from(c.text()))
        .collect();
    print(&format!("{value:#}\n"))
}

/// Write `text` to stdout.
fn print(text: &str) -> ExitCode {
    let mut stdout = std::io::stdout().lock();
    if stdout
        .write_all(text.as_bytes())
        .and_then(|_| stdout.flush())
        .is_err()
    {
        // A closed pipe (e.g. `| head`) is not an error worth a backtrace.
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
