//! The page's key of a design map: the URL query of its base settings and its two ranges.

use super::query::to_query;
use crate::jobs::map::MapSpec;

/// What identifies a map's cells on the page ([`MapSpec::identity`]): the URL query of the
/// base settings without the two varied values and units, then both ranges. Two specs with
/// the same key have the same cells, so the page keeps a map when only the current design
/// moves within it.
pub fn map_key(spec: &MapSpec) -> String {
    let (neutral, ranges) = spec.identity();
    format!("{}|{ranges}", to_query(&neutral))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::settings::Settings;
    use crate::jobs::vary::{ParameterRange, VariedParameter};
    use crate::model::registry::SettingKey;
    use crate::report::Units;

    #[test]
    fn the_key_ignores_the_varied_values_and_units() {
        let x = ParameterRange::new(VariedParameter::Frequency, 1.0, 60.0, 8).unwrap();
        let y = ParameterRange::new(VariedParameter::Angle, 10.0, 60.0, 8).unwrap();
        let a = MapSpec::new(x, y, Settings::default()).unwrap();
        let mut b = a.clone();
        b.base.set(SettingKey::Frequency, 33.0);
        b.base.set(SettingKey::Angle, 20.0);
        b.base.units = Units::Normalised;
        assert_eq!(map_key(&a), map_key(&b));
        b.base.set(SettingKey::Mass, 12.0);
        assert_ne!(map_key(&a), map_key(&b));
    }
}
