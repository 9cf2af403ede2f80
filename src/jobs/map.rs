//! The design map: the full model's mean velocity over two varied parameters at once, the
//! others held as set (the page's `#map` panel and `bristlebot map`).
//!
//! A [`MapSpec`] is two [`ParameterRange`]s (x across, y up) and the base [`Settings`].
//! Cells are solved row by row (y fixed, x varying) with continuation along the row
//! ([`SweepJob::along`] at interactive effort), so each orbit seeds its right-hand
//! neighbour. A cell whose inputs are impossible (bristles that collapse, an eta out of
//! range) is a cell with status [`FullStatus::Invalid`], never an error for the whole map.
//!
//! The page computes a coarse pass first ([`MapPass::Coarse`]: an 8x8 subset of the grid,
//! see [`coarse_indices`]), then the rest ([`MapPass::Fine`]); in each pass the rows are
//! dealt out to the workers interleaved ([`MapSpec::share`]: worker i of N takes rows i,
//! i+N, ...), so the costly rows (near resonance, when y is the frequency) are shared.

use serde::Serialize;
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::settings::Settings;
use super::vary::{settings_at, ParameterRange, VariedParameter, VaryError};
use crate::draw::map::{MapAxis, MapData, MapShade};
use crate::error::ParamError;
use crate::model::params::{Amplitude, BotUi};
use crate::model::registry::{MapRange, SettingKey};
use crate::report::point::{BotSummary, FrictionLaw, FullStatus, PointReport};
use crate::report::sweep::{SweepJob, SweepPoint};
use crate::report::Units;

/// Points along each axis of the page's map.
pub const PAGE_POINTS: usize = 64;

/// Points along each axis of the coarse first pass.
pub const COARSE_POINTS: usize = 8;

/// Numbers in one cell record ([`MapCell::to_record`]).
pub const RECORD_LEN: usize = 6;

/// The grid indices of the coarse pass along an axis of `points` points: [`COARSE_POINTS`]
/// indices spread evenly from the first to the last (every index when there are fewer).
/// For 64 points they are 0, 9, 18, ..., 63, exactly on the fine grid.
pub fn coarse_indices(points: usize) -> Vec<usize> {
    if points <= COARSE_POINTS {
        return (0..points).collect();
    }
    let last = (points - 1) as f64;
    let steps = (COARSE_POINTS - 1) as f64;
    (0..COARSE_POINTS)
        .map(|i| (i as f64 * last / steps).round() as usize)
        .collect()
}

/// Which part of the grid a pass solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapPass {
    /// The coarse rows' coarse cells ([`coarse_indices`] along both axes).
    Coarse,
    /// Every cell the coarse pass did not solve.
    Fine,
    /// Every cell (the CLI's single pass).
    All,
}

impl MapPass {
    /// The pass numbered `code` (0 coarse, 1 fine, 2 all), as the page's workers name it.
    pub fn from_code(code: u32) -> Option<MapPass> {
        match code {
            0 => Some(MapPass::Coarse),
            1 => Some(MapPass::Fine),
            2 => Some(MapPass::All),
            _ => None,
        }
    }
}

/// The cells of one row to solve, in order of x (the continuation's direction).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowTask {
    /// The row: the index along y.
    pub iy: usize,
    /// The cells of the row: indices along x, increasing.
    pub ixs: Vec<usize>,
}

/// Two varied parameters with their ranges, and the settings that hold the others.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    /// The parameter across (columns).
    pub x: ParameterRange,
    /// The parameter up (rows).
    pub y: ParameterRange,
    /// The settings of every other parameter (and of the held amplitude).
    pub base: Settings,
}

impl MapSpec {
    /// A map of `x` across and `y` up over `base`; the two parameters must differ.
    pub fn new(x: ParameterRange, y: ParameterRange, base: Settings) -> Result<Self, MapError> {
        if x.parameter == y.parameter {
            return Err(MapError::SameParameter(x.parameter));
        }
        Ok(MapSpec { x, y, base })
    }

