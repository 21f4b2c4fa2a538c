//! Which numbers an answer rules out: negated mentions and quantities.

use super::{is_word, skip_ws, starts_word_at};

/// Words that turn what follows in their clause into something not to do.
const NEGATIONS: [&str; 16] = [
    "not",
    "never",
    "avoid",
    "avoids",
    "avoiding",
    "avoided",
    "except",
    "excluding",
    "exclude",
    "without",
    "nor",
    "neither",
    "cannot",
    "instead",
    "rather",
    "none",
];

/// Whether the clause that holds `at`, up to `at`, negates: it holds one of [`NEGATIONS`], a
/// contraction in `n't`, or `no` used as a word (not the `no.` of `path no. 2`).
pub(super) fn negated(chars: &[char], at: usize) -> bool {
    let mut start = at.min(chars.len());
    while start > 0 {
        let c = chars[start - 1];
        let ends_clause = match c {
            ',' | ';' | ':' | '!' | '?' | '\n' => true,
            // A full stop ends a clause, but not in "no. 2" or "2.5".
            '.' => {
                let decimal = chars.get(start).is_some_and(char::is_ascii_digit);
                let abbreviation = start >= 3
                    && chars[start - 3].eq_ignore_ascii_case(&'n')
                    && chars[start - 2].eq_ignore_ascii_case(&'o');
                !decimal && !abbreviation
            }
            _ => false,
        };
        if ends_clause || (start >= 4 && starts_word_at(chars, start - 4, "but") && !is_word(c)) {
            break;
        }
        start -= 1;
    }
    let clause: String = chars[start..at.min(chars.len())].iter().collect::<String>().to_lowercase();
    let clause = clause.replace(['’', '`'], "'");
    clause
        .split(|c: char| !(c.is_alphanumeric() || c == '\''))
        .filter(|w| !w.is_empty())
        .any(|w| NEGATIONS.contains(&w) || w.ends_with("n't") || (w == "no" && !clause.contains("no.")))
}

/// Units and plurals after which a number is a quantity (`3 paths`, `2 m`), not an id.
const QUANTITY_WORDS: [&str; 22] = [
    "paths",
    "trajectories",
    "options",
    "candidates",
    "lines",
    "routes",
    "ways",
    "choices",
    "m",
    "meter",
    "meters",
    "metre",
    "metres",
    "cm",
    "km",
    "s",
    "sec",
    "seconds",
    "degrees",
    "deg",
    "times",
    "people",
];

/// Whether the number ending at `end` is followed by a unit, a plural noun or `%`.
pub(super) fn quantity_after(chars: &[char], end: usize) -> bool {
    let i = skip_ws(chars, end);
    if matches!(chars.get(i), Some('%' | '°')) {
        return true;
    }
    let word: String =
        chars[i.min(chars.len())..].iter().take_while(|&&c| is_word(c)).collect::<String>().to_lowercase();
    QUANTITY_WORDS.contains(&word.as_str())
}
