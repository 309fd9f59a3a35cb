//! Does cutting a run into many steps cost time? The default 128×128 d = 2 run, stepped in
//! chunks of 65 536 swap attempts (`generate`'s 16 steps), 8 192 (the explorer's 128 steps)
//! and 2 048 (512 steps), 5 interleaved repeats. Behind BENCHMARKS.md "Explorer": the chunks
//! are not what slows the explorer's runs.
//!
//! `cargo run --release --features research --example chunk_cost`

use bluenoise::mask::GenerateSpec;
use std::time::Instant;
/// Times the three chunkings, interleaved.
fn main() {
    let spec = GenerateSpec {
        width: 128,
        height: 128,
        dim: 2,
        seed: 1,
        ..GenerateSpec::default()
    };
    for rep in 0..5 {
        for &chunk in &[65536u64, 8192, 2048] {
            let start = Instant::now();
            let mut g = spec.begin().unwrap();
            let mut steps = 0;
            loop {
                let s = g.step(chunk);
                steps += 1;
                if s.converged {
                    break;
                }
            }
            println!(
                "rep {rep} chunk {chunk}: {:.3} s, {steps} steps",
                start.elapsed().as_secs_f64()
            );
        }
    }
}
