//! A keyframe's signature: its bag of visual words and its features as 2-D camera-frame points.

use std::collections::BTreeMap;

use publishers::msg::camera::CameraFrame;

/// One feature: its visual word and its position in the camera frame (x forward, y left), m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feature {
    pub word: u32,
    pub point: [f64; 2],
}

/// What [`super::PlaceIndex`] indexes and [`super::verify()`] matches.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signature {
    /// word → occurrences; a `BTreeMap` so that every sum over words runs in one fixed order.
    words: BTreeMap<u32, u32>,
    /// Features in the frame's order.
    features: Vec<Feature>,
}

impl Signature {
    /// From a camera frame's features (only the first `feature_count`).
    pub fn from_frame(frame: &CameraFrame) -> Self {
        Self::from_features(frame.features())
    }

    /// From `(word, bearing rad, depth m)` triples, depth measured along the ray.
    ///
    /// A feature whose bearing or depth is not finite, or whose depth is not positive, is dropped:
    /// it has no usable position, and its word alone would make the bag disagree with the points.
    pub fn from_features(features: impl IntoIterator<Item = (u32, f64, f64)>) -> Self {
        Self::from_points(
            features
                .into_iter()
                .filter(|&(_, bearing, depth)| {
                    bearing.is_finite() && depth.is_finite() && depth > 0.0
                })
                .map(|(word, bearing, depth)| {
                    (word, [depth * bearing.cos(), depth * bearing.sin()])
                }),
        )
    }

    /// From `(word, [x, y])` camera-frame points; non-finite points are dropped.
    pub fn from_points(points: impl IntoIterator<Item = (u32, [f64; 2])>) -> Self {
        let mut signature = Signature::default();
        for (word, point) in points {
            if point.iter().all(|c| c.is_finite()) {
                *signature.words.entry(word).or_insert(0) += 1;
                signature.features.push(Feature { word, point });
            }
        }
        signature
    }

    /// The bag of words, word → occurrences, in word order.
    pub fn words(&self) -> &BTreeMap<u32, u32> {
        &self.words
    }

    /// The features kept, in input order.
    pub fn features(&self) -> &[Feature] {
        &self.features
    }

    /// Total word occurrences (the number of features kept).
    pub fn len(&self) -> usize {
        self.features.len()
    }

    /// Whether no feature was kept.
    pub fn is_empty(&self) -> bool {
        self.features.is_empty()
    }
}
