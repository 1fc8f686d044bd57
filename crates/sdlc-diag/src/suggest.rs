//! "Did you mean" suggestions: the closest candidate to a misspelt word.
//!
//! The rules, in order (the first that finds something wins; ties go to the earlier
//! candidate, so results are deterministic and follow the caller's table order):
//! 1. a candidate equal to the word ignoring ASCII case (`Sphere` → `sphere`);
//! 2. the candidate at the smallest edit distance (optimal string alignment: insertions,
//!    deletions, substitutions and swaps of neighbours, comparing case-insensitively, with a
//!    case-only difference costing nothing extra), if that distance is at most a third of the
//!    word's length (at least 1), as rustc does;
//! 3. the shortest candidate that contains the word (4 bytes or more) as a camel-case part,
//!    ignoring case (`exponent` → `specularExponent`, `fraction` → `specularFraction`).
//!
//! Cost is bounded whatever the input: a word far longer than every candidate is rejected by
//! the length check before any distance is computed, and the distance works on two rows.

/// The closest candidate to `word`, if one is close enough to be worth suggesting.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    if word.is_empty() {
        return None;
    }
    let candidates: Vec<&'a str> = candidates.into_iter().collect();
    if let Some(c) = candidates.iter().find(|c| c.eq_ignore_ascii_case(word)) {
        return Some(c);
    }
    let a: Vec<char> = word.chars().map(|c| c.to_ascii_lowercase()).collect();
    let limit = (a.len() / 3).max(1);
    let mut rows = Rows::default();
    let mut best: Option<(usize, &'a str)> = None;
    for &c in &candidates {
        if let Some(d) = rows.distance(&a, c, limit)
            && best.is_none_or(|(bd, _)| d < bd)
        {
            best = Some((d, c));
        }
    }
    if let Some((_, c)) = best {
        return Some(c);
    }
    if word.len() >= 4 {
        let mut found: Option<&'a str> = None;
        for &c in &candidates {
            if contains_part(c, word) && found.is_none_or(|f| c.len() < f.len()) {
                found = Some(c);
            }
        }
        return found;
    }
    None
}

/// Whether `candidate` contains `word` (ignoring ASCII case) starting at a camel-case
/// boundary: the start of the candidate or an uppercase letter.
fn contains_part(candidate: &str, word: &str) -> bool {
    let bytes = candidate.as_bytes();
    (0..bytes.len()).any(|i| {
        (i == 0 || bytes[i].is_ascii_uppercase())
            && bytes
                .get(i..i + word.len())
                .is_some_and(|s| s.eq_ignore_ascii_case(word.as_bytes()))
    })
}

/// Buffers for [`Rows::distance`], reused across candidates.
#[derive(Default)]
struct Rows {
    b: Vec<char>,
    prev2: Vec<usize>,
    prev: Vec<usize>,
    cur: Vec<usize>,
}

impl Rows {
    /// Case-insensitive optimal-string-alignment distance between `a` (already lowercase)
    /// and `b`, or `None` when it exceeds `limit`.
    fn distance(&mut self, a: &[char], b: &str, limit: usize) -> Option<usize> {
        // An ASCII candidate (every keyword) has as many characters as bytes: most are
        // rejected by length before they are decoded (the fuzz targets spend a fifth of their
        // time in did-you-mean searches otherwise).
        if b.is_ascii() && a.len().abs_diff(b.len()) > limit {
            return None;
        }
        self.b.clear();
        self.b.extend(b.chars().map(|c| c.to_ascii_lowercase()));
        let b = &self.b;
        if a.len().abs_diff(b.len()) > limit {
            return None;
        }
        // Three rows: the one before the previous is needed for the transposition.
        self.prev2.clear();
        self.prev2.resize(b.len() + 1, 0);
        self.prev.clear();
        self.prev.extend(0..=b.len());
        self.cur.clear();
        self.cur.resize(b.len() + 1, 0);
        for i in 1..=a.len() {
            self.cur[0] = i;
            let mut row_min = i;
            for j in 1..=b.len() {
                let cost = usize::from(a[i - 1] != b[j - 1]);
                let mut d = (self.prev[j] + 1)
                    .min(self.cur[j - 1] + 1)
                    .min(self.prev[j - 1] + cost);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    d = d.min(self.prev2[j - 2] + 1);
                }
                self.cur[j] = d;
                row_min = row_min.min(d);
            }
            // Every later row is at least this row's minimum minus nothing: once the whole
            // row exceeds the limit (and the row before, for transpositions), give up.
            if row_min > limit && self.prev.iter().min().is_some_and(|&m| m > limit) {
                return None;
            }
            std::mem::swap(&mut self.prev2, &mut self.prev);
            std::mem::swap(&mut self.prev, &mut self.cur);
        }
        let d = self.prev[b.len()];
        (d <= limit).then_some(d)
    }
}

/// Case-insensitive optimal-string-alignment distance, or `None` when it exceeds `limit`.
#[cfg(test)]
fn distance(a: &str, b: &str, limit: usize) -> Option<usize> {
    let a: Vec<char> = a.chars().map(|c| c.to_ascii_lowercase()).collect();
    Rows::default().distance(&a, b, limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORDS: &[&str] = &[
        "sphere",
        "specular",
        "specularExponent",
        "specularFraction",
        "translate",
        "transparency",
        "reflectivity",
        "minReflectivity",
        "pop",
        "push",
        "cube",
        "cone",
    ];

    fn s(word: &str) -> Option<&'static str> {
        suggest(word, WORDS.iter().copied())
    }

    #[test]
    fn suggestions() {
        assert_eq!(s("Sphere"), Some("sphere"));
        assert_eq!(s("sphre"), Some("sphere"));
        assert_eq!(s("shpere"), Some("sphere"));
        assert_eq!(s("translat"), Some("translate"));
        assert_eq!(s("exponent"), Some("specularExponent"));
        assert_eq!(s("fraction"), Some("specularFraction"));
        assert_eq!(s("reflectivty"), Some("reflectivity"));
        assert_eq!(s("pops"), Some("pop"));
        // the first of equally close candidates wins
        assert_eq!(s("cubo"), Some("cube"));
    }

    #[test]
    fn no_suggestion_for_unrelated_words() {
        assert_eq!(s("extrude"), None);
        assert_eq!(s(""), None);
        assert_eq!(s("x"), None);
        assert_eq!(s("zz"), None);
        assert_eq!(s(&"a".repeat(100_000)), None);
        assert_eq!(suggest("sphere", []), None);
    }

    #[test]
    fn distance_is_osa() {
        assert_eq!(distance("ab", "ba", 5), Some(1));
        assert_eq!(distance("kitten", "sitting", 5), Some(3));
        assert_eq!(distance("kitten", "sitting", 2), None);
        assert_eq!(distance("", "abc", 3), Some(3));
    }
}
