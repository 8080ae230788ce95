//! One seed, many independent random streams.
//!
//! The scenario's `seed` keys a ChaCha8 generator; each subsystem draws from its own stream
//! (ChaCha's 64-bit stream id), so extra draws in one subsystem never shift another's numbers,
//! and results are the same on every platform (unlike `StdRng`, whose algorithm may change).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The subsystems that draw random numbers, each with its own stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Lidar range noise.
    Lidar = 1,
    /// Wheel odometry's error.
    Odometry = 2,
    /// The occupant's schedule, wandering and irregular changes.
    Occupant = 3,
    /// The camera's sensor noise (and, for fixtures, the shots' conditions).
    Camera = 4,
    /// The particle filter's samples.
    Localisation = 5,
    /// Where kidnapped-robot trials put the robot.
    Kidnap = 6,
    /// Where `scenario new` hangs the first object and puts the occupant's first place.
    Layout = 7,
}

/// The generator of `stream` under `seed`.
pub fn rng_for(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_independent_and_repeatable() {
        let a: u64 = rng_for(7, Stream::Lidar).random();
        let b: u64 = rng_for(7, Stream::Odometry).random();
        let again: u64 = rng_for(7, Stream::Lidar).random();
        assert_eq!(a, again);
        assert_ne!(a, b);
        assert_ne!(a, rng_for(8, Stream::Lidar).random::<u64>());
    }
}
