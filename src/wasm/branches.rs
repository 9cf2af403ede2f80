//! The browser boundary of the orbit family around folds (`jobs::branches`): a Web
//! Worker steps a [`BranchFinder`] (one continuation per step) over the windows the page's
//! complete curve gives ([`Explorer::branch_windows`]) and posts its small numeric result,
//! which [`Explorer::set_branches`] takes for the chart (unstable orbits dashed, jumps at
//! the folds) and the read-out `#coexistence`. Never whole orbits.

use super::{js_error, to_json, wire, Explorer};
use crate::draw::branches::BranchOverlay;
use crate::explorer::query::parse_query;
use crate::explorer::VariedParameter;
use crate::jobs::branches::{coexistence, fold_windows, BranchJob, Branches, Coexistence};
use crate::report::Units;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Follows the branches of one curve in a Web Worker (see the module's description).
#[wasm_bindgen]
pub struct BranchFinder {
    job: BranchJob,
}

#[wasm_bindgen]
impl BranchFinder {
    /// A finder for the settings in `query` (as `Explorer.query()` gives them: the bot, the
    /// held amplitude, the chart's range and the current f) over `windows`, flat (from,
    /// to) pairs in Hz as `Explorer.branchWindows()` gives them. Bad input throws a message.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, windows: &[f64]) -> Result<BranchFinder, JsValue> {
        let (settings, warnings) = parse_query(query);
        if let Some(first) = warnings.first() {
            return Err(js_error(first));
        }
        let bot = settings.validate().map_err(js_error)?;
        if windows.len() % 2 != 0 {
            return Err(js_error(format!(
                "{} numbers are not (from, to) pairs of frequencies",
                windows.len()
            )));
        }
        let pairs: Vec<(f64, f64)> = windows.chunks(2).map(|w| (w[0], w[1])).collect();
        let range = (settings.f_min_hz, settings.f_max_hz);
        let job = BranchJob::new(
            &bot,
            settings.amplitude(),
            range,
            settings.freq_hz(),
            &pairs,
        )
        .map_err(js_error)?;
        Ok(BranchFinder { job })
    }

    /// Run the next continuation (a fraction of a second); false when none is left.
    pub fn step(&mut self) -> bool {
        self.job.step()
    }

    /// The result as numbers (`Branches::to_numbers`), for `Explorer.setBranches`.
    pub fn result(&self) -> Vec<f64> {
        wire::branches_record(&self.job.finish())
    }
}

/// The branches the chart shows, for the curve they belong to.
#[derive(Debug, Clone, Default)]
pub(super) struct BranchesShown {
    /// `FullCurveKey::id` and revision (`FullCurve::revision`) of their curve, and the
    /// branches.
    of: Option<(f64, usize, Branches)>,
}

/// What the page shows of the branches: `#chart`'s `data-folds` and `data-branches`, and
/// `#coexistence`.
#[derive(Debug, Serialize)]
struct BranchesState {
    /// Whether the branches of the current curve are known.
    known: bool,
    /// The fold frequencies (Hz), comma separated (empty without folds or while unknown).
    folds: String,
    /// How many runs of branches the chart draws.
    branches: usize,
    /// Whether a worker should compute the branches again for the current f (it lies in
    /// a window, and the orbits there are not known yet).
    needs_job: bool,
    /// The read-out `#coexistence`.
    coexistence: Coexistence,
}

impl Explorer {
    /// The branches of the current curve, if known (against f only).
    fn current_branches(&self) -> Option<&Branches> {
        match &self.branches.of {
            Some((id, revision, b))
                if *id == self.session.full_curve().id()
                    && *revision == self.session.full_curve().revision()
                    && self.session.x() == VariedParameter::Frequency =>
            {
                Some(b)
            }
            _ => None,
        }
    }

    /// The chart's overlay of the branches (empty until they are known).
    pub(super) fn branch_overlay(&self) -> BranchOverlay {
        let units = self.session.settings().units;
        self.current_branches()
            .map(|b| b.overlay(self.session.bot(), units))
            .unwrap_or_default()
    }
}

#[wasm_bindgen]
impl Explorer {
    /// Where folds can be on the complete full-model curve, as flat (from, to) pairs (Hz)
    /// for a `BranchFinder`; empty while the curve is incomplete, against another parameter
    /// than f, or where the curve is smooth.
    #[wasm_bindgen(js_name = branchWindows)]
    pub fn branch_windows(&self) -> Vec<f64> {
        if !self.session.is_complete() || self.session.x() != VariedParameter::Frequency {
            return Vec::new();
        }
        let samples = self.session.full_curve().samples(Units::Normalised);
        fold_windows(&samples)
            .into_iter()
            .flat_map(|(a, b)| [a, b])
            .collect()
    }

    /// Take a `BranchFinder`'s result `numbers` for the curve `curve_id` at `revision`
    /// (`fullCurveRevision()` when the job started; an empty array: no window, nothing to
    /// continue). Results for another curve or revision are ignored. Returns the state as
    /// `branchesState` does.
    #[wasm_bindgen(js_name = setBranches)]
    pub fn set_branches(
        &mut self,
        curve_id: f64,
        revision: f64,
        numbers: &[f64],
    ) -> Result<String, JsValue> {
        let branches = if numbers.is_empty() {
            Branches {
                f_hz: self.session.settings().freq_hz(),
                ..Branches::default()
            }
        } else {
            wire::branches_from(numbers).map_err(js_error)?
        };
        let curve = self.session.full_curve();
        if curve_id == curve.id() && revision == curve.revision() as f64 {
            self.branches.of = Some((curve_id, curve.revision(), branches));
        }
        Ok(self.branches_state())
    }

    /// The branches' state as JSON {known, folds, branches, needs_job, coexistence: {count,
    /// speeds_mm_s, shown, text}}; coexistence.count is null while the orbits at f are
    /// being computed.
    #[wasm_bindgen(js_name = branchesState)]
    pub fn branches_state(&self) -> String {
        let f_hz = self.session.settings().freq_hz();
        let branches = self.current_branches();
        let needs_job = branches.is_some_and(|b| {
            !b.covers(f_hz) && b.windows.iter().any(|(a, c)| (*a..=*c).contains(&f_hz))
        });
        let shown = self.session.orbit().map(|o| o.mean_w);
        let continued = self.session.orbit_continued();
        let pending = needs_job || (branches.is_none() && self.session.is_complete());
        let state = BranchesState {
            known: branches.is_some(),
            folds: branches.map(Branches::folds_text).unwrap_or_default(),
            branches: branches.map_or(0, |b| b.runs.len()),
            needs_job,
            coexistence: coexistence(
                branches,
                self.session.bot(),
                f_hz,
                shown,
                continued,
                pending,
            ),
        };
        to_json(&state)
    }
}
