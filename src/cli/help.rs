//! The CLI's help text, from the settings registry.

use crate::model::params::BotUi;
use crate::model::registry::{Part, SettingKey, FREQUENCY, SETTINGS};
use crate::report::sweep::MAX_SWEEP_POINTS;

/// The bot and drive flags the help lists first, in this order; any other setting of the
/// bot or the drive with a CLI flag follows them in registry order.
const HELP_ORDER: [SettingKey; 9] = [
    BotUi::KEYS[0],
    BotUi::KEYS[1],
    BotUi::KEYS[2],
    BotUi::KEYS[3],
    BotUi::KEYS[4],
    BotUi::KEYS[5],
    SettingKey::Frequency,
    SettingKey::Eta,
    SettingKey::Amplitude,
];

const USAGE: &str = "bristlebot: mean drift of a bristle bot on a vertically vibrating shaker\n\
     \n\
     USAGE:\n\
     \x20 bristlebot point [BOT FLAGS] [--freq-hz F] (--eta E | --amplitude-mm A) [--check] [--orbit]\n\
     \x20 bristlebot curve --f-min-hz F1 --f-max-hz F2 --points N [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
     \x20 bristlebot inversion [BOT FLAGS] (--eta E | --amplitude-mm A) [--f-min-hz 1 --f-max-hz 60]\n\
     \x20 bristlebot design --target-f-inv-hz X --solve-for stiffness-mnm|alpha-deg|length-mm|mass-g\n\
     \x20     [BOT FLAGS] (--eta E | --amplitude-mm A) [--f-min-hz 1 --f-max-hz 60]\n\
     \x20 bristlebot sensitivities [BOT FLAGS] (--eta E | --amplitude-mm A) [--f-min-hz 1 --f-max-hz 60]\n\
     \x20 bristlebot map --x freq-hz:1:60:64 --y alpha-deg:10:60:64 [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
     \x20 bristlebot optimize --objective max-backward-speed|max-forward-speed (--at-freq-hz F | --band-hz F1:F2)\n\
     \x20     --vary stiffness-mnm,alpha-deg[:FROM:TO] [--min-n 0.05 | --allow-hopping]\n\
     \x20     [--max-loaded-angle-deg 75] [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
     \x20 bristlebot --help\n\
     \n\
     point prints one JSON object: the dimensionless groups, both inversion frequencies, the\n\
     paper's w* and the loaded linearisation's w*_loaded at f, and the full nonlinear model's\n\
     periodic orbit under \"full\" (mean_w and mean_velocity_mm_s are null when contact is lost).\n\
     curve prints CSV, one row per frequency, holding eta or A fixed as given (with\n\
     --friction-limit, a '# friction law:' line before the header names mu_s).\n\
     inversion prints JSON: crossings_hz, the full model's own zeros of <w>(f) in the range\n\
     (root-found on the full model), beside the closed forms f_inv_hz and f_inv_loaded_hz.\n\
     design prints JSON: the value of one parameter (in that flag's unit) that puts the full\n\
     model's first crossing at X Hz (to 1e-4 Hz), crossing_hz, and what the paper's and the\n\
     loaded formula would ask for (paper_value, loaded_value; null when out of reach);\n\
     solutions lists every value in the parameter's range that does it, each with\n\
     crossing_hz, loaded_angle_deg, epsilon, speed_mm_s at 0.8 and 1.2 times X, n_min and\n\
     warnings (bristles nearly flat, hardly any motion, contact lost); value is one of them\n\
     without warnings where there is one; rejected the zeros of <w>(X) that cross earlier;\n\
     exit status 2 with the reachable interval when no value in the range does it.\n\
     sensitivities prints JSON: for +10% of each of k, alpha, L, M and mu (alpha in degrees)\n\
     the value, change and percent change of f_inv_loaded_hz, first_crossing_hz (as\n\
     inversion finds it), peak_speed_mm_s and peak_backward_speed_mm_s (the full model's\n\
     fastest forward and backward drift in the range, refined between the sweep's\n\
     frequencies); a row out of range or collapsing the\n\
     bristles says so in its outcome.\n\
     map prints CSV, one row per cell of the grid NAME:FROM:TO:POINTS of --x by that of --y\n\
     (names: freq-hz, stiffness-mnm, alpha-deg, length-mm, mass-g, mu, eta, friction-limit),\n\
     columns the two parameters, mean_w, mean_velocity_mm_s, n_min, status (with a\n\
     '# friction law:' line first where the friction limit is given or mapped); on every core.\n\
     status is ok, contact_lost, force_balance_singular, jamming (with the friction limit: the\n\
     bristles wedge against the shaker, mu_s >= tan(alpha + phi)), bristle_reaches_shaker\n\
     (alpha + phi reaches 90 deg: no motion), not_converged or invalid. A fifth part :log\n\
     spaces an axis evenly in the logarithm (stiffness-mnm:0.5:50:64:log).\n\
     optimize prints JSON: the fastest forward or backward drift at F (or the best slowest\n\
     speed over the band, sampled at 5 frequencies) over one to three --vary parameters, each\n\
     over its slider's range or FROM:TO (k, M and mu searched on a log scale), keeping contact\n\
     with n_min >= --min-n (or allowing hopping) and the loaded bristle angle within the limit:\n\
     values, speed_mm_s (solved again at reference accuracy), n_min, loaded_angle_deg,\n\
     active_constraints (ranges' ends, the contact margin, ... that the optimum presses\n\
     against), orbits_solved, the scan's best grid point and warnings.\n\
     mean_w is <w> in the paper's normalisation: mean_w / eta^2 -> w_star_loaded as eta -> 0.\n\
     \n\
     FLAGS (ranges inclusive; default = the paper's prototype):\n";

/// The help line of one setting's flag: meaning, unit, range and default.
fn setting_line(key: SettingKey) -> String {
    let setting = key.setting();
    let spec = setting.range;
    let default = match key {
        SettingKey::Eta | SettingKey::Amplitude => {
            "one of --eta / --amplitude-mm is required".to_string()
        }
        _ if setting.optional => "optional, absent by default".to_string(),
        _ => format!("default {}", spec.default),
    };
    let unit = if spec.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", spec.unit)
    };
    format!(
        "  {:<17} {}{unit}; {} to {}; {default}\n",
        setting.cli_flag.unwrap_or(setting.url_key),
        spec.meaning,
        spec.min,
        spec.max
    )
}

