//! The places' inverted index: tf-idf appearance scores of a new keyframe against older places.
//!
//! Weights are RTAB-Map's (`Memory::computeLikelihood`): a word w of place i weighs
//! `tf · idf = (n_wi / n_i) · idf(w)`. The idf is smoothed to `log10(1 + N / n_w)` (N places,
//! n_w of them containing w) instead of RTAB-Map's `log10(N / n_w)`: with the plain form a word
//! present in every place, and every word while the index holds a single place, weighs exactly
//! zero, so the first revisit could never score.
//!
//! Normalisation: the score is the **cosine** between the query's and the place's tf-idf vectors,
//! in [0, 1]: 0 when they share no word, 1 when their word histograms are proportional. RTAB-Map
//! sums un-normalised products and then turns them into a posterior through its likelihood
//! adjustment and Bayes filter, and its `Rtabmap/LoopThr` = 0.11 is on that posterior; we have no
//! filter, so the cosine gives a per-frame score on a fixed scale where a threshold means the same
//! thing whatever the number of places or features. A score is an appearance hypothesis only:
//! look-alike places score high too (the vocabulary is finite), which [`super::verify()`] catches.

use std::collections::BTreeMap;

use super::error::LoopError;
use super::signature::Signature;

/// One indexed place's bag of words.
#[derive(Clone, Debug)]
struct Place {
    id: u32,
    words: BTreeMap<u32, u32>,
    total: u32,
}

/// Inverted index of places (keyframes) by visual word.
///
/// Places are kept in insertion order, which is also their age: the last `exclude_recent` added
/// are the short-term memory and never candidates.
#[derive(Clone, Debug, Default)]
pub struct PlaceIndex {
    /// Places in insertion order.
    places: Vec<Place>,
    /// node id → position in `places`.
    by_id: BTreeMap<u32, usize>,
    /// word → positions in `places` of the places containing it, ascending.
    postings: BTreeMap<u32, Vec<usize>>,
}

impl PlaceIndex {
    /// An empty index.
    pub fn new() -> Self {
        Self::default()
    }

    /// Places indexed.
    pub fn len(&self) -> usize {
        self.places.len()
    }

    /// Whether no place is indexed.
    pub fn is_empty(&self) -> bool {
        self.places.is_empty()
    }

    /// Adds a place as the newest one. A place without features is stored (it still ages the
    /// short-term memory) but can never score.
    pub fn add(&mut self, node_id: u32, signature: &Signature) -> Result<(), LoopError> {
        if self.by_id.contains_key(&node_id) {
            return Err(LoopError::DuplicateNode { node: node_id });
        }
        let at = self.places.len();
        for &word in signature.words().keys() {
            self.postings.entry(word).or_default().push(at);
        }
        let total = signature
            .words()
            .values()
            .map(|&n| u64::from(n))
            .sum::<u64>();
        self.places.push(Place {
            id: node_id,
            words: signature.words().clone(),
            total: u32::try_from(total).unwrap_or(u32::MAX),
        });
        self.by_id.insert(node_id, at);
        Ok(())
    }

    /// Smoothed inverse document frequency of a word found in `containing` of the places.
    fn idf(&self, containing: usize) -> f64 {
        let n = self.places.len() as f64;
        (1.0 + n / containing.max(1) as f64).log10()
    }

    /// The tf-idf cosine of `signature` against every place except the `exclude_recent` newest,
    /// best first; ties go to the lower node id. Places sharing no word are left out.
    pub fn query(&self, signature: &Signature, exclude_recent: usize) -> Vec<(u32, f64)> {
        let eligible = self.places.len().saturating_sub(exclude_recent);
        let q_total = signature.len();
        if eligible == 0 || q_total == 0 {
            return Vec::new();
        }
        // Dot products, accumulated word by word in word order, so each sum is formed in one
        // fixed order whatever the insertion history.
        let mut dot = vec![0.0_f64; eligible];
        let mut touched = vec![false; eligible];
        let mut q_norm2 = 0.0;
        for (&word, &n_wq) in signature.words() {
            let Some(posting) = self.postings.get(&word) else {
                // A word no place has: it is in the query's norm with the weight a word seen once
                // would get, since the query, once added, will be that one place.
                let w = (f64::from(n_wq) / q_total as f64) * self.idf(1);
                q_norm2 += w * w;
                continue;
            };
            let idf = self.idf(posting.len());
            let wq = (f64::from(n_wq) / q_total as f64) * idf;
            q_norm2 += wq * wq;
            for &at in posting.iter().take_while(|&&at| at < eligible) {
                let place = &self.places[at];
                let n_wi = place.words.get(&word).copied().unwrap_or(0);
                dot[at] += wq * (f64::from(n_wi) / f64::from(place.total.max(1))) * idf;
                touched[at] = true;
            }
        }
        let mut scores: Vec<(u32, f64)> = Vec::new();
        for (at, place) in self.places[..eligible].iter().enumerate() {
            if !touched[at] {
                continue;
            }
            let norm2 = self.place_norm2(place);
            let denom = (q_norm2 * norm2).sqrt();
            if denom > 0.0 && denom.is_finite() {
                // Clamped: rounding may push proportional histograms a hair above 1.
                scores.push((place.id, (dot[at] / denom).clamp(0.0, 1.0)));
            }
        }
        scores.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        scores
    }

    /// Squared norm of a place's tf-idf vector under the current idf (which moves as places are
    /// added, so it is not cached).
    fn place_norm2(&self, place: &Place) -> f64 {
        let total = f64::from(place.total.max(1));
        place
            .words
            .iter()
            .map(|(word, &n)| {
                let containing = self.postings.get(word).map_or(1, Vec::len);
                let w = (f64::from(n) / total) * self.idf(containing);
                w * w
            })
            .sum()
    }
}
