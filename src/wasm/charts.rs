//! The velocity chart and the time series: drawn onto a canvas, exported as SVG and CSV,
//! with the hover box and the export caption.

use super::{canvas_area, chart_style, js_error, to_json, Explorer, LabelsOut, Measured};
use crate::draw::{draw_chart_with, ChartDrawn, ChartOptions, ModelsShown};
use crate::explorer::AmplitudeMode;
use plotters::prelude::IntoDrawingArea;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

#[wasm_bindgen]
impl Explorer {
    /// Draw the chart onto `canvas` (its width/height are device pixels; `scale` is the
    /// device-pixel ratio, so text and lines keep their CSS size), every model shown.
    /// Returns JSON {labels, marker_lines, notes}: every text box drawn and the marker
    /// lines (CSS px from the canvas's top left), and the sentences on gaps in the curves.
    #[wasm_bindgen(js_name = drawChart)]
    pub fn draw_chart(
        &mut self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        compact: bool,
    ) -> Result<String, JsValue> {
        self.draw_chart_with(canvas, scale, dark, compact, "", false)
    }

    /// Like `drawChart`, showing only the models in `show` (comma-separated `paper`,
    /// `loaded`, `full`; empty for all) and, with `caption`, the parameters under the chart
    /// (for exported images).
    #[wasm_bindgen(js_name = drawChartWith)]
    pub fn draw_chart_with(
        &mut self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        compact: bool,
        show: &str,
        caption: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "chart")?;
        let style = chart_style(scale, dark, compact);
        let drawn = draw_chart_with(
            &area,
            &self.chart_data(),
            &style,
            &self.chart_options(show, caption),
        )
        .map_err(js_error)?;
        if !caption {
            self.geometry = Some(drawn.geometry);
        }
        Ok(drawn_json(&drawn, self.limit_note().as_deref()))
    }

    /// The chart's note on a limit of the model at the current point, if it meets one:
    /// "At the current 12 Hz: " and the read-outs' plain sentence, its first letter
    /// lower-case, and where the page offers a setting to continue, where that is.
    fn limit_note(&self) -> Option<String> {
        let readouts = self.session.readouts();
        let limit = readouts.limit.as_ref()?;
        let f = crate::format::frequency_text(readouts.point.f_hz);
        let mut words = limit.sentence.chars();
        let first = words.next().map(|c| c.to_lowercase().to_string());
        let offer = if limit.suggestion.is_some() {
            " Under the bot: continue with a friction limit."
        } else {
            ""
        };
        Some(format!(
            "At the current {f} Hz: {}{}{offer}",
            first.unwrap_or_default(),
            words.as_str()
        ))
    }

    /// The chart as an SVG document `width` x `height` px, with the parameters in a
    /// caption (same drawing code as the canvas).
    #[wasm_bindgen(js_name = chartSvg)]
    pub fn chart_svg(
        &self,
        width: u32,
        height: u32,
        dark: bool,
        compact: bool,
        show: &str,
    ) -> Result<String, JsValue> {
        let mut out = String::new();
        {
            let backend =
                Measured::svg(&mut out, (width.clamp(200, 8000), height.clamp(150, 8000)))
                    .ok_or_else(|| js_error("no document to measure the SVG's text with"))?;
            let area = backend.into_drawing_area();
            draw_chart_with(
                &area,
                &self.chart_data(),
                &chart_style(1.0, dark, compact),
                &self.chart_options(show, true),
            )
            .map_err(js_error)?;
        }
        Ok(out)
    }

    /// The parameters of the current state in one line, as written under exported images.
    #[wasm_bindgen(js_name = exportCaption)]
    pub fn export_caption(&self) -> String {
        let s = self.session.settings();
        let p = &self.session.readouts().point;
        let drive = match s.mode() {
            AmplitudeMode::Eta => format!(
                "η = {} held fixed (A = {} mm at f)",
                s.eta(),
                short(p.amplitude_mm)
            ),
            AmplitudeMode::ShakerMm => {
                format!(
                    "A = {} mm held fixed (η = {} at f)",
                    s.amplitude_mm(),
                    short(p.eta)
                )
            }
        };
        format!(
            "bristlebot explorer: {}, {drive}",
            crate::explorer::session::caption_of(s)
        )
    }

    /// The curves' values under device-pixel column `x` of the chart, as JSON (`lines` is
    /// the hover box's text), or "null" outside the plot.
    pub fn hover(&self, x: f64) -> String {
        let values = self
            .geometry
            .and_then(|g| g.frequency_at(x))
            .and_then(|f| self.session.values_at(f));
        to_json(&values)
    }

    /// Plot-area geometry of the last chart drawn, as JSON (device pixels).
    #[wasm_bindgen(js_name = plotGeometry)]
    pub fn plot_geometry(&self) -> String {
        to_json(&self.geometry)
    }

    /// Draw one period of the orbit (phi, n, velocity) onto `canvas`; returns the text
    /// boxes drawn as JSON {labels} (CSS px).
    #[wasm_bindgen(js_name = drawTimeSeries)]
    pub fn draw_time_series(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "time-series")?;
        let labels = crate::draw::time_series::draw_time_series_labelled(
            &area,
            self.session.time_series().as_ref(),
            &chart_style(scale, dark, false),
        )
        .map_err(js_error)?;
        Ok(to_json(&LabelsOut { labels }))
    }

    /// One period of the orbit as CSV (t, phi, n, velocity), with the parameters.
    #[wasm_bindgen(js_name = timeSeriesCsv)]
    pub fn time_series_csv(&self) -> String {
        let header = format!("# {}\n", self.export_caption());
        match self.session.time_series() {
            Some(ts) => header + &ts.to_csv(),
            None => header + "# no periodic orbit at these settings\n",
        }
    }

    /// The curves computed so far as CSV (header with units and parameters); while the
    /// sweep runs, a line says how many of its frequencies the file holds.
    #[wasm_bindgen(js_name = curvesCsv)]
    pub fn curves_csv(&self) -> String {
        let csv = self.session.curves_csv();
        let (done, total) = self.session.progress();
        if done >= total {
            return csv;
        }
        match csv.split_once('\n') {
            Some((first, rest)) => format!(
                "{first}\n# partial: {done} of {total} frequencies (the full model was still computing)\n{rest}"
            ),
            None => csv,
        }
    }
}

impl Explorer {
    /// The chart options for `show` (comma list, empty for all), with the parameters as
    /// caption when `caption`.
    fn chart_options(&self, show: &str, caption: bool) -> ChartOptions {
        ChartOptions {
            show: ModelsShown::parse(show),
            caption: caption.then(|| self.export_caption()),
        }
    }
}

/// A number for a caption: four significant digits at most, no trailing zeros.
fn short(v: f64) -> String {
    crate::format::chart_significant(v, 4, 8)
}

/// A drawn chart's boxes and notes as JSON, the note on the current point's model limit
/// `limit` first.
fn drawn_json(drawn: &ChartDrawn, limit: Option<&str>) -> String {
    #[derive(serde::Serialize)]
    struct Out<'a> {
        labels: &'a [crate::draw::LabelBox],
        marker_lines: &'a [crate::draw::LabelBox],
        notes: Vec<&'a str>,
    }
    to_json(&Out {
        labels: &drawn.labels,
        marker_lines: &drawn.marker_lines,
        notes: limit
            .into_iter()
            .chain(drawn.notes.iter().map(String::as_str))
            .collect(),
    })
}
