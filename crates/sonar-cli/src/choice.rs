//! The libraries' named choices as command-line values: each keeps its one name and its help
//! line in its own crate, and clap only lists them.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};

/// A library enum offered on the command line by its one name.
pub(crate) trait Choice: Copy + Send + Sync + 'static {
    /// Every value, in the order `--help` lists them.
    const ALL: &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;
    /// Its help line.
    fn help(self) -> &'static str;
}

/// A clap value parser that accepts exactly the names of `T`.
pub(crate) fn parser<T: Choice>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::ALL
            .iter()
            .map(|v| PossibleValue::new(v.name()).help(v.help())),
    )
    .try_map(|name| {
        T::ALL
            .iter()
            .copied()
            .find(|v| v.name() == name)
            .ok_or("not a known name")
    })
}

/// Implements [`Choice`] from the type's own `ALL`, `name` and `description`.
macro_rules! choice {
    ($($t:ty),*) => {$(
        impl Choice for $t {
            const ALL: &'static [Self] = &<$t>::ALL;
            fn name(self) -> &'static str {
                <$t>::name(self)
            }
            fn help(self) -> &'static str {
                <$t>::description(self)
            }
        }
    )*};
}

choice!(
    sonar_detect::Method,
    sonar_detect::Preset,
    sonar_detect::Channels,
    sim_world::scene::ScenePreset
);