    /// The map of the CLI's `--x` and `--y` specs (`NAME:FROM:TO:POINTS`) over `base`.
    pub fn parse(x: &str, y: &str, base: Settings) -> Result<Self, MapError> {
        let axis = |flag: &'static str, spec: &str| {
            ParameterRange::parse(spec).map_err(|error| MapError::Axis { flag, error })
        };
        MapSpec::new(axis("--x", x)?, axis("--y", y)?, base)
    }

    /// The page's map of axis `x` across and `y` up over `settings`, `points` by
    /// `points`: each a URL key (over its [`page_range`]) or `KEY:FROM:TO` ([`page_axis`]).
    pub fn page(settings: &Settings, x: &str, y: &str, points: usize) -> Result<Self, MapError> {
        MapSpec::new(
            page_axis(x, settings, points)?,
            page_axis(y, settings, points)?,
            settings.clone(),
        )
    }

    /// Cells along x and along y.
    pub fn size(&self) -> (usize, usize) {
        (self.x.points, self.y.points)
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.x.points * self.y.points
    }

    /// The settings of cell (ix, iy) (unchecked).
    pub fn settings_at(&self, ix: usize, iy: usize) -> Settings {
        let (xs, ys) = (self.x.values(), self.y.values());
        self.settings_of(xs[ix], ys[iy])
    }

    fn settings_of(&self, x: f64, y: f64) -> Settings {
        let at_x = settings_at(&self.base, self.x.parameter, x);
        settings_at(&at_x, self.y.parameter, y)
    }

    /// The sweep point of a cell, checked as [`SweepJob::along`] checks it (the bot, the
    /// collapse of its bristles, the amplitude and eta), or why it is invalid.
    fn point(&self, x: f64, y: f64) -> Result<SweepPoint, ParamError> {
        let settings = self.settings_of(x, y);
        let bot = settings.validate()?;
        let drive = crate::model::params::Drive {
            freq_hz: settings.freq_hz(),
            amplitude: settings.amplitude(),
        };
        drive.amplitude.validate()?;
        drive.eta(&bot)?;
        BotSummary::new(&bot)?;
        Ok(SweepPoint {
            bot,
            drive,
            value: x,
        })
    }

    /// What identifies the map's cells: the base settings without the two varied values
    /// (they are overwritten at every cell) and units, and both ranges as text. Two specs
    /// with the same identity have the same cells, so the page keeps a map when only the
    /// current design moves within it (the page's key of a map is made from these).
    pub fn identity(&self) -> (Settings, String) {
        let mut neutral = self.settings_of(self.x.from, self.y.from);
        neutral.units = Units::MmPerS;
        let range = |r: &ParameterRange| {
            let scale = if r.log { ":log" } else { "" };
            format!(
                "{}:{}:{}:{}{scale}",
                r.parameter.url_key(),
                r.from,
                r.to,
                r.points
            )
        };
        (neutral, format!("{}|{}", range(&self.x), range(&self.y)))
    }

    /// Whether `settings` is a design on this map: the same settings but for the two mapped
    /// values (and the units), so that the map's cells are its neighbours (a pinned design
    /// or an optimum with another mass is not on a map of k and alpha).
    pub fn holds(&self, settings: &Settings) -> bool {
        let other = MapSpec {
            base: settings.clone(),
            ..self.clone()
        };
        other.identity().0 == self.identity().0
    }

    /// The rows of `pass`, each with the cells of that pass in increasing x.
    pub fn pass_tasks(&self, pass: MapPass) -> Vec<RowTask> {
        let (nx, ny) = self.size();
        let (cx, cy) = (coarse_indices(nx), coarse_indices(ny));
        (0..ny)
            .filter_map(|iy| {
                let coarse_row = cy.contains(&iy);
                let ixs: Vec<usize> = match pass {
                    MapPass::All => (0..nx).collect(),
                    MapPass::Coarse if coarse_row => cx.clone(),
                    MapPass::Coarse => Vec::new(),
                    MapPass::Fine => (0..nx)
                        .filter(|ix| !(coarse_row && cx.contains(ix)))
                        .collect(),
                };
                (!ixs.is_empty()).then_some(RowTask { iy, ixs })
            })
            .collect()
    }

    /// Worker `worker`'s share of `pass` among `workers`: the pass's rows `worker`,
    /// `worker + workers`, ... (interleaved, so that costly rows are spread).
    pub fn share(&self, pass: MapPass, worker: usize, workers: usize) -> Vec<RowTask> {
        let workers = workers.max(1);
        self.pass_tasks(pass)
            .into_iter()
            .enumerate()
            .filter(|(j, _)| j % workers == worker)
            .map(|(_, task)| task)
            .collect()
    }

    /// The CSV header: the two varied parameters' columns, then the cell's values.
    pub fn csv_header(&self) -> String {
        format!(
            "{},{},mean_w,mean_velocity_mm_s,n_min,status",
            self.x.parameter.column_name(),
            self.y.parameter.column_name()
        )
    }

    /// The cell at grid indices (ix, iy) of a record ([`MapCell::to_record`]) from a
    /// worker (untrusted: indices in the grid, a known status, numbers where they belong).
    pub fn cell_from_record(&self, r: &[f64]) -> Result<MapCell, MapError> {
        let bad = |what: &str| MapError::Record(what.to_string());
        let [ix, iy, mean_w, velocity, n_min, status] = r[..] else {
            return Err(bad("a record of the wrong length"));
        };
        let index = |v: f64, n: usize| {
            (v >= 0.0 && v.fract() == 0.0 && v < n as f64)
                .then_some(v as usize)
                .ok_or_else(|| bad("a cell outside the grid"))
        };
        let (ix, iy) = (index(ix, self.x.points)?, index(iy, self.y.points)?);
        let status = status_from_code(status).ok_or_else(|| bad("an unknown status"))?;
        let opt = |v: f64| v.is_finite().then_some(v);
        let ok = status == FullStatus::Ok;
        if ok != (mean_w.is_finite() && velocity.is_finite()) {
            return Err(bad("a mean velocity that does not match its status"));
        }
        Ok(MapCell {
            ix,
            iy,
            x: self.x.values()[ix],
            y: self.y.values()[iy],
            status,
            mean_w: opt(mean_w),
            mean_velocity_mm_s: opt(velocity),
            n_min: opt(n_min),
        })
    }
}

