//! A seed names an episode, so the generator behind it is pinned: every seeded stream in the
//! workspace is `rand_chacha::ChaCha12Rng`. These first draws were recorded from rand 0.8.8's
//! `StdRng` (ChaCha12 inside) before the swap, over which every result in docs/RESULTS.md was
//! made; if a dependency update changes them, every episode changes with it.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// (seed, first u64 of `ChaCha12Rng::seed_from_u64(seed)`): a test seed, the last test seed,
/// a validation seed.
const FIRST_DRAWS: [(u64, u64); 3] = [
    (0, 0xbb2a_3fb2_cd2c_6f7f),
    (119, 0xa9da_d3c3_fb18_6882),
    (5000, 0x0f3b_6851_e88f_4aa6),
];

#[test]
fn a_seed_names_the_same_stream_as_when_the_results_were_made() {
    for (seed, first) in FIRST_DRAWS {
        let drawn = ChaCha12Rng::seed_from_u64(seed).next_u64();
        assert_eq!(
            drawn, first,
            "seed {seed}: ChaCha12's first draw is {drawn:#018x}, the results were made with {first:#018x}"
        );
    }
}
