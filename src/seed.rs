//! Seeds derived from seeds: the Monte Carlo's trials and the matched noise's calibration
//! walks draw independent streams from one user seed.

/// splitmix64 of a combination of `a` and `b`: independent seed streams per (seed, index).
pub fn mix(a: u64, b: u64) -> u64 {
    let mut z = a.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ b.wrapping_add(0x632b_e59b_d9b4_e019);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
