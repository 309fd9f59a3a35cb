//! Swap proposals: a local or global partner, and value moves (the holder of a nearby value),
//! steered or not.

use crate::mask::anneal::config::Proposal;
use crate::mask::anneal::steering::Balance;
use crate::mask::anneal::value_moves::ValueIndex;
use crate::mask::energy::planes::Planes;
use crate::rng::Rng;

/// Draws a swap proposal (a, b), a ≠ b, or `None` when the drawn partner is `a` itself.
#[inline(always)]
pub(crate) fn propose(
    rng: &mut Rng,
    proposal: Proposal,
    w: usize,
    h: usize,
) -> Option<(usize, usize)> {
    let n = w * h;
    let a = rng.index(n);
    let b = match proposal {
        Proposal::Global => {
            let b = rng.index(n - 1);
            if b >= a {
                b + 1
            } else {
                b
            }
        }
        Proposal::Local { radius } => {
            let side = 2 * radius + 1;
            let centre = side * side / 2;
            let mut k = rng.index(side * side - 1);
            if k >= centre {
                k += 1;
            }
            let ox = (k % side) as i64 - radius as i64;
            let oy = (k / side) as i64 - radius as i64;
            let bx = ((a % w) as i64 + ox).rem_euclid(w as i64) as usize;
            let by = ((a / w) as i64 + oy).rem_euclid(h as i64) as usize;
            by * w + bx
        }
    };
    (a != b).then_some((a, b))
}

/// A value move (a, b): a uniform, b the pixel holding a value drawn near a's (see
/// `mask::anneal::value_moves`); `None` when the draw finds no other pixel.
#[inline(always)]
fn propose_value<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    let a = rng.index(n);
    let s: [f32; D] = std::array::from_fn(|k| planes.get(k, a % w, a / w));
    let b = values.propose(rng, &s)?;
    (a != b).then_some((a, b))
}

/// A steered value move (see `mask::anneal::steering`): a uniform, b the best rated of `candidates`
/// partners drawn as [`propose_value`] draws one; `None` when no draw finds another pixel.
#[inline(always)]
fn propose_value_steered<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    (candidates, balance): (usize, &Balance),
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    let a = rng.index(n);
    let sa: [f32; D] = std::array::from_fn(|k| planes.get(k, a % w, a / w));
    let mut best: Option<(usize, f32)> = None;
    for _ in 0..candidates {
        let Some(b) = values.propose(rng, &sa) else {
            continue;
        };
        if b == a {
            continue;
        }
        let sb: [f32; D] = std::array::from_fn(|k| planes.get(k, b % w, b / w));
        let score = balance.score::<D>(a, b, &sa, &sb);
        if best.is_none_or(|(_, s)| score < s) {
            best = Some((b, score));
        }
    }
    best.map(|(b, _)| (a, b))
}

/// A value move, steered when the annealer keeps a low-pass field.
#[inline(always)]
pub(crate) fn propose_value_move<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    steering: Option<(usize, &Balance)>,
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    match steering {
        Some(steering) => propose_value_steered::<D>(rng, planes, values, steering, w, n),
        None => propose_value::<D>(rng, planes, values, w, n),
    }
}
