//! Import and export of masks: round trips per format, the sidecar, atomic and no-clobber
//! writes, bad input, the reference masks from other tools, and byte-mutation fuzzing.

use std::path::{Path, PathBuf};

use bluenoise::io::{
    read_mask, read_mask_bytes, read_npy, read_sidecar, sidecar_path, write_mask, write_npy,
    Format, Sidecar,
};
use bluenoise::mask::BELOW_ONE;
use bluenoise::spectrum::SpectrumAnalyzer;
use bluenoise::{Error, Mask};

#[path = "io/fuzz.rs"]
mod fuzz;

/// A .npy file with the given header dictionary and raw data.
fn npy_bytes(dict: &str, data: &[u8]) -> Vec<u8> {
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    let mut header = dict.to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// The problem text of an [`Error::File`], after checking it names `path`.
fn file_problem(result: bluenoise::Result<Mask>, path: &Path) -> String {
    match result {
        Err(Error::File { path: p, problem }) => {
            assert_eq!(p, path);
            problem
        }
        other => panic!(
            "expected a file error for {}, got {other:?}",
            path.display()
        ),
    }
}

#[test]
fn npy_and_exr_round_trip_exactly_with_their_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [(16, 16, 1), (7, 5, 2), (1, 9, 3), (12, 3, 4), (5, 4, 8)];
    for (i, &(w, h, d)) in cases.iter().enumerate() {
        let mask = Mask::white(w, h, d, i as u64).unwrap();
        let mut formats = vec![Format::Npy];
        if d <= 4 {
            formats.push(Format::Exr);
        }
        for format in formats {
            let path = dir.path().join(format!("m{i}_{0}.{0}", format.name()));
            let mut sidecar = Sidecar::for_mask(&mask);
            sidecar.seed = Some(i as u64);
            sidecar.energy = Some(12.5);
            write_mask(&path, &mask, format, &sidecar, false).unwrap();
            assert_eq!(read_mask(&path).unwrap(), mask, "{}", path.display());
            let side = read_sidecar(&path).unwrap().unwrap();
            assert_eq!((side.width, side.height, side.dim), (w, h, d));
            assert_eq!(side.format, format.name());
            assert_eq!((side.seed, side.energy), (Some(i as u64), Some(12.5)));
            assert!(side.quantisation.contains("exact"));
        }
    }
}

#[test]
fn png_round_trips_within_half_an_lsb() {
    let dir = tempfile::tempdir().unwrap();
    for (format, bits) in [(Format::Png8, 8), (Format::Png16, 16)] {
        for d in 1..=4 {
            let mask = Mask::white(33, 17, d, 100 + d as u64).unwrap();
            let path = dir.path().join(format!("m{bits}_{d}.png"));
            write_mask(&path, &mask, format, &Sidecar::default(), false).unwrap();
            let back = read_mask(&path).unwrap();
            assert_eq!((back.width(), back.height(), back.dim()), (33, 17, d));
            let half_lsb = 0.5 / f64::from(1u32 << bits);
            let worst = mask
                .values()
                .iter()
                .zip(back.values())
                .map(|(a, b)| (f64::from(*a) - f64::from(*b)).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= half_lsb,
                "{bits}-bit d={d}: error {worst} > {half_lsb}"
            );
            let side = read_sidecar(&path).unwrap().unwrap();
            assert!(side.quantisation.contains(&format!("{}", 1u32 << bits)));
        }
    }
}

#[test]
fn existing_files_are_kept_unless_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mask.npy");
    let first = Mask::white(4, 4, 1, 1).unwrap();
    let second = Mask::white(4, 4, 1, 2).unwrap();
    write_mask(&path, &first, Format::Npy, &Sidecar::default(), false).unwrap();
    assert!(sidecar_path(&path).ends_with("mask.json") && sidecar_path(&path).exists());
    let e = write_mask(&path, &second, Format::Npy, &Sidecar::default(), false).unwrap_err();
    assert!(
        e.to_string().contains("mask.npy") && e.to_string().contains("exists"),
        "{e}"
    );
    assert_eq!(read_mask(&path).unwrap(), first);
    // The sidecar alone existing also blocks the write, and nothing is written.
    let other = dir.path().join("other.npy");
    std::fs::write(sidecar_path(&other), "{}").unwrap();
    assert!(write_mask(&other, &second, Format::Npy, &Sidecar::default(), false).is_err());
    assert!(!other.exists());
    write_mask(&path, &second, Format::Npy, &Sidecar::default(), true).unwrap();
    assert_eq!(read_mask(&path).unwrap(), second);
    // write_npy alone: same rule, no sidecar.
    let bare = dir.path().join("bare.npy");
    write_npy(&bare, &first, false).unwrap();
    assert!(write_npy(&bare, &second, false).is_err());
    assert_eq!(read_npy(&bare).unwrap(), first);
    assert!(!sidecar_path(&bare).exists());
}

