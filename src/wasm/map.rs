//! The browser boundary of the design map: a [`MapWorker`] per job in each map Web Worker
//! (its own instance of the page's compiled module) solving its share of a pass and
//! returning small `Float64Array` batches of cell records, and a [`MapView`] on the main
//! thread that collects them, draws the map, reads out a cell and writes the CSV.

use super::{canvas_area, install_panic_hook, js_error, to_json, wire};
use crate::draw::layout::Rect;
use crate::draw::map::{draw_map_with_image, MapGeometry, MapMark, MapMarkKind};
use crate::draw::{ChartError, ChartStyle};
use crate::explorer::map_key;
use crate::explorer::query::parse_query;
use crate::explorer::Settings;
use crate::jobs::map::{MapGrid, MapPass, MapShareSolver, MapSpec};
use wasm_bindgen::prelude::*;
use wasm_bindgen::Clamped;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

/// The settings of `query` (as `Explorer.query()` gives them); any problem is an error.
fn settings_of(query: &str) -> Result<Settings, JsValue> {
    let (settings, warnings) = parse_query(query);
    match warnings.first() {
        Some(first) => Err(js_error(first)),
        None => Ok(settings),
    }
}

/// The page's map of `mapx` across and `mapy` up over the settings of `query`: each a URL
/// key (`k`: over the slider's range) or `KEY:FROM:TO`.
fn page_spec(query: &str, mapx: &str, mapy: &str, points: usize) -> Result<MapSpec, JsValue> {
    let settings = settings_of(query)?;
    MapSpec::page(&settings, mapx, mapy, points).map_err(js_error)
}

/// The key of the page's map of `mapx` x `mapy` (`points` a side) over the settings of
/// `query`: maps with the same key have the same cells (see [`MapSpec::key`]).
#[wasm_bindgen(js_name = mapKey)]
pub fn map_key(query: &str, mapx: &str, mapy: &str, points: usize) -> Result<String, JsValue> {
    Ok(map_key::map_key(&page_spec(query, mapx, mapy, points)?))
}

/// A design to mark on the map, as the page names it.
#[derive(serde::Deserialize)]
struct MarkInput {
    /// `optimum` or `pin`.
    kind: String,
    /// The pin's index (its colour), for a pin.
    #[serde(default)]
    index: usize,
    /// The design's settings.
    query: String,
}

/// The marks of `json` ([`MapView::draw`]) at their settings' values of the map's two
/// parameters.
/// Only the designs that are on the map ([`MapSpec::holds`]) are kept.
fn map_marks(json: &str, spec: &MapSpec) -> Result<Vec<MapMark>, JsValue> {
    let inputs: Vec<MarkInput> =
        serde_json::from_str(json).map_err(|e| js_error(format!("bad map marks: {e}")))?;
    let mut marks = Vec::new();
    for m in &inputs {
        let kind = match m.kind.as_str() {
            "optimum" => MapMarkKind::Optimum,
            "pin" => MapMarkKind::Pin(m.index),
            other => return Err(js_error(format!("'{other}' is not a map mark"))),
        };
        let settings = settings_of(&m.query)?;
        if spec.holds(&settings) {
            let (x, y) = (
                settings.get(spec.x.parameter.key()),
                settings.get(spec.y.parameter.key()),
            );
            marks.push(MapMark { kind, x, y });
        }
    }
    Ok(marks)
}

/// The 2D context of `canvas`.
fn context_2d(canvas: &HtmlCanvasElement) -> Result<CanvasRenderingContext2d, JsValue> {
    canvas
        .get_context("2d")?
        .and_then(|c| c.dyn_into::<CanvasRenderingContext2d>().ok())
        .ok_or_else(|| js_error("the map canvas has no 2D context"))
}

/// Paint the cells' colours (`rgba`, `nx` x `ny`, top row first) over `plot` (device px)
/// in one `drawImage` of a canvas holding them, without smoothing.
fn paint_cells(
    context: &CanvasRenderingContext2d,
    plot: &Rect,
    (nx, ny): (usize, usize),
    rgba: &[u8],
) -> Result<(), JsValue> {
    let image = ImageData::new_with_u8_clamped_array_and_sh(Clamped(rgba), nx as u32, ny as u32)?;
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or_else(|| js_error("no document to paint the map with"))?;
    let cells: HtmlCanvasElement = document.create_element("canvas")?.dyn_into()?;
    cells.set_width(nx as u32);
    cells.set_height(ny as u32);
    context_2d(&cells)?.put_image_data(&image, 0.0, 0.0)?;
    context.save();
    context.set_image_smoothing_enabled(false);
    let drawn = context.draw_image_with_html_canvas_element_and_dw_and_dh(
        &cells,
        plot.x0,
        plot.y0,
        plot.w(),
        plot.h(),
    );
    context.restore();
    drawn
}

/// One map worker's share of one pass, solved cell by cell with continuation along rows.
#[wasm_bindgen]
pub struct MapWorker {
    solver: MapShareSolver,
}

