//! The expression a face shows for an emotion word: the hri_msgs/Expression
//! name `appraise ros` publishes (`[output.expressions]` of the mapping
//! file, `ros/map.toml` by default), for the dashboard's face. Read here
//! without the `ros2` feature, so that every build's face shows what the
//! robot would; `appraise ros` checks the same table against the profile.

use std::collections::BTreeMap;

/// The shipped mapping file.
pub const SHIPPED_MAP: &str = include_str!("../ros/map.toml");

/// The expression of what is not in the table.
pub const NEUTRAL: &str = "neutral";

/// Emotion word → expression name.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Expressions(BTreeMap<String, String>);

impl Expressions {
    /// The table of the shipped mapping file.
    pub fn shipped() -> Expressions {
        Expressions::of_map(SHIPPED_MAP)
    }

    /// The `[output.expressions]` table of a mapping file's text; empty
    /// when it has none or does not parse (`appraise ros` reports that).
    pub fn of_map(text: &str) -> Expressions {
        let table = text.parse::<toml::Table>().ok();
        let words = table
            .as_ref()
            .and_then(|t| t.get("output")?.get("expressions")?.as_table().cloned())
            .unwrap_or_default();
        Expressions(
            words
                .into_iter()
                .filter_map(|(word, e)| Some((word, e.as_str()?.to_string())))
                .collect(),
        )
    }

    /// A table given word by word (the checked one of `appraise ros`).
    pub fn from_table(table: BTreeMap<String, String>) -> Expressions {
        Expressions(table)
    }

    /// The expression for a word: its entry, else neutral.
    pub fn of(&self, word: &str) -> &str {
        self.0.get(word).map_or(NEUTRAL, String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_table_names_the_words() {
        let e = Expressions::shipped();
        assert_eq!(e.of("happy"), "happy");
        assert_eq!(e.of("astonished"), "amazed");
        assert_eq!(e.of("sleepy"), "asleep");
        assert_eq!(e.of("no such word"), "neutral");
        assert_eq!(Expressions::of_map("not toml ["), Expressions::default());
    }
}