/// The help text: every flag with its unit, range and default.
pub fn help() -> String {
    let mut s = String::from(USAGE);
    let others = SETTINGS
        .iter()
        .filter(|x| x.part != Part::Chart && x.cli_flag.is_some() && !HELP_ORDER.contains(&x.key))
        .map(|x| x.key);
    for key in HELP_ORDER.into_iter().chain(others) {
        s.push_str(&setting_line(key));
    }
    s.push_str(&format!(
        "  {:<17} lowest frequency of the curve (inversion, design, sensitivities: of the range, default 1) [Hz]; {} to {}\n\
         \x20 {:<17} highest frequency of the curve [Hz]; above --f-min-hz, up to {}\n\
         \x20 {:<17} number of evenly spaced frequencies; 2 to {}\n\
         \x20 {:<17} point only: also solve by RK4 shooting and report it under \"check\"\n\
         \x20 {:<17} point only: include the orbit samples (tau, theta, p, w, n) under \"orbit\"\n\
         \x20 {:<17} point only: also find the largest eta (and A) that keeps contact at this f\n\
         \x20 {:<17} point only: list every orbit in contact and every stable hopping motion at this f under \"orbits\" (mean_w, n_min, regime, period_multiple, flight_fraction, stable, floquet_max)\n\
         \x20 {:<17} design only: the target first crossing of the full model [Hz]; {} to {}\n\
         \x20 {:<17} design only: the parameter to set (stiffness-mnm, alpha-deg, length-mm, mass-g)\n\
         \n\
         {}\n\
         Exit status: 0 on success, 2 on bad input (one line on stderr).\n",
        SettingKey::ChartMinFrequency.cli_flag(),
        FREQUENCY.min,
        FREQUENCY.max,
        SettingKey::ChartMaxFrequency.cli_flag(),
        FREQUENCY.max,
        super::POINTS_FLAG,
        MAX_SWEEP_POINTS,
        "--check",
        "--orbit",
        "--contact-limit",
        super::ALL_ORBITS_FLAG,
        super::TARGET_FLAG,
        FREQUENCY.min,
        FREQUENCY.max,
        super::SOLVE_FOR_FLAG,
        super::vary::HELP,
    ));
    s
}