/// The range the page maps a parameter over, `points` points: the registry's map range,
/// which is the slider's range (the chart's frequency range for f), spaced evenly in the
/// logarithm for k, M and mu ([`VariedParameter::logarithmic`]).
pub fn page_range(
    parameter: VariedParameter,
    settings: &Settings,
    points: usize,
) -> ParameterRange {
    let setting = parameter.key().setting();
    let (from, to) = match setting.map_range {
        Some(MapRange::Between(from, to)) => (from, to),
        Some(MapRange::ChartFrequencies) => (settings.f_min_hz, settings.f_max_hz),
        None => setting.page_range(),
    };
    let points = points.clamp(2, super::vary::POINTS_RANGE.1);
    let fallback = || {
        let from = parameter.key().range().min.max(1.0);
        ParameterRange {
            parameter,
            from,
            to: from * 10.0,
            points,
            log: false,
        }
    };
    ParameterRange::new(parameter, from, to, points)
        .and_then(|r| r.spaced(parameter.logarithmic()))
        .unwrap_or_else(|_| fallback())
}

/// The page's axis of text `axis`: a URL key (`k`: the parameter over its [`page_range`])
/// or `KEY:FROM:TO` (that range, on a log scale for k, M and mu), `points` points.
pub fn page_axis(
    axis: &str,
    settings: &Settings,
    points: usize,
) -> Result<ParameterRange, MapError> {
    let unknown = || MapError::UnknownParameter {
        given: axis.to_string(),
    };
    let parts: Vec<&str> = axis.split(':').collect();
    let parameter = VariedParameter::from_url_key(parts[0]).ok_or_else(unknown)?;
    if parts.len() == 1 {
        return Ok(page_range(parameter, settings, points));
    }
    let [_, from, to] = parts[..] else {
        return Err(unknown());
    };
    let number = |t: &str| t.trim().parse::<f64>().map_err(|_| unknown());
    let (from, to) = (number(from)?, number(to)?);
    let points = points.clamp(2, super::vary::POINTS_RANGE.1);
    ParameterRange::new(parameter, from.min(to), from.max(to), points)
        .and_then(|r| r.spaced(parameter.logarithmic()))
        .map_err(|error| MapError::Axis {
            flag: "mapx/mapy",
            error,
        })
}

/// The map of the CLI: the bot flags (ranges checked, collapse not: that is per cell),
/// the held amplitude and the frequency used when f is not varied.
pub fn cli_base(bot: &BotUi, amplitude: Amplitude, freq_hz: f64) -> Settings {
    let mut s = Settings::default();
    let values = [
        (SettingKey::Mass, bot.mass_g),
        (SettingKey::Length, bot.length_mm),
        (SettingKey::Friction, bot.mu),
        (SettingKey::Stiffness, bot.stiffness_mnm),
        (SettingKey::Angle, bot.alpha_deg),
        (SettingKey::Gravity, bot.gravity),
        (SettingKey::FrictionLimit, bot.friction_limit),
        (SettingKey::Frequency, freq_hz),
    ];
    for (key, value) in values {
        s.set(key, value);
    }
    match amplitude {
        Amplitude::Eta(eta) => {
            s.set_mode(super::settings::AmplitudeMode::Eta);
            s.set(SettingKey::Eta, eta);
        }
        Amplitude::ShakerMm(a) => {
            s.set_mode(super::settings::AmplitudeMode::ShakerMm);
            s.set(SettingKey::Amplitude, a);
        }
    }
    s
}

