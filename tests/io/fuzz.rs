//! Byte-mutation fuzzing of every importer with proptest: valid files of each format are
//! mutated (bytes set, inserted, deleted, runs overwritten, the file cut short; PNG chunk
//! checksums optionally repaired so mutations reach the decoder) and fed to
//! `read_mask_bytes`. Every input must give a mask or an `Error::File`, never a panic.
//!
//! Cases per importer: `BLUENOISE_FUZZ_CASES` (default 5000). The counts are printed (run with
//! `--nocapture`) and recorded in docs/stability.md.

use std::cell::Cell;
use std::path::Path;

use bluenoise::io::{encode_mask, read_mask_bytes, Format};
use bluenoise::{Error, Mask};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRng, TestRunner};

/// One edit of a file.
#[derive(Clone, Debug)]
enum Edit {
    Set(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Overwrite(usize, Vec<u8>),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Half the positions fall in the first 64 bytes, where every format keeps its header.
    let pos = || prop_oneof![0..64usize, any::<usize>()];
    prop_oneof![
        4 => (pos(), any::<u8>()).prop_map(|(p, b)| Edit::Set(p, b)),
        1 => (pos(), any::<u8>()).prop_map(|(p, b)| Edit::Insert(p, b)),
        1 => pos().prop_map(Edit::Delete),
        1 => (pos(), proptest::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(p, run)| Edit::Overwrite(p, run)),
        1 => any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, edit: &Edit) {
    let len = bytes.len();
    if len == 0 {
        return;
    }
    match edit {
        Edit::Set(p, b) => bytes[p % len] = *b,
        Edit::Insert(p, b) => bytes.insert(p % (len + 1), *b),
        Edit::Delete(p) => {
            bytes.remove(p % len);
        }
        Edit::Overwrite(p, run) => {
            for (i, b) in run.iter().enumerate() {
                if let Some(slot) = bytes.get_mut(p % len + i) {
                    *slot = *b;
                }
            }
        }
        Edit::Truncate(p) => bytes.truncate(p % len),
    }
}

/// CRC-32 (ISO-HDLC, as PNG uses), bit by bit: the inputs are small.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Recomputes every PNG chunk's CRC, so that a mutation inside a chunk reaches its parser.
fn repair_png_crcs(bytes: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= bytes.len() {
        let len = u32::from_be_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
        let end = at + 8 + len as usize;
        if end + 4 > bytes.len() {
            return;
        }
        let crc = crc32(&bytes[at + 4..end]);
        bytes[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}

/// What happened to the inputs of one importer.
#[derive(Default)]
struct Tally {
    tried: Cell<u64>,
    accepted: Cell<u64>,
    rejected: Cell<u64>,
    guarded: Cell<u64>,
    panicked: Cell<u64>,
}

fn npy_header(dict: &str) -> Vec<u8> {
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    let mut header = dict.to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out
}

/// Valid files to mutate, per importer.
fn seeds(importer: &str) -> Vec<Vec<u8>> {
    let path = Path::new("seed");
    let mask = |w, h, d, seed| Mask::white(w, h, d, seed).unwrap();
    let encode = |m: &Mask, f| encode_mask(m, f, path).unwrap();
    match importer {
        "npy" => {
            let mut f8 = npy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (4, 6), }");
            f8.extend((0..24).flat_map(|i| (f64::from(i) / 24.0).to_le_bytes()));
            vec![
                encode(&mask(8, 8, 1, 1), Format::Npy),
                encode(&mask(5, 3, 3, 2), Format::Npy),
                f8,
            ]
        }
        "png" => vec![
            encode(&mask(8, 8, 1, 3), Format::Png8),
            encode(&mask(8, 6, 2, 4), Format::Png16),
            encode(&mask(5, 7, 3, 5), Format::Png16),
            encode(&mask(6, 6, 4, 6), Format::Png8),
        ],
        _ => vec![
            encode(&mask(8, 8, 1, 7), Format::Exr),
            encode(&mask(6, 5, 2, 8), Format::Exr),
            encode(&mask(4, 4, 4, 9), Format::Exr),
        ],
    }
}

fn fuzz(importer: &str) {
    let cases: u32 = std::env::var("BLUENOISE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000);
    let seeds = seeds(importer);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    // A fixed-seed generator: the same inputs on every run.
    let rng = TestRng::deterministic_rng(config.rng_algorithm);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(), 1..6),
        any::<bool>(),
    );
    let tally = Tally::default();
    let path = Path::new("fuzzed");
    let started = std::time::Instant::now();
    let result = runner.run(&strategy, |(seed, edits, repair)| {
        let mut bytes = seeds[seed].clone();
        for e in &edits {
            apply(&mut bytes, e);
        }
        if repair && importer == "png" {
            repair_png_crcs(&mut bytes);
        }
        tally.tried.set(tally.tried.get() + 1);
        let outcome = std::panic::catch_unwind(|| read_mask_bytes(&bytes, path));
        let counter = match outcome {
            Ok(Ok(_)) => &tally.accepted,
            Ok(Err(Error::File { problem, .. })) if problem.contains("internal panic") => {
                &tally.guarded
            }
            Ok(Err(Error::File { .. })) => &tally.rejected,
            Ok(Err(other)) => panic!("{importer}: not a file error: {other}"),
            Err(_) => &tally.panicked,
        };
        counter.set(counter.get() + 1);
        Ok(())
    });
    assert!(result.is_ok(), "{result:?}");
    println!(
        "importer fuzzing, {importer}: {} inputs tried, {} accepted, {} rejected with an error, \
         {} decoder panics caught by the guard, {} panics ({:.1} s)",
        tally.tried.get(),
        tally.accepted.get(),
        tally.rejected.get(),
        tally.guarded.get(),
        tally.panicked.get(),
        started.elapsed().as_secs_f64()
    );
    assert_eq!(tally.tried.get(), u64::from(cases));
    assert_eq!(tally.panicked.get(), 0, "{importer}: panics escaped");
    assert_eq!(
        tally.guarded.get(),
        0,
        "{importer}: the decoder panicked inside the guard"
    );
}

#[test]
fn fuzz_npy_importer() {
    fuzz("npy");
}

#[test]
fn fuzz_png_importer() {
    fuzz("png");
}

#[test]
fn fuzz_exr_importer() {
    fuzz("exr");
}