#[wasm_bindgen]
impl MapWorker {
    /// Worker `worker` of `workers`' share of pass `pass` (0 the 8x8 coarse pass, 1 the
    /// rest) of the map of `mapx` x `mapy`, `points` a side, over the settings of `query`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        query: &str,
        mapx: &str,
        mapy: &str,
        points: usize,
        pass: u32,
        worker: usize,
        workers: usize,
    ) -> Result<MapWorker, JsValue> {
        install_panic_hook();
        let spec = page_spec(query, mapx, mapy, points)?;
        let pass =
            MapPass::from_code(pass).ok_or_else(|| js_error(format!("no map pass {pass}")))?;
        let tasks = spec.share(pass, worker, workers);
        Ok(MapWorker {
            solver: MapShareSolver::new(&spec, tasks),
        })
    }

    /// Cells of the share not solved yet.
    pub fn remaining(&self) -> usize {
        self.solver.remaining()
    }

    /// Solve up to `count` cells; their records one after the other (`mapRecordLength()`
    /// numbers each: ix, iy, `<w>`, mm/s, n_min, status code), empty once the share is done.
    #[wasm_bindgen(js_name = solveSome)]
    pub fn solve_some(&mut self, count: usize) -> Vec<f64> {
        let cells: Vec<_> = (0..count).map_while(|_| self.solver.solve_next()).collect();
        wire::map_cell_records(cells.iter())
    }
}

/// The map on the page: the cells received so far, drawn, read out, exported.
#[wasm_bindgen]
pub struct MapView {
    grid: MapGrid,
    geometry: Option<MapGeometry>,
}

#[wasm_bindgen]
impl MapView {
    /// An empty map of `mapx` x `mapy`, `points` a side, over the settings of `query`.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, mapx: &str, mapy: &str, points: usize) -> Result<MapView, JsValue> {
        install_panic_hook();
        Ok(MapView {
            grid: MapGrid::new(page_spec(query, mapx, mapy, points)?),
            geometry: None,
        })
    }

    /// The key of this map (as [`map_key`]).
    pub fn key(&self) -> String {
        map_key::map_key(&self.grid.spec)
    }

    /// Take a batch of records from a worker; a record that does not fit throws (and
    /// nothing of the batch is taken).
    pub fn push(&mut self, records: &[f64]) -> Result<(), JsValue> {
        let cells = wire::map_cells_from(&self.grid.spec, records)?;
        for cell in cells {
            self.grid.insert(cell);
        }
        Ok(())
    }

    /// Fraction of the cells received, 0 to 1.
    pub fn progress(&self) -> f64 {
        self.grid.progress()
    }

    /// Whether every cell has been received.
    #[wasm_bindgen(js_name = isComplete)]
    pub fn is_complete(&self) -> bool {
        self.grid.is_complete()
    }

    /// Draw the map onto `canvas` (device pixels; `scale` the device-pixel ratio), the
    /// design of `query` marked and the values in its units, and the designs of `marks`
    /// (JSON `[{kind: "optimum" | "pin", index, query}]`: the optimiser's answer, pin
    /// `index`, each at its settings' values of the two parameters, drawn when its other
    /// settings are the map's). Returns JSON {labels, geometry, scale_max, marked (the
    /// kinds of the marks drawn inside the plot)}.
    pub fn draw(
        &mut self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        query: &str,
        marks: &str,
    ) -> Result<String, JsValue> {
        let settings = settings_of(query)?;
        let spec = &self.grid.spec;
        let current = (
            settings.get(spec.x.parameter.key()),
            settings.get(spec.y.parameter.key()),
        );
        let mut data = self.grid.draw_data(settings.units, Some(current));
        data.marks = map_marks(marks, spec)?;
        let context = context_2d(&canvas)?;
        let area = canvas_area(canvas, "map")?;
        let style = ChartStyle {
            scale,
            dark,
            compact: false,
        };
        let mut painter = |plot: &Rect, nx: usize, ny: usize, rgba: &[u8]| {
            paint_cells(&context, plot, (nx, ny), rgba)
                .map_err(|e| ChartError::Backend(format!("{e:?}")))
        };
        let drawn = draw_map_with_image(&area, &data, &style, &mut painter).map_err(js_error)?;
        self.geometry = Some(drawn.geometry);
        Ok(to_json(&drawn))
    }

    /// The read-out of the cell under device pixel (px, py) of the last drawing, as JSON
    /// ([`crate::jobs::map::MapReadout`]), or "null" outside the plot.
    pub fn hover(&self, px: f64, py: f64) -> String {
        let readout = self
            .geometry
            .and_then(|g| g.cell_at(px, py))
            .and_then(|(ix, iy)| self.grid.readout(ix, iy));
        to_json(&readout)
    }

    /// The map's URL keys and the values of the cell under (px, py), as JSON
    /// `[[key, value], [key, value]]`, or "null" outside the plot (clicking sets them).
    #[wasm_bindgen(js_name = valuesAt)]
    pub fn values_at(&self, px: f64, py: f64) -> String {
        let spec = &self.grid.spec;
        let values = self
            .geometry
            .and_then(|g| g.cell_at(px, py))
            .map(|(ix, iy)| {
                [
                    (spec.x.parameter.url_key(), spec.x.values()[ix]),
                    (spec.y.parameter.url_key(), spec.y.values()[iy]),
                ]
            });
        to_json(&values)
    }

    /// The cells received so far as CSV, with the columns of `bristlebot map`.
    pub fn csv(&self) -> String {
        self.grid.to_csv()
    }
}