/// The status of a record's code (0 ok, 1 contact lost, 2 not converged, 3 invalid,
/// 4 force balance singular, 5 jamming, 6 the bristle reaching the shaker: the full
/// curve's records use the same codes).
fn status_from_code(code: f64) -> Option<FullStatus> {
    [
        FullStatus::Ok,
        FullStatus::ContactLost,
        FullStatus::NotConverged,
        FullStatus::Invalid,
        FullStatus::ForceBalanceSingular,
        FullStatus::Jamming,
        FullStatus::BristleReachesShaker,
    ]
    .into_iter()
    .find(|s| status_code(*s) == code)
}

/// The record code of a status (see [`status_from_code`]).
fn status_code(status: FullStatus) -> f64 {
    match status {
        FullStatus::Ok => 0.0,
        FullStatus::ContactLost => 1.0,
        FullStatus::NotConverged => 2.0,
        FullStatus::Invalid => 3.0,
        FullStatus::ForceBalanceSingular => 4.0,
        FullStatus::Jamming => 5.0,
        FullStatus::BristleReachesShaker => 6.0,
    }
}

/// One solved cell of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    /// Index along x.
    pub ix: usize,
    /// Index along y.
    pub iy: usize,
    /// The x parameter's value, in its unit.
    pub x: f64,
    /// The y parameter's value, in its unit.
    pub y: f64,
    /// What became of the full model here ([`FullStatus::Invalid`]: impossible inputs).
    pub status: FullStatus,
    /// The orbit's mean velocity `<w>` (normalised), when in contact.
    pub mean_w: Option<f64>,
    /// The mean velocity (mm/s), when in contact.
    pub mean_velocity_mm_s: Option<f64>,
    /// The orbit's smallest normal force n = N/(M g), when an orbit was found.
    pub n_min: Option<f64>,
}

impl MapCell {
    fn from_report(ix: usize, iy: usize, (x, y): (f64, f64), r: &PointReport) -> Self {
        MapCell {
            ix,
            iy,
            x,
            y,
            status: r.full.status,
            mean_w: r.full.mean_w,
            mean_velocity_mm_s: r.full.mean_velocity_mm_s,
            n_min: r.full.n_min,
        }
    }

    fn invalid(ix: usize, iy: usize, (x, y): (f64, f64)) -> Self {
        MapCell {
            ix,
            iy,
            x,
            y,
            status: FullStatus::Invalid,
            mean_w: None,
            mean_velocity_mm_s: None,
            n_min: None,
        }
    }

    /// The cell as [`RECORD_LEN`] numbers: ix, iy, `<w>`, mm/s, n_min (NaN where there is
    /// none) and the status code (0 ok, 1 contact lost, 2 not converged, 3 invalid).
    pub fn to_record(&self) -> [f64; RECORD_LEN] {
        let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
        [
            self.ix as f64,
            self.iy as f64,
            nan(self.mean_w),
            nan(self.mean_velocity_mm_s),
            nan(self.n_min),
            status_code(self.status),
        ]
    }

    /// One CSV row in the order of [`MapSpec::csv_header`]; missing values are empty.
    pub fn csv_row(&self) -> String {
        use crate::format::{csv, csv_opt as opt};
        format!(
            "{},{},{},{},{},{}",
            csv(self.x),
            csv(self.y),
            opt(self.mean_w),
            opt(self.mean_velocity_mm_s),
            opt(self.n_min),
            self.status
        )
    }
}

/// The row being solved: its continued sweep over a run of valid cells, and what follows.
#[derive(Debug, Clone)]
enum Pending {
    /// A cell whose inputs are impossible.
    Invalid(usize),
    /// Consecutive valid cells (indices along x) and the sweep along them.
    Run(Vec<usize>, Box<SweepJob>),
}

/// Solves a list of row tasks one cell at a time (a worker's share, or a CLI thread's).
#[derive(Debug, Clone)]
pub struct MapShareSolver {
    spec: MapSpec,
    xs: Vec<f64>,
    ys: Vec<f64>,
    tasks: std::vec::IntoIter<RowTask>,
    /// The current row and its pending parts, in order.
    row: Option<(usize, std::collections::VecDeque<Pending>)>,
    remaining: usize,
}

impl MapShareSolver {
    /// A solver for `tasks` of `spec`.
    pub fn new(spec: &MapSpec, tasks: Vec<RowTask>) -> Self {
        MapShareSolver {
            xs: spec.x.values(),
            ys: spec.y.values(),
            spec: spec.clone(),
            remaining: tasks.iter().map(|t| t.ixs.len()).sum(),
            tasks: tasks.into_iter(),
            row: None,
        }
    }

