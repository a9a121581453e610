//! "Did you mean": the nearest known name to a misspelt one, for messages about unknown keys,
//! variants, names and functions. The one rule, used by every reader: a candidate is suggested
//! when its edit distance to the word (Levenshtein, with a swap of two neighbouring characters
//! counting as one edit) is at least 1 and at most 1 for words of up to 3 characters, 2 for longer
//! ones; the nearest wins, the first listed on ties. A swap counting as one (`transfrom`,
//! `sni`) and a small fixed limit (no far-fetched guesses for long words) give the better
//! suggestions of the two rules the scene reader and the expression parser used before.
//!
//! This is the bottom layer: it imports nothing from the crate.

/// The candidate nearest to `word`, if one is near enough (see the module docs for the rule).
pub fn suggestion<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = if word.chars().count() <= 3 { 1 } else { 2 };
    candidates
        .into_iter()
        .map(|candidate| (edit_distance(word, candidate), candidate))
        .filter(|&(distance, _)| distance >= 1 && distance <= limit)
        .min_by_key(|&(distance, _)| distance)
        .map(|(_, candidate)| candidate)
}

/// " (did you mean `x`?)" for the [`suggestion`] among `candidates`, else "".
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    match suggestion(word, candidates.iter().copied()) {
        Some(close) => format!(" (did you mean `{close}`?)"),
        None => String::new(),
    }
}

/// Edit distance over characters: insertions, deletions, substitutions and swaps of two
/// neighbouring characters each count one (the optimal string alignment distance).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Three rows of the table: two back (for swaps), the previous and the current.
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current: Vec<usize> = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        current[0] = i;
        for j in 1..=b.len() {
            let substitution = previous[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            let mut best = substitution.min(previous[j] + 1).min(current[j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(before[j - 2] + 1);
            }
            current[j] = best;
        }
        std::mem::swap(&mut before, &mut previous);
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_edits_and_neighbour_swaps() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("radus", "radius"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("transfrom", "transform"), 1);
        assert_eq!(edit_distance("sni", "sin"), 1);
        assert_eq!(edit_distance("pots", "post"), 1);
        assert_eq!(edit_distance("centre", "center"), 1);
        assert_eq!(edit_distance("\u{3b1}\u{3b2}", "\u{3b2}\u{3b1}"), 1);
    }

    #[test]
    fn the_nearest_close_candidate_is_suggested() {
        assert_eq!(suggestion("radus", ["center", "radius"]), Some("radius"));
        assert_eq!(suggestion("sni", ["sqrt", "sin", "min"]), Some("sin"));
        // Ties go to the first candidate listed.
        assert_eq!(suggestion("ab", ["ac", "ad"]), Some("ac"));
        // Short words allow one edit, longer ones two.
        assert_eq!(suggestion("abc", ["axy"]), None);
        assert_eq!(suggestion("abcd", ["abxy"]), Some("abxy"));
        assert_eq!(suggestion("abcdef", ["abcxyz"]), None);
        // An exact match is no suggestion.
        assert_eq!(suggestion("sphere", ["sphere"]), None);
        assert_eq!(suggestion("qqq", ["alpha", "b"]), None);
    }

    #[test]
    fn did_you_mean_is_a_message_suffix() {
        assert_eq!(
            did_you_mean("glas", &["glass", "metal"]),
            " (did you mean `glass`?)"
        );
        assert_eq!(did_you_mean("wood", &["glass"]), "");
        assert_eq!(did_you_mean("x", &[]), "");
    }
}
