//! What the options' serde (the `serde` feature) shares: [`settings_record!`], the conversions
//! between a set of options and the record of its settings that serde reads and writes.

/// Implements, for options `$options` and the record `Settings` of the calling module (a struct
/// of the same settings, deriving `Serialize` and `Deserialize`), `Settings::of` (the record
/// of a set of options) and `Deserialize` for the options (read as the record, then validated
/// by the options' `validate`, whose error becomes a serde error naming the options). Every
/// field is named once, and the options are destructured without `..`, so that a new option
/// cannot be left out of the record. The fields after `live` are handles rather than settings:
/// not in the record, and `None` in options read.
macro_rules! settings_record {
    ($options:ident $(<$lt:lifetime>)? { $($field:ident),* $(,)? } $(live { $($live:ident),* $(,)? })?) => {
        impl Settings {
            fn of(o: &$options$(<$lt>)?) -> Self {
                let $options { $($field,)* $($($live: _,)*)? } = *o;
                Self { $($field),* }
            }
        }

        impl<'de> serde::Deserialize<'de> for $options$(<$lt>)? {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let s = Settings::deserialize(deserializer)?;
                let options = Self {
                    $($field: s.$field,)*
                    $($($live: None,)*)?
                };
                options.validate().map_err(|e| {
                    <D::Error as serde::de::Error>::custom(format_args!(
                        concat!("invalid ", stringify!($options), ": {}"),
                        e
                    ))
                })?;
                Ok(options)
            }
        }
    };
}

pub(crate) use settings_record;
