//! The browser boundary of the design tools: the full model's own inversion frequencies
//! (sign changes from the page's curve, refined in a Web Worker by [`CrossingRefiner`],
//! shown by [`Explorer::set_full_crossings`]) and the target solver ([`solve_target`],
//! also for a worker), and the sensitivities table ([`sensitivities_for`], in the same
//! worker). Records cross as small numeric arrays, results as short JSON.

use super::wire::{
    outcome_from, outcome_record, records, sign_change_from, sign_change_record, OUTCOME_LEN,
    SIGN_CHANGE_LEN,
};
use super::{js_error, to_json, Explorer};
use crate::draw::ChartData;
use crate::explorer::query::parse_query;
use crate::explorer::{Settings, VariedParameter};
use crate::report::design::{
    solve_design, DesignError, DesignParameter, DesignProgress, DesignRequest,
};
use crate::report::inversion::{
    crossings_sentence, sign_changes, CrossingSearch, Outcome, SignChange,
};
use crate::report::sensitivity::{sensitivities, SensitivityProgress, SensitivityRequest};
use wasm_bindgen::prelude::*;

/// The full model's crossings the chart shows, for the curve they belong to.
#[derive(Debug, Clone, Default)]
pub(super) struct CrossingsShown {
    /// `FullCurveKey::id` and revision (`FullCurve::revision`) of their curve, and their
    /// outcomes.
    of: Option<(f64, usize, Vec<Outcome>)>,
}

/// The settings of `query` (as `Explorer.query()` gives them); the first problem thrown.
pub(super) fn settings_from(query: &str) -> Result<Settings, JsValue> {
    let (settings, warnings) = parse_query(query);
    if let Some(first) = warnings.first() {
        return Err(js_error(first));
    }
    Ok(settings)
}

/// The read-out `#f-inv-full` as JSON.
#[derive(serde::Serialize)]
struct CrossingsReadout {
    /// The first crossing (Hz), its `data-value`; null when there is none.
    value: Option<f64>,
    /// Every crossing (Hz), its `data-all`.
    all: Vec<f64>,
    /// Its text.
    text: String,
    /// The curve's revision the crossings were found from (`data-revision`), when known.
    revision: Option<usize>,
}

#[wasm_bindgen]
impl Explorer {
    /// The sign changes of the full-model curve computed so far, as records of
    /// `SIGN_CHANGE_LEN` numbers (see the layout table in `wire.rs`), for a
    /// [`CrossingRefiner`].
    #[wasm_bindgen(js_name = fullSignChanges)]
    pub fn full_sign_changes(&self) -> Vec<f64> {
        if self.session.x() != VariedParameter::Frequency {
            // The chart's curve is not against f: it has no inversion frequencies.
            return Vec::new();
        }
        sign_changes(self.session.full_reports())
            .iter()
            .flat_map(sign_change_record)
            .collect()
    }

    /// Show the full model's crossings refined by a worker for curve `curve_id` at
    /// `revision` (`fullCurveId()` and `fullCurveRevision()` when the worker started):
    /// `records` as `CrossingRefiner.next` returns them. Returns the read-out `#f-inv-full`
    /// as JSON {value, all, text, revision}; records of another curve or revision are
    /// dropped (the read-out then says it is computing), impossible numbers throw a
    /// message.
    #[wasm_bindgen(js_name = setFullCrossings)]
    pub fn set_full_crossings(
        &mut self,
        curve_id: f64,
        revision: f64,
        records_in: &[f64],
    ) -> Result<String, JsValue> {
        let outcomes = records(records_in, OUTCOME_LEN, outcome_from)?;
        let curve = self.session.full_curve();
        if curve_id == curve.id() && revision == curve.revision() as f64 {
            self.full_crossings.of = Some((curve_id, curve.revision(), outcomes));
        }
        Ok(self.full_crossings_readout())
    }

