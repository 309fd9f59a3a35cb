//! What the experiment examples share: their `key=value` arguments, and the Metropolis step of
//! their plain scalar annealers.

use std::collections::HashMap;

use bluenoise::mask::Mask;
use bluenoise::rng::Rng;

/// The process's `key=value` arguments (anything else is ignored).
pub fn args() -> HashMap<String, String> {
    std::env::args()
        .skip(1)
        .filter_map(|a| {
            a.split_once('=')
                .map(|(k, v)| (k.to_string(), v.to_string()))
        })
        .collect()
}

/// The comma-separated numbers under `key`, or those of `default`; panics naming a bad one.
pub fn list(args: &HashMap<String, String>, key: &str, default: &str) -> Vec<f64> {
    args.get(key)
        .map(String::as_str)
        .unwrap_or(default)
        .split(',')
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{key}: bad number {v}"))
        })
        .collect()
}

/// The Metropolis test of the swap a ↔ b of energy change `d` at `temperature` (rejected
/// without a draw beyond d/T = 37, where exp(−d/T) is below a draw's resolution) and, when it
/// passes, the swap itself, kept in step with `id` (the start pixel whose value each pixel now
/// holds) and `pos` (the pixel holding each start pixel's value). Whether it was made.
#[allow(dead_code)] // Not every example that includes this module anneals.
pub fn metropolis_swap(
    mask: &mut Mask,
    (id, pos): (&mut [usize], &mut [usize]),
    rng: &mut Rng,
    (a, b): (usize, usize),
    d: f64,
    temperature: f64,
) -> bool {
    let x = d / temperature;
    if !(d < 0.0 || (x < 37.0 && rng.next_f64() < (-x).exp())) {
        return false;
    }
    mask.swap_pixels(a, b);
    let (ia, ib) = (id[a], id[b]);
    id.swap(a, b);
    pos[ia] = b;
    pos[ib] = a;
    true
}
