//! Appearance-based (global) loop-closure detection with geometric verification, RTAB-Map style.
//!
//! Pure and deterministic (DESIGN §2): no clock, no I/O, no hashed collections (every map is a
//! `BTreeMap`, every list is in insertion or sorted order), and the only randomness is the RANSAC
//! sampler, drawn from an RNG the caller seeds.
//!
//! The pipeline for a new keyframe:
//! 1. [`Signature::from_frame`]: its bag of visual words and its features as 2-D points;
//! 2. [`PlaceIndex::query`]: tf-idf candidates among older places, the short-term memory excluded;
//! 3. [`verify()`]: RANSAC over 2-point SE(2) hypotheses on word-matched features, refit on the
//!    inliers, which yields the closure's relative transform and covariance for the pose graph.
//!
//! - [`signature`]: keyframe signatures
//! - [`index`]: the inverted tf-idf index
//! - [`correspondence`]: feature pairs by equal word id
//! - [`rigid`]: 2-point hypotheses and closed-form 2-D Procrustes
//! - [`verify`](mod@verify): RANSAC, refit and covariance
//! - [`settings`], [`error`]

pub mod correspondence;
pub mod error;
pub mod index;
pub mod rigid;
pub mod settings;
pub mod signature;
pub mod verify;

pub use error::LoopError;
pub use index::PlaceIndex;
pub use settings::VerifySettings;
pub use signature::{Feature, Signature};
pub use verify::{Match, Rejection, Verification, verify};