#[test]
fn a_refused_export_leaves_the_old_file_intact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mask.png");
    let old = Mask::white(4, 4, 2, 1).unwrap();
    write_mask(&path, &old, Format::Png16, &Sidecar::default(), false).unwrap();
    let before = std::fs::read(&path).unwrap();
    // d = 5 does not fit a PNG: an error naming the file, and the old file untouched.
    let wide = Mask::white(4, 4, 5, 1).unwrap();
    let e = write_mask(&path, &wide, Format::Png16, &Sidecar::default(), true).unwrap_err();
    assert!(
        e.to_string().contains("mask.png") && e.to_string().contains("d = 5"),
        "{e}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
    // A NaN in the sidecar is refused before anything is written.
    let bad = Sidecar {
        seconds: Some(f64::NAN),
        ..Sidecar::default()
    };
    assert!(write_mask(&path, &old, Format::Npy, &bad, true).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn npy_variants_from_other_tools_are_read() {
    let p = Path::new("variant.npy");
    // float64, 2-D shape (H, W) = (2, 3): d = 1, and 1.0 maps below one.
    let values = [0.0, 0.25, 0.5, 0.75, 1.0, 0.125];
    let bytes = npy_bytes(
        "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }",
        &f64_bytes(&values),
    );
    let m = read_mask_bytes(&bytes, p).unwrap();
    assert_eq!((m.width(), m.height(), m.dim()), (3, 2, 1));
    assert_eq!(m.values()[4], BELOW_ONE);
    assert_eq!(m.values()[5], 0.125);
    // float32, (H, W, d) = (1, 2, 2).
    let bytes = npy_bytes(
        "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 2), }",
        &f32_bytes(&[0.1, 0.2, 0.3, 0.4]),
    );
    let m = read_mask_bytes(&bytes, p).unwrap();
    assert_eq!((m.width(), m.height(), m.dim()), (2, 1, 2));
    assert_eq!(m.pixel(1), &[0.3, 0.4]);
}

#[test]
fn bad_input_names_the_file_and_the_problem() {
    let p = PathBuf::from("bad.npy");
    let good = |dict: &str, n: usize| npy_bytes(dict, &f32_bytes(&vec![0.5; n]));
    let c = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 1), }";
    let mut truncated = good(c, 4);
    truncated.truncate(truncated.len() - 3);
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (truncated, "truncated"),
        (good(c, 5), "unexpected bytes"),
        (
            good(
                "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 1, 1), }",
                4,
            ),
            "shape",
        ),
        (
            good(
                "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 9), }",
                36,
            ),
            "dim = 9",
        ),
        (
            good(
                "{'descr': '<f4', 'fortran_order': False, 'shape': (0, 2), }",
                0,
            ),
            "height = 0",
        ),
        (
            good(
                "{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2), }",
                4,
            ),
            "big-endian",
        ),
        (
            good(
                "{'descr': '<i4', 'fortran_order': False, 'shape': (2, 2), }",
                4,
            ),
            "dtype",
        ),
        (
            good(
                "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }",
                4,
            ),
            "Fortran",
        ),
        (npy_bytes(c, &f32_bytes(&[0.5, 1.5, 0.5, 0.5])), "1.5"),
        (npy_bytes(c, &f32_bytes(&[0.5, 0.5, f32::NAN, 0.5])), "NaN"),
        (npy_bytes(c, &f32_bytes(&[0.5, 0.5, 0.5, -0.25])), "-0.25"),
        (b"\x93NUMPY\x01\x00\xff".to_vec(), "not a .npy"),
        (b"hello".to_vec(), "unknown signature"),
        (Vec::new(), "empty"),
    ];
    for (bytes, expected) in cases {
        let problem = file_problem(read_mask_bytes(&bytes, &p), &p);
        assert!(
            problem.contains(expected),
            "expected {expected:?} in {problem:?}"
        );
    }
    // Truncated PNG and EXR, and a missing file.
    let mask = Mask::white(8, 8, 2, 3).unwrap();
    for format in [Format::Png8, Format::Png16, Format::Exr] {
        let path = PathBuf::from(format!("cut.{}", format.name()));
        let bytes = bluenoise::io::encode_mask(&mask, format, &path).unwrap();
        for cut in [bytes.len() / 2, 40, 9] {
            let problem = file_problem(read_mask_bytes(&bytes[..cut], &path), &path);
            assert!(!problem.is_empty());
        }
    }
    let missing = Path::new("/nonexistent/folder/mask.npy");
    assert!(file_problem(read_mask(missing), missing).contains("cannot be read"));
}