    /// Cells not solved yet.
    pub fn remaining(&self) -> usize {
        self.remaining
    }

    /// The pending parts of row `task`: runs of valid cells, each one continued sweep.
    fn plan(&self, task: &RowTask) -> std::collections::VecDeque<Pending> {
        let y = self.ys[task.iy];
        let mut parts = std::collections::VecDeque::new();
        let mut run: (Vec<usize>, Vec<SweepPoint>) = (Vec::new(), Vec::new());
        let close = |run: &mut (Vec<usize>, Vec<SweepPoint>),
                     parts: &mut std::collections::VecDeque<Pending>| {
            if run.0.is_empty() {
                return;
            }
            let (ixs, points) = std::mem::take(run);
            match SweepJob::along(&points) {
                Ok(job) => parts.push_back(Pending::Run(ixs, Box::new(job.interactive()))),
                Err(_) => parts.extend(ixs.into_iter().map(Pending::Invalid)),
            }
        };
        for &ix in &task.ixs {
            match self.spec.point(self.xs[ix], y) {
                Ok(p) => {
                    run.0.push(ix);
                    run.1.push(p);
                }
                Err(_) => {
                    close(&mut run, &mut parts);
                    parts.push_back(Pending::Invalid(ix));
                }
            }
        }
        close(&mut run, &mut parts);
        parts
    }

    /// Solve the next cell of the share; `None` once every cell is done.
    pub fn solve_next(&mut self) -> Option<MapCell> {
        loop {
            if self.row.as_ref().is_none_or(|(_, parts)| parts.is_empty()) {
                let task = self.tasks.next()?;
                self.row = Some((task.iy, self.plan(&task)));
                continue;
            }
            let (iy, parts) = self.row.as_mut()?;
            let iy = *iy;
            let y = self.ys[iy];
            let cell = match parts.front_mut()? {
                Pending::Invalid(ix) => {
                    let ix = *ix;
                    parts.pop_front();
                    MapCell::invalid(ix, iy, (self.xs[ix], y))
                }
                Pending::Run(ixs, job) => {
                    let done = job.reports().len();
                    let ix = ixs[done];
                    let cell = if job.step() {
                        job.reports().last().map(|r| {
                            let cell = MapCell::from_report(ix, iy, (self.xs[ix], y), r);
                            retried(&self.spec, cell)
                        })
                    } else {
                        None
                    };
                    let finished = job.is_done() || cell.is_none();
                    let cell = cell.unwrap_or_else(|| MapCell::invalid(ix, iy, (self.xs[ix], y)));
                    if finished {
                        // A sweep that stopped early leaves its other cells invalid.
                        let rest: Vec<usize> = ixs[done + 1..].to_vec();
                        parts.pop_front();
                        for ix in rest.into_iter().rev() {
                            parts.push_front(Pending::Invalid(ix));
                        }
                    }
                    cell
                }
            };
            self.remaining = self.remaining.saturating_sub(1);
            return Some(cell);
        }
    }
}

/// A cell whose continued solve did not converge (at interactive effort, which bounds the
/// harmonics) solved again afresh as `bristlebot point` solves it (reference effort, from
/// the loaded linear guess): near contact loss the bounded solve can give up where the
/// full one finds the orbit or its contact loss. Rare (3 of the 4096 cells of the
/// prototype's f x alpha map), so its cost does not matter.
fn retried(spec: &MapSpec, cell: MapCell) -> MapCell {
    if cell.status != FullStatus::NotConverged {
        return cell;
    }
    let Ok(p) = spec.point(cell.x, cell.y) else {
        return cell;
    };
    match crate::report::point::evaluate_point(&p.bot, &p.drive, None) {
        Ok((report, _)) => MapCell::from_report(cell.ix, cell.iy, (cell.x, cell.y), &report),
        Err(_) => cell,
    }
}

/// The cells of a map as they arrive, in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct MapGrid {
    /// What the map is of.
    pub spec: MapSpec,
    /// Cell (ix, iy) at `iy * nx + ix`, `None` until solved.
    cells: Vec<Option<MapCell>>,
    solved: usize,
}

impl MapGrid {
    /// An empty map of `spec`.
    pub fn new(spec: MapSpec) -> Self {
        MapGrid {
            cells: vec![None; spec.cell_count()],
            spec,
            solved: 0,
        }
    }

