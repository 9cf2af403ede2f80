//! The hybrid model's regime as a point's report carries it (contact, hopping or irregular,
//! with its mean velocity and flight fraction): the fields [`crate::report::hopping`] fills
//! in (docs/MODEL.md, "Hopping: the hybrid model").

use crate::orbit::hybrid::HybridOrbit;
pub use crate::orbit::hybrid::Regime;
use serde::Serialize;

/// The hybrid model's part of a point's full-model report, serialised flat into `full`:
/// `regime`, `flight_fraction`, `period_multiple`, `regime_mean_w`,
/// `regime_mean_velocity_mm_s`, `regime_mean_w_std_error`, `regime_message`. All are
/// null where the regime was not computed (not converged, invalid, or contact lost on
/// the page, which does not run the hybrid model).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct HybridReport {
    /// Contact, hopping or irregular.
    pub regime: Option<Regime>,
    /// Fraction of the time in flight (0 in contact).
    pub flight_fraction: Option<f64>,
    /// The motion's period in shaker periods (null when irregular).
    pub period_multiple: Option<usize>,
    /// The motion's mean of w: over its period, or the long-time mean when irregular
    /// (equal to `mean_w` in contact).
    pub regime_mean_w: Option<f64>,
    /// `regime_mean_w` in mm/s.
    pub regime_mean_velocity_mm_s: Option<f64>,
    /// Standard error of the long-time mean by batch means (irregular only).
    pub regime_mean_w_std_error: Option<f64>,
    /// Why the hybrid model gave no regime, when it was tried and failed.
    pub regime_message: Option<String>,
}

impl HybridReport {
    /// The regime of an orbit in permanent contact with mean `mean_w` (None: no regime),
    /// `velocity_scale` in mm/s per unit of w.
    pub fn of_contact_orbit(mean_w: Option<f64>, velocity_scale: f64) -> Self {
        match mean_w {
            Some(w) => HybridReport {
                regime: Some(Regime::Contact),
                flight_fraction: Some(0.0),
                period_multiple: Some(1),
                regime_mean_w: Some(w),
                regime_mean_velocity_mm_s: Some(w * velocity_scale),
                ..HybridReport::default()
            },
            None => HybridReport::default(),
        }
    }

    /// The regime of the hybrid model's motion `orbit`.
    pub fn of_hybrid_orbit(orbit: &HybridOrbit, velocity_scale: f64) -> Self {
        HybridReport {
            regime: Some(orbit.regime),
            flight_fraction: Some(orbit.flight_fraction),
            period_multiple: orbit.period_multiple,
            regime_mean_w: Some(orbit.mean_w),
            regime_mean_velocity_mm_s: Some(orbit.mean_w * velocity_scale),
            regime_mean_w_std_error: orbit.mean_w_std_error,
            regime_message: None,
        }
    }

    /// Column names appended to the point CSV's header.
    pub const CSV_COLUMNS: &'static str =
        "regime,flight_fraction,period_multiple,regime_mean_w,regime_mean_velocity_mm_s";

    /// The appended CSV cells in the order of [`HybridReport::CSV_COLUMNS`] (empty where
    /// null).
    pub fn csv_cells(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.regime.map(Regime::as_str).unwrap_or_default(),
            crate::format::csv_opt(self.flight_fraction),
            self.period_multiple
                .map(|m| m.to_string())
                .unwrap_or_default(),
            crate::format::csv_opt(self.regime_mean_w),
            crate::format::csv_opt(self.regime_mean_velocity_mm_s),
        )
    }
}
