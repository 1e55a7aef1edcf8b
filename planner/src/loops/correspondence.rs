//! Putative feature pairs between two signatures: same visual word, geometry not yet checked.

use std::collections::BTreeMap;

use super::signature::Signature;

/// A putative pair: index of a query feature and index of a candidate feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pair {
    pub query: usize,
    pub candidate: usize,
}

/// Feature indices grouped by word, each group ascending.
fn by_word(signature: &Signature) -> BTreeMap<u32, Vec<usize>> {
    let mut groups: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, f) in signature.features().iter().enumerate() {
        groups.entry(f.word).or_default().push(i);
    }
    groups
}

/// All pairs of features with equal words, for each word whose `a·b` pairs are at most
/// `max_pairs_per_word`; at most `max_pairs` in all. Ordered by word, then query index, then
/// candidate index, so the list, and the RANSAC that samples it, never depends on hashing.
pub fn pairs(
    query: &Signature,
    candidate: &Signature,
    max_pairs_per_word: usize,
    max_pairs: usize,
) -> Vec<Pair> {
    let q = by_word(query);
    let c = by_word(candidate);
    let mut out = Vec::new();
    for (word, qs) in &q {
        let Some(cs) = c.get(word) else { continue };
        if qs.len().saturating_mul(cs.len()) > max_pairs_per_word {
            continue;
        }
        for &qi in qs {
            for &ci in cs {
                if out.len() == max_pairs {
                    return out;
                }
                out.push(Pair {
                    query: qi,
                    candidate: ci,
                });
            }
        }
    }
    out
}