    /// Put `cell` in its place (a cell solved twice keeps the last).
    pub fn insert(&mut self, cell: MapCell) {
        let i = cell.iy * self.spec.x.points + cell.ix;
        if let Some(slot) = self.cells.get_mut(i) {
            if slot.is_none() {
                self.solved += 1;
            }
            *slot = Some(cell);
        }
    }

    /// Cell (ix, iy), if solved.
    pub fn cell(&self, ix: usize, iy: usize) -> Option<&MapCell> {
        if ix >= self.spec.x.points {
            return None;
        }
        self.cells.get(iy * self.spec.x.points + ix)?.as_ref()
    }

    /// Cells solved so far.
    pub fn solved(&self) -> usize {
        self.solved
    }

    /// The fraction of the cells solved, 0 to 1.
    pub fn progress(&self) -> f64 {
        self.solved as f64 / self.cells.len().max(1) as f64
    }

    /// Whether every cell is solved.
    pub fn is_complete(&self) -> bool {
        self.solved == self.cells.len()
    }

    /// Every solved cell, in grid order (rows of increasing y, each of increasing x).
    pub fn solved_cells(&self) -> impl Iterator<Item = &MapCell> {
        self.cells.iter().flatten()
    }

    /// The solved cells as CSV (the friction law's line where the friction limit is set or
    /// varied, [`FrictionLaw::csv_comment`]; the header, then one row per cell in grid
    /// order).
    pub fn to_csv(&self) -> String {
        let varied = [self.spec.x.parameter, self.spec.y.parameter]
            .contains(&VariedParameter::FrictionLimit);
        let limit = self.spec.base.get(SettingKey::FrictionLimit);
        let law = match varied {
            true => FrictionLaw::LimitVaried,
            false => FrictionLaw::of((limit != crate::model::registry::ABSENT).then_some(limit)),
        };
        let mut out = law.csv_comment();
        out.push_str(&self.spec.csv_header());
        out.push('\n');
        for cell in self.solved_cells() {
            out.push_str(&cell.csv_row());
            out.push('\n');
        }
        out
    }
}

/// The axis titles of a mapped parameter, longest first, with its unit.
pub fn axis_titles(parameter: VariedParameter) -> Vec<String> {
    parameter.key().setting().map_titles()
}

impl MapGrid {
    /// What the map drawing shows: each cell's value in `units` or its status; a cell not
    /// solved yet shows the nearest cell of the coarse pass, when that one is solved (the
    /// 8x8 preview), else nothing. `current` is the design marked (x, y).
    pub fn draw_data(&self, units: Units, current: Option<(f64, f64)>) -> MapData {
        let (nx, ny) = self.spec.size();
        let (cx, cy) = (coarse_indices(nx), coarse_indices(ny));
        let nearest = |coarse: &[usize], i: usize| {
            coarse
                .iter()
                .copied()
                .min_by_key(|&c| c.abs_diff(i))
                .unwrap_or(i)
        };
        let shade = |cell: Option<&MapCell>| match cell {
            None => MapShade::Pending,
            Some(c) => match (c.status, units) {
                (FullStatus::Ok, Units::MmPerS) => c
                    .mean_velocity_mm_s
                    .map_or(MapShade::Pending, MapShade::Value),
                (FullStatus::Ok, Units::Normalised) => {
                    c.mean_w.map_or(MapShade::Pending, MapShade::Value)
                }
                (FullStatus::ContactLost, _) => MapShade::ContactLost,
                // Jamming is the singular force balance under the friction limit; an
                // orbit whose bristle reaches the shaker is no valid motion of the model.
                (FullStatus::ForceBalanceSingular | FullStatus::Jamming, _) => {
                    MapShade::ForceBalanceSingular
                }
                (FullStatus::BristleReachesShaker, _) => MapShade::Invalid,
                (FullStatus::NotConverged, _) => MapShade::NotConverged,
                (FullStatus::Invalid, _) => MapShade::Invalid,
            },
        };
        let mut cells = Vec::with_capacity(nx * ny);
        for iy in 0..ny {
            for ix in 0..nx {
                let cell = self
                    .cell(ix, iy)
                    .or_else(|| self.cell(nearest(&cx, ix), nearest(&cy, iy)));
                cells.push(shade(cell));
            }
        }
        let axis = |r: &ParameterRange| MapAxis {
            from: r.from,
            to: r.to,
            titles: axis_titles(r.parameter),
            log: r.log,
        };
        MapData {
            x: axis(&self.spec.x),
            y: axis(&self.spec.y),
            nx,
            ny,
            cells,
            units,
            current,
            marks: Vec::new(),
            progress: self.progress(),
        }
    }
}