/// The shared reference masks, by the crate-relative path CI also uses
/// (`BLUENOISE_REFERENCE_MASKS` overrides it, for checkouts kept elsewhere).
/// The example masks the project ships, made by its own generator (assets/README.md).
fn asset_masks() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/masks")
}

/// Folders of masks to check: assets/masks always, and the reference masks of other
/// generators where this checkout has them (`BLUENOISE_REFERENCE_MASKS`, or
/// ../shared/reference-masks beside the project). A folder that was named explicitly but is
/// missing is an error, not a skip.
fn mask_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![asset_masks()];
    match std::env::var_os("BLUENOISE_REFERENCE_MASKS") {
        Some(d) => {
            let dir = PathBuf::from(d);
            assert!(
                dir.is_dir(),
                "BLUENOISE_REFERENCE_MASKS = {} is not a folder",
                dir.display()
            );
            dirs.push(dir);
        }
        None => {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/reference-masks");
            if dir.is_dir() {
                dirs.push(dir);
            } else {
                println!(
                    "note: {} is absent; checking the masks in assets/masks only",
                    dir.display()
                );
            }
        }
    }
    dirs
}

#[test]
fn reference_masks_from_other_generators_are_read_and_are_blue() {
    for dir in mask_dirs() {
        check_masks_are_blue(&dir);
    }
}

/// Every .npy and .png in `dir` (named generator_SIZE_dD.ext) reads with its named shape,
/// holds values in [0, 1) and is blue noise.
fn check_masks_are_blue(dir: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npy") || n.ends_with(".png"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{}: {names:?}", dir.display());
    let mut analyzer = SpectrumAnalyzer::new();
    for name in &names {
        // Names are generator_SIZE_dD.ext.
        let stem = name.rsplit_once('.').unwrap().0;
        let parts: Vec<&str> = stem.rsplit('_').collect();
        let d: usize = parts[0].trim_start_matches('d').parse().unwrap();
        let side: usize = parts[1].parse().unwrap();
        let mask = read_mask(&dir.join(name)).unwrap();
        assert_eq!(
            (mask.width(), mask.height(), mask.dim()),
            (side, side, d),
            "{name}"
        );
        assert!(
            mask.values().iter().all(|v| (0.0..1.0).contains(v)),
            "{name}"
        );
        if name.ends_with(".png") {
            // 16-bit codes read back as (code + 0.5) / 65536.
            let on_grid = mask.values().iter().all(|&v| {
                let c = f64::from(v) * 65536.0 - 0.5;
                (c - c.round()).abs() < 1e-6
            });
            assert!(on_grid, "{name}");
        }
        // Every one of these generators makes blue noise: white noise would give a
        // low-frequency power of 1 ± 0.1 (≥ 200 bins, sd ≈ √(2/200)); these are far below.
        let spectra = analyzer.analyze(&mask);
        for (k, dim) in spectra.dims.iter().enumerate() {
            let lf = dim.values.low_frequency_power;
            println!("{name} dim {k}: low-frequency power {lf:.4}");
            assert!(lf < 0.5, "{name} dim {k}: {lf}");
        }
    }
}

#[test]
fn two_channel_pngs_keep_their_alpha_as_the_second_value() {
    // The project's own 64² d = 2 PNG, and another generator's where the checkout has it.
    let mut files = vec![asset_masks().join("bluenoise-png16_64_d2.png")];
    files.extend(
        mask_dirs()
            .iter()
            .map(|d| d.join("mig-vac_64_d2.png"))
            .filter(|p| p.is_file()),
    );
    for file in files {
        check_two_distinct_channels(&file);
    }
}

fn check_two_distinct_channels(file: &Path) {
    let mask = read_mask(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    // Each channel holds each 16-bit rank of 4096 pixels at most once (two independent
    // void-and-cluster textures; the annealer's stratified start permuted), so every
    // channel's values are all distinct.
    for k in 0..2 {
        let mut c = mask.channel(k);
        c.sort_by(f32::total_cmp);
        c.dedup();
        assert_eq!(c.len(), 64 * 64, "channel {k}");
    }
    assert_ne!(mask.channel(0), mask.channel(1));
}
