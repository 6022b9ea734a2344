//! "Did you mean" hints from edit distance.

/// Longest name a suggestion is looked for (or offered).
const MAX_NAME: usize = 128;

/// The candidate closest to `name`, if it is close enough to be a likely typo.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    // Names are identifiers; a suggestion for a huge one would cost
    // len(a) x len(b) cells and help nobody.
    if name.len() > MAX_NAME {
        return None;
    }
    let name = name.to_lowercase();
    // A word written out in full (`boolean` for `bool`) or cut short counts
    // as close too, if the shared part is long enough to mean something.
    let abbreviates = |c: &str| {
        let (short, long) = if c.len() < name.len() {
            (c, name.as_str())
        } else {
            (name.as_str(), c)
        };
        short.len() >= 3 && long.starts_with(short)
    };
    candidates
        .into_iter()
        .filter(|c| c.len() <= MAX_NAME)
        .map(|c| (edit_distance(&name, &c.to_lowercase()), c))
        .filter(|&(d, c)| d <= limit || abbreviates(&c.to_lowercase()))
        .min_by_key(|&(d, c)| (d, c.len()))
        .map(|(_, c)| c)
}

/// `Some("did you mean `x`?")` when a close candidate exists.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    closest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

/// Optimal-string-alignment distance: insertions, deletions, substitutions
/// and transpositions of neighbours each cost one.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    let at = |i: usize, j: usize| i * width + j;
    for i in 0..=a.len() {
        if let Some(x) = d.get_mut(at(i, 0)) {
            *x = i;
        }
    }
    for j in 0..=b.len() {
        if let Some(x) = d.get_mut(at(0, j)) {
            *x = j;
        }
    }
    for (i, ca) in a.iter().enumerate() {
        for (j, cb) in b.iter().enumerate() {
            let get = |i, j| d.get(at(i, j)).copied().unwrap_or(usize::MAX / 2);
            let cost = usize::from(ca != cb);
            let mut best = (get(i, j + 1) + 1).min(get(i + 1, j) + 1).min(get(i, j) + cost);
            if i > 0 && j > 0 && a.get(i - 1) == Some(cb) && b.get(j - 1) == Some(ca) {
                best = best.min(get(i - 1, j - 1) + 1);
            }
            if let Some(x) = d.get_mut(at(i + 1, j + 1)) {
                *x = best;
            }
        }
    }
    d.last().copied().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_typos_and_ignores_strangers() {
        let names = ["looking", "human_present", "distance"];
        assert_eq!(closest("lookng", names), Some("looking"));
        assert_eq!(closest("loking", names), Some("looking"));
        assert_eq!(closest("lokoing", names), Some("looking"));
        assert_eq!(closest("banana", names), None);
        assert_eq!(closest("boolean", ["bool", "number"]), Some("bool"));
        assert_eq!(edit_distance("ab", "ba"), 1);
    }
}