/// What the page's read-out says about one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapReadout {
    /// The x parameter's value.
    pub x: f64,
    /// The y parameter's value.
    pub y: f64,
    /// The cell's status (`ok`, `contact_lost`, `not_converged`, `invalid`), or
    /// `pending` when it is not solved yet.
    pub status: String,
    /// `<w>`, when in contact.
    pub mean_w: Option<f64>,
    /// The mean velocity (mm/s), when in contact.
    pub mean_velocity_mm_s: Option<f64>,
    /// n_min, when an orbit was found.
    pub n_min: Option<f64>,
    /// The read-out as one line of text.
    pub text: String,
}

/// A number for a read-out: four significant digits.
fn readout_number(v: f64) -> String {
    crate::format::significant(v, 4)
}

impl MapGrid {
    /// The read-out of cell (ix, iy), `None` outside the grid.
    pub fn readout(&self, ix: usize, iy: usize) -> Option<MapReadout> {
        let (nx, ny) = self.spec.size();
        if ix >= nx || iy >= ny {
            return None;
        }
        let (x, y) = (self.spec.x.values()[ix], self.spec.y.values()[iy]);
        let coordinate = |r: &ParameterRange, v: f64| {
            let symbol = r.parameter.key().setting().symbol;
            match r.parameter.unit() {
                "" => format!("{symbol} = {}", readout_number(v)),
                u => format!("{symbol} = {} {u}", readout_number(v)),
            }
        };
        let at = format!(
            "{}, {}",
            coordinate(&self.spec.x, x),
            coordinate(&self.spec.y, y)
        );
        let cell = self.cell(ix, iy);
        let what = match cell {
            None => "not computed yet".to_string(),
            Some(c) => match (c.status, c.mean_velocity_mm_s, c.mean_w) {
                (FullStatus::Ok, Some(v), Some(w)) => format!(
                    "{} mm/s {} (⟨w⟩ = {}), n_min = {}",
                    readout_number(v),
                    if v >= 0.0 { "forward" } else { "backward" },
                    readout_number(w),
                    c.n_min.map_or("–".into(), readout_number)
                ),
                (FullStatus::ContactLost, ..) => "contact lost: the bot hops".to_string(),
                (FullStatus::Invalid, ..) => "impossible: the bristles collapse".to_string(),
                (FullStatus::ForceBalanceSingular, ..) => {
                    "the force balance becomes singular: beyond the model's reach".to_string()
                }
                (FullStatus::Jamming, ..) => {
                    "the bristles jam against the shaker: no motion".to_string()
                }
                (FullStatus::BristleReachesShaker, ..) => {
                    "the body would reach the shaker: no motion".to_string()
                }
                _ => "the solver did not converge".to_string(),
            },
        };
        Some(MapReadout {
            x,
            y,
            status: cell.map_or("pending".to_string(), |c| c.status.as_str().to_string()),
            mean_w: cell.and_then(|c| c.mean_w),
            mean_velocity_mm_s: cell.and_then(|c| c.mean_velocity_mm_s),
            n_min: cell.and_then(|c| c.n_min),
            text: format!("{at}: {what}"),
        })
    }
}

/// Solve every cell of `spec` on `threads` threads (rows interleaved among them, each row
/// continued along x); `progress` is called with the number of cells solved so far after
/// every cell. One thread solves on the caller's thread.
pub fn solve_map(spec: &MapSpec, threads: usize, progress: &(dyn Fn(usize) + Sync)) -> MapGrid {
    let threads = threads.clamp(1, spec.y.points.max(1));
    let done = AtomicUsize::new(0);
    let solve_share = |worker: usize| {
        let mut solver = MapShareSolver::new(spec, spec.share(MapPass::All, worker, threads));
        let mut cells = Vec::with_capacity(solver.remaining());
        while let Some(cell) = solver.solve_next() {
            cells.push(cell);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        }
        cells
    };
    let shares: Vec<Vec<MapCell>> = if threads == 1 {
        vec![solve_share(0)]
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|w| {
                    let solve_share = &solve_share;
                    scope.spawn(move || solve_share(w))
                })
                .collect();
            handles
                .into_iter()
                // A thread that panicked (a solver bug) leaves its cells unsolved.
                .map(|h| h.join().unwrap_or_default())
                .collect()
        })
    };
    let mut grid = MapGrid::new(spec.clone());
    for cell in shares.into_iter().flatten() {
        grid.insert(cell);
    }
    grid
}

