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
//! The parser's error recovery asks for a suggestion at every unknown word it skips, so the
//! search is also cheap per candidate: two lower bounds of the distance (the difference in
//! length, and the letters one word has that the other lacks) reject almost every candidate
//! before the quadratic distance is computed, and the limit tightens to the best distance
//! found so far. Neither changes which candidate wins.

/// The closest candidate to `word`, if one is close enough to be worth suggesting.
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    Candidates::new(candidates).suggest(word)
}

/// A candidate list prepared once for many searches (the parser's keyword table): each
/// candidate's letters are counted in advance.
#[derive(Debug)]
pub struct Candidates<'a> {
    items: Vec<Candidate<'a>>,
}

#[derive(Debug)]
struct Candidate<'a> {
    text: &'a str,
    /// Characters (not bytes): the length bound needs the count the distance works on.
    chars: usize,
    letters: Letters,
}

impl<'a> Candidates<'a> {
    /// The candidates in the order ties are broken in.
    pub fn new(candidates: impl IntoIterator<Item = &'a str>) -> Candidates<'a> {
        let items = candidates
            .into_iter()
            .map(|text| Candidate {
                text,
                chars: text.chars().count(),
                letters: Letters::of(text.chars().map(|c| c.to_ascii_lowercase())),
            })
            .collect();
        Candidates { items }
    }

    /// The closest candidate to `word`, by the rules of the module documentation.
    pub fn suggest(&self, word: &str) -> Option<&'a str> {
        if word.is_empty() {
            return None;
        }
        if let Some(c) = self
            .items
            .iter()
            .find(|c| c.text.eq_ignore_ascii_case(word))
        {
            return Some(c.text);
        }
        let a: Vec<char> = word.chars().map(|c| c.to_ascii_lowercase()).collect();
        let a_letters = Letters::of(a.iter().copied());
        let limit = (a.len() / 3).max(1);
        let mut rows = Rows::default();
        let mut best: Option<(usize, &'a str)> = None;
        for c in &self.items {
            // Only a strictly closer candidate replaces the best one (ties keep the earlier).
            let limit = best.map_or(limit, |(bd, _)| bd - 1);
            if a.len().abs_diff(c.chars) > limit || a_letters.unmatched(&c.letters) > limit {
                continue;
            }
            if let Some(d) = rows.distance(&a, c.text, limit) {
                best = Some((d, c.text));
                if d == 0 {
                    break; // nothing is closer (and `bd - 1` above needs `bd > 0`)
                }
            }
        }
        if let Some((_, c)) = best {
            return Some(c);
        }
        if word.len() >= 4 {
            let mut found: Option<&'a str> = None;
            for c in &self.items {
                if contains_part(c.text, word) && found.is_none_or(|f| c.text.len() < f.len()) {
                    found = Some(c.text);
                }
            }
            return found;
        }
        None
    }
}

/// How many characters of a word fall in each of 32 buckets (the low five bits of the
/// lowercase code point: every ASCII letter has its own).
#[derive(Clone, Copy, Debug)]
struct Letters([u16; 32]);

impl Letters {
    fn of(chars: impl Iterator<Item = char>) -> Letters {
        let mut n = [0u16; 32];
        for c in chars {
            let b = &mut n[(c as u32 & 31) as usize];
            *b = b.saturating_add(1);
        }
        Letters(n)
    }

    /// A lower bound of the edit distance between the two words: each edit removes at most
    /// one unmatched character from either side (a substitution one from each, a swap none),
    /// so the distance is at least the larger of the two unmatched counts. Sharing buckets
    /// only hides differences, so the bound stays a lower bound.
    fn unmatched(&self, other: &Letters) -> usize {
        let (mut more, mut fewer) = (0usize, 0usize);
        for (&x, &y) in self.0.iter().zip(&other.0) {
            if x > y {
                more += usize::from(x - y);
            } else {
                fewer += usize::from(y - x);
            }
        }
        more.max(fewer)
    }
}

/// Whether `candidate` contains `word` (ignoring ASCII case) starting at a camel-case
/// boundary: the start of the candidate or an uppercase letter.
fn contains_part(candidate: &str, word: &str) -> bool {
    let (bytes, word) = (candidate.as_bytes(), word.as_bytes());
    let Some(last) = bytes.len().checked_sub(word.len()) else {
        return false; // the word is longer than the candidate
    };
    (0..=last).any(|i| {
        (i == 0 || bytes[i].is_ascii_uppercase())
            && bytes[i..i + word.len()].eq_ignore_ascii_case(word)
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

    /// The search without its lower bounds: every candidate's distance, the first smallest.
    fn reference<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
        if word.is_empty() {
            return None;
        }
        if let Some(c) = candidates.iter().find(|c| c.eq_ignore_ascii_case(word)) {
            return Some(c);
        }
        let limit = (word.chars().count() / 3).max(1);
        let mut best: Option<(usize, &'a str)> = None;
        for &c in candidates {
            if let Some(d) = distance(word, c, limit)
                && best.is_none_or(|(bd, _)| d < bd)
            {
                best = Some((d, c));
            }
        }
        if best.is_some() || word.len() < 4 {
            return best.map(|(_, c)| c);
        }
        candidates
            .iter()
            .copied()
            .filter(|c| contains_part(c, word))
            .fold(None, |f: Option<&str>, c| match f {
                Some(f) if f.len() <= c.len() => Some(f),
                _ => Some(c),
            })
    }

    /// The pruned search finds what the exhaustive one finds, on words made by editing the
    /// candidates (where pruning matters: near misses, ties, case and non-ASCII letters).
    #[test]
    fn lower_bounds_change_no_answer() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        let alphabet: Vec<char> = "aeiourstnlpcSRxé–0 ".chars().collect();
        for _ in 0..20_000 {
            let mut w: Vec<char> = WORDS[next(WORDS.len())].chars().collect();
            for _ in 0..next(5) {
                let at = next(w.len() + 1);
                match next(4) {
                    0 if at < w.len() => {
                        w.remove(at);
                    }
                    1 if at < w.len() => w[at] = alphabet[next(alphabet.len())],
                    2 if at + 1 < w.len() => w.swap(at, at + 1),
                    _ => w.insert(at, alphabet[next(alphabet.len())]),
                }
            }
            let w: String = w.into_iter().collect();
            assert_eq!(s(&w), reference(&w, WORDS), "{w:?}");
        }
    }

    #[test]
    fn distance_is_osa() {
        assert_eq!(distance("ab", "ba", 5), Some(1));
        assert_eq!(distance("kitten", "sitting", 5), Some(3));
        assert_eq!(distance("kitten", "sitting", 2), None);
        assert_eq!(distance("", "abc", 3), Some(3));
    }
}