    /// The read-out `#f-inv-full` as JSON {value, all, text, revision}: the crossings
    /// shown for the current curve and its revision (`data-revision`: which revision they
    /// were found from), or "computing…" until they are known.
    #[wasm_bindgen(js_name = fullCrossingsReadout)]
    pub fn full_crossings_readout(&self) -> String {
        let s = self.session.settings();
        let x = self.session.x();
        let readout = match self.current_crossings() {
            _ if x != VariedParameter::Frequency => CrossingsReadout {
                value: None,
                all: Vec::new(),
                revision: None,
                text: format!(
                    "found with f on the chart's x axis (the chart is against {} now: its \
                     rings are sign changes in {}, not inversion frequencies)",
                    x.url_key(),
                    x.url_key()
                ),
            },
            Some(outcomes) => {
                let all: Vec<f64> = outcomes
                    .iter()
                    .filter_map(|o| match o {
                        Outcome::Crossing { f_hz, .. } => Some(*f_hz),
                        Outcome::Interrupted { .. } => None,
                    })
                    .collect();
                CrossingsReadout {
                    revision: Some(self.session.full_curve().revision()),
                    value: all.first().copied(),
                    text: crossings_sentence(outcomes, (s.f_min_hz, s.f_max_hz)),
                    all,
                }
            }
            None => CrossingsReadout {
                value: None,
                all: Vec::new(),
                revision: None,
                text: "computing…".to_string(),
            },
        };
        to_json(&readout)
    }
}

impl Explorer {
    /// The crossings shown, when they belong to the current curve.
    fn current_crossings(&self) -> Option<&[Outcome]> {
        match &self.full_crossings.of {
            Some((id, revision, outcomes))
                if *id == self.session.full_curve().id()
                    && *revision == self.session.full_curve().revision() =>
            {
                Some(outcomes)
            }
            _ => None,
        }
    }

    /// Everything the chart shows: the session's data and the full model's crossings.
    pub(super) fn chart_data(&self) -> ChartData {
        let mut data = self.session.chart_data();
        if !self.retry_pass_runs {
            data.mark_pending_not_converged();
        }
        if self.session.x() != VariedParameter::Frequency {
            data.pins_hidden = self.pins_count();
            return data;
        }
        data.full_crossings_hz = self
            .current_crossings()
            .unwrap_or_default()
            .iter()
            .filter_map(|o| match o {
                Outcome::Crossing { f_hz, .. } => Some(*f_hz),
                Outcome::Interrupted { .. } => None,
            })
            .collect();
        data.pinned = self.pinned_curves();
        data.branches = self.branch_overlay();
        data
    }
}

/// Refines the sign changes of one curve in a Web Worker, one at a time, at reference
/// accuracy ([`CrossingSearch`]).
#[wasm_bindgen]
pub struct CrossingRefiner {
    search: CrossingSearch,
    changes: Vec<SignChange>,
    next: usize,
}

#[wasm_bindgen]
impl CrossingRefiner {
    /// The refiner for the settings in `query` (as `Explorer.query()` gives them) and the
    /// sign changes `records` (`Explorer.fullSignChanges()`). A bad query or record throws.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, records_in: &[f64]) -> Result<CrossingRefiner, JsValue> {
        super::install_panic_hook();
        let settings = settings_from(query)?;
        let bot = settings.validate().map_err(js_error)?;
        let search = CrossingSearch::new(&bot, settings.amplitude()).map_err(js_error)?;
        Ok(CrossingRefiner {
            search,
            changes: records(records_in, SIGN_CHANGE_LEN, sign_change_from)?,
            next: 0,
        })
    }

    /// Sign changes in all.
    pub fn total(&self) -> usize {
        self.changes.len()
    }

    /// Refine the next sign change: its outcome record (`OUTCOME_LEN` numbers, see `wire.rs`), empty
    /// when the reference orbits show no sign change there; undefined when all are done.
    #[wasm_bindgen(js_name = next)]
    pub fn next_outcome(&mut self) -> Option<Vec<f64>> {
        let change = *self.changes.get(self.next)?;
        self.next += 1;
        Some(
            self.search
                .refine(&change)
                .map(|o| outcome_record(&o).to_vec())
                .unwrap_or_default(),
        )
    }
}