/// A map that cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum MapError {
    /// Both axes vary the same parameter.
    SameParameter(VariedParameter),
    /// An axis's spec is unusable (`flag` is `--x` or `--y`, or the page's `mapx/mapy`).
    Axis {
        /// The flag whose spec it is.
        flag: &'static str,
        /// What is wrong with it.
        error: VaryError,
    },
    /// A parameter name that cannot be mapped (the page's `mapx`, `mapy`).
    UnknownParameter {
        /// The URL key as given.
        given: String,
    },
    /// A worker's cell record that does not fit the map.
    Record(String),
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapError::SameParameter(p) => write!(
                f,
                "--x and --y both vary {}: a map needs two different parameters",
                p.flag_name()
            ),
            MapError::Axis { flag, error } => write!(f, "{flag}: {error}"),
            MapError::UnknownParameter { given } => write!(
                f,
                "'{given}' is not a parameter the map can vary: use one of f, k, alpha, L, M, mu, eta"
            ),
            MapError::Record(what) => write!(f, "a map worker sent {what}"),
        }
    }
}

impl std::error::Error for MapError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(nx: usize, ny: usize) -> MapSpec {
        let x = ParameterRange::new(VariedParameter::Frequency, 1.0, 60.0, nx).unwrap();
        let y = ParameterRange::new(VariedParameter::Angle, 10.0, 60.0, ny).unwrap();
        MapSpec::new(x, y, Settings::default()).unwrap()
    }

    #[test]
    fn the_coarse_pass_is_a_subset_of_the_fine_grid_and_the_passes_cover_it_once() {
        assert_eq!(coarse_indices(64), vec![0, 9, 18, 27, 36, 45, 54, 63]);
        assert_eq!(coarse_indices(5), vec![0, 1, 2, 3, 4]);
        let s = spec(64, 64);
        let count = |pass| {
            s.pass_tasks(pass)
                .iter()
                .map(|t| t.ixs.len())
                .sum::<usize>()
        };
        assert_eq!(count(MapPass::Coarse), 64);
        assert_eq!(count(MapPass::Coarse) + count(MapPass::Fine), 64 * 64);
        let mut seen = vec![0u8; 64 * 64];
        for pass in [MapPass::Coarse, MapPass::Fine] {
            for t in s.pass_tasks(pass) {
                for ix in t.ixs {
                    seen[t.iy * 64 + ix] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }

    #[test]
    fn rows_are_dealt_out_interleaved() {
        let s = spec(16, 10);
        let rows = |w| {
            s.share(MapPass::All, w, 3)
                .iter()
                .map(|t| t.iy)
                .collect::<Vec<_>>()
        };
        assert_eq!(rows(0), vec![0, 3, 6, 9]);
        assert_eq!(rows(1), vec![1, 4, 7]);
        assert_eq!(rows(2), vec![2, 5, 8]);
    }

    #[test]
    fn collapsing_cells_are_invalid_cells_not_an_error() {
        let x = ParameterRange::new(VariedParameter::Stiffness, 0.05, 3.5, 4).unwrap();
        let y = ParameterRange::new(VariedParameter::Angle, 30.0, 40.0, 2).unwrap();
        let spec = MapSpec::new(x, y, Settings::default()).unwrap();
        let grid = solve_map(&spec, 1, &|_| {});
        assert!(grid.is_complete());
        let first = grid.cell(0, 0).unwrap();
        assert_eq!(first.status, FullStatus::Invalid);
        assert_eq!(grid.cell(3, 0).unwrap().status, FullStatus::Ok);
    }

    #[test]
    fn records_round_trip_and_bad_ones_are_refused() {
        let s = spec(8, 8);
        let grid = solve_map(&s, 2, &|_| {});
        for cell in grid.solved_cells() {
            assert_eq!(&s.cell_from_record(&cell.to_record()).unwrap(), cell);
        }
        assert!(s.cell_from_record(&[8.0, 0.0, 1.0, 1.0, 1.0, 0.0]).is_err());
        assert!(s.cell_from_record(&[0.0, 0.0, 1.0, 1.0, 1.0, 7.0]).is_err());
        assert!(s
            .cell_from_record(&[0.0, 0.0, f64::NAN, f64::NAN, 1.0, 0.0])
            .is_err());
        assert!(s.cell_from_record(&[0.0, 0.0]).is_err());
    }

    #[test]
    fn the_identity_ignores_the_varied_values_and_units() {
        let a = spec(8, 8);
        let mut b = a.clone();
        b.base.set(SettingKey::Frequency, 33.0);
        b.base.set(SettingKey::Angle, 20.0);
        b.base.units = Units::Normalised;
        assert_eq!(a.identity(), b.identity());
        b.base.set(SettingKey::Mass, 12.0);
        assert_ne!(a.identity(), b.identity());
    }
}
