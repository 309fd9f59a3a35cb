//! [`dispatch!`]: one call for the run-time sample dimension and distance, made to the copy of
//! a generic function compiled for them (`D` the dimension, `TOR` the toroidal distance), so
//! that the hot loops see both as constants.

/// Calls `$f::<D, TOR>(args)` for the run-time `dim` (1..=8) and toroidal flag.
macro_rules! dispatch {
    ($dim:expr, $tor:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match ($dim, $tor) {
            (1, false) => $f::<1, false>($($arg),*),
            (1, true) => $f::<1, true>($($arg),*),
            (2, false) => $f::<2, false>($($arg),*),
            (2, true) => $f::<2, true>($($arg),*),
            (3, false) => $f::<3, false>($($arg),*),
            (3, true) => $f::<3, true>($($arg),*),
            (4, false) => $f::<4, false>($($arg),*),
            (4, true) => $f::<4, true>($($arg),*),
            (5, false) => $f::<5, false>($($arg),*),
            (5, true) => $f::<5, true>($($arg),*),
            (6, false) => $f::<6, false>($($arg),*),
            (6, true) => $f::<6, true>($($arg),*),
            (7, false) => $f::<7, false>($($arg),*),
            (7, true) => $f::<7, true>($($arg),*),
            (8, false) => $f::<8, false>($($arg),*),
            (8, true) => $f::<8, true>($($arg),*),
            // Invariant: every Mask has 1 ≤ dim ≤ MAX_DIM = 8 (checked by check_shape).
            _ => unreachable!("mask dimension outside 1..=8"),
        }
    };
}
pub(crate) use dispatch;