/// Solve for a target in a Web Worker: the value of `parameter` (`k`, `alpha`, `L` or `M`)
/// that puts the full model's first crossing at `target_hz` for the settings in `query`
/// (the others kept, "first" within the chart's range). `progress` is called with a JSON
/// {phase, evaluations} after every orbit. Returns JSON: {ok: true, key, unit, value, text,
/// crossing_hz, paper_value, loaded_value, evaluations, solutions (every value crossing at
/// the target, with its caveats: `report::design::DesignSolution`), rejected} or {ok:
/// false, reason, searched,
/// reachable_hz}; a bad query, parameter or target throws a message.
#[wasm_bindgen(js_name = solveTarget)]
pub fn solve_target(
    query: &str,
    parameter: &str,
    target_hz: f64,
    progress: &js_sys::Function,
) -> Result<String, JsValue> {
    super::install_panic_hook();
    let settings = settings_from(query)?;
    let parameter = DesignParameter::from_token(parameter)
        .ok_or_else(|| js_error(format!("'{parameter}' is not k, alpha, L or M")))?;
    let request = DesignRequest {
        bot: settings.bot_ui(),
        amplitude: settings.amplitude(),
        parameter,
        target_hz,
        f_min_hz: settings.f_min_hz,
        f_max_hz: settings.f_max_hz,
    };
    let mut observe = |p: DesignProgress| {
        let _ = progress.call1(&JsValue::NULL, &JsValue::from_str(&to_json(&p)));
    };
    let result = solve_design(&request, &mut observe);
    Ok(match result {
        Ok(d) => to_json(&serde_json::json!({
            "ok": true, "key": parameter.key().url_key(), "unit": d.unit, "value": d.value,
            "text": format!("{} = {:.6} {}: the full model crosses at {:.4} Hz", parameter.key().url_key(), d.value, d.unit, d.crossing_hz),
            "crossing_hz": d.crossing_hz, "paper_value": d.paper_value,
            "loaded_value": d.loaded_value, "evaluations": d.evaluations,
            "solutions": d.solutions, "rejected": d.rejected,
        })),
        Err(DesignError::Param(e)) => return Err(js_error(e)),
        Err(e) => {
            let (searched, reachable_hz) = match &e {
                DesignError::Unreachable {
                    searched,
                    reachable_hz,
                    ..
                } => (Some(*searched), Some(*reachable_hz)),
                _ => (None, None),
            };
            to_json(&serde_json::json!({
                "ok": false, "reason": e.to_string(), "searched": searched,
                "reachable_hz": reachable_hz,
            }))
        }
    })
}

/// The sensitivities of the design in `query` (as `Explorer.query()` gives it) in a Web
/// Worker, as `bristlebot sensitivities` prints them (JSON, see
/// `report::sensitivity::SensitivityReport`): for +10% of each of k, alpha, L, M and mu,
/// the changes of f_inv,loaded, of the full model's first crossing and of the peak
/// forward speed over the chart's range. `progress` is called with a JSON {done, total}
/// (bots) after each bot; a bad query throws a message.
#[wasm_bindgen(js_name = sensitivities)]
pub fn sensitivities_for(query: &str, progress: &js_sys::Function) -> Result<String, JsValue> {
    super::install_panic_hook();
    let settings = settings_from(query)?;
    let request = SensitivityRequest {
        bot: settings.bot_ui(),
        amplitude: settings.amplitude(),
        f_min_hz: settings.f_min_hz,
        f_max_hz: settings.f_max_hz,
    };
    let mut observe = |p: SensitivityProgress| {
        let _ = progress.call1(&JsValue::NULL, &JsValue::from_str(&to_json(&p)));
    };
    let report = sensitivities(&request, &mut observe).map_err(js_error)?;
    Ok(to_json(&report))
}
