//! The node's random streams: one ChaCha8 stream per consumer, all from the one seed, so that
//! changing one sensor (its rate, or whether it runs) never shifts another's noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Who draws from a stream. The numbers are part of the replay contract: never reuse or renumber.
#[derive(Debug, Clone, Copy)]
#[repr(u64)]
pub(crate) enum Stream {
    Texture = 1,
    Slip = 2,
    ImuBase = 3,
    ImuCamera = 4,
    WheelEncoders = 5,
    CameraEncoder = 6,
    Lidar = 7,
    Camera = 8,
}

/// The stream `stream` of the generator seeded with `seed`.
pub(crate) fn stream(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

/// One standard normal draw.
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    rng.sample(rand_distr::StandardNormal)
}

/// One uniform draw in [0, 1).
pub(crate) fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    rng.random::<f64>()
}
