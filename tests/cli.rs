//! Integration tests of the `bluenoise` binary's generate, analyze and bench subcommands,
//! run in a temporary folder.

mod common;

use std::path::Path;

use common::{bluenoise, stderr};

/// The JSON file `name` in `dir`.
fn read_json(dir: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

#[test]
fn generate_writes_a_float32_npy_and_a_sidecar_with_every_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "generate", "--size", "16", "--dim", "2", "--seed", "5", "--swaps", "20000", "--out",
            "m.npy",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mask = bluenoise::io::read_mask(&dir.path().join("m.npy")).unwrap();
    assert_eq!((mask.width(), mask.height(), mask.dim()), (16, 16, 2));
    let json = read_json(dir.path(), "m.json");
    assert_eq!(json["seed"], 5);
    assert_eq!(json["method"], "anneal");
    // Two threads (the default) end at the end of a parallel phase: a quarter of the pixels
    // in local attempts plus 7/3 of that in value moves, so fewer than 16 × 16 extra attempts.
    let swaps = json["swaps"].as_u64().unwrap();
    assert!((20000..20000 + 256).contains(&swaps), "{swaps}");
    assert_eq!(json["extra"]["threads"], 2);
    assert_eq!(json["params"]["sigma_image"], 2.1);
    assert!(json["energy"].as_f64().unwrap() > 0.0);
    assert_eq!(json["low_frequency_power"].as_array().unwrap().len(), 2);
    // The same command gives the same file, bit for bit.
    let again = bluenoise(
        dir.path(),
        &[
            "generate", "--size", "16", "--dim", "2", "--seed", "5", "--swaps", "20000", "--out",
            "n.npy",
        ],
    );
    assert!(again.status.success());
    assert_eq!(
        std::fs::read(dir.path().join("m.npy")).unwrap(),
        std::fs::read(dir.path().join("n.npy")).unwrap()
    );
    // Quiet when not on a terminal: no progress bar on stderr.
    assert!(!stderr(&o).contains('%'), "{}", stderr(&o));
    // The sequential annealer makes exactly the attempts asked for.
    let one = bluenoise(
        dir.path(),
        &[
            "generate",
            "--size",
            "16",
            "--dim",
            "2",
            "--seed",
            "5",
            "--swaps",
            "20000",
            "--threads",
            "1",
            "--out",
            "s.npy",
        ],
    );
    assert!(one.status.success(), "{}", stderr(&one));
    let json = read_json(dir.path(), "s.json");
    assert_eq!(json["swaps"], 20000);
}

#[test]
fn analyze_reports_energy_and_low_frequency_power_as_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    for (name, method) in [("blue.npy", "void-and-cluster"), ("white.npy", "white")] {
        let o = bluenoise(
            dir.path(),
            &[
                "generate", "--size", "32", "--dim", "1", "--method", method, "--out", name,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = bluenoise(dir.path(), &["analyze", "blue.npy"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("32x32, d = 1") && text.contains("energy") && text.contains("dim 0"),
        "{text}"
    );
    let lf = |name: &str| -> f64 {
        let o = bluenoise(dir.path(), &["analyze", name, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["dim"], 1);
        v["low_frequency_power"][0].as_f64().unwrap()
    };
    // White noise's low-frequency power is ~1 (a mean of ~50 exponential bins: sd ~ 0.15);
    // void-and-cluster's is a small fraction of it.
    let (blue, white) = (lf("blue.npy"), lf("white.npy"));
    assert!(
        white > 0.5 && blue < 0.2 * white,
        "blue {blue}, white {white}"
    );
    // The JSON carries the radial profiles: 16 rings at 32×32, frequencies rising to ½; the
    // blue mask's lowest rings far below white noise's, its highest above them.
    let radial = |name: &str| -> (Vec<f64>, Vec<f64>) {
        let o = bluenoise(dir.path(), &["analyze", name, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let list = |x: &serde_json::Value| -> Vec<f64> {
            x.as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_f64().unwrap())
                .collect()
        };
        (list(&v["radial_frequency"]), list(&v["radial_power"][0]))
    };
    let (f, pb) = radial("blue.npy");
    let (_, pw) = radial("white.npy");
    assert_eq!((f.len(), pb.len(), pw.len()), (16, 16, 16));
    assert!(f.windows(2).all(|w| w[0] < w[1]) && f[15] <= 0.5, "{f:?}");
    let low = |p: &[f64]| p[..4].iter().sum::<f64>();
    assert!(low(&pb) < 0.2 * low(&pw), "{pb:?} vs {pw:?}");
}

#[test]
fn invalid_input_exits_non_zero_with_one_line_naming_the_value() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["generate", "--sigma-i", "0", "--size", "8"], "sigma_i"),
        (&["generate", "--sigma-s", "NaN", "--size", "8"], "sigma_s"),
        (&["generate", "--sigma-i", "-1", "--size", "8"], "sigma_i"),
        (&["generate", "--dim", "0", "--size", "8"], "dim = 0"),
        (&["generate", "--size", "0"], "width = 0"),
        (&["generate", "--size", "5000"], "width = 5000"),
        (&["generate", "--size", "8", "--seconds", "-2"], "seconds"),
        (
            &["generate", "--size", "8", "--threads", "0"],
            "threads = 0",
        ),
        (
            &[
                "generate",
                "--size",
                "8",
                "--dim",
                "2",
                "--method",
                "void-and-cluster",
            ],
            "dim = 2",
        ),
        (
            &["generate", "--size", "8", "--out", "mask.txt"],
            "mask.txt",
        ),
        (&["analyze", "missing.npy"], "missing.npy"),
    ];
    std::fs::write(dir.path().join("junk.npy"), b"not a mask").unwrap();
    for (args, needle) in cases
        .iter()
        .copied()
        .chain([(&["analyze", "junk.npy"][..], "junk.npy")])
    {
        let o = bluenoise(dir.path(), args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn existing_files_are_kept_unless_overwrite_is_given() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "generate", "--size", "8", "--method", "white", "--out", "w.npy",
    ];
    assert!(bluenoise(dir.path(), &args).status.success());
    let o = bluenoise(dir.path(), &args);
    assert!(!o.status.success());
    let mut with = args.to_vec();
    with.push("--overwrite");
    assert!(bluenoise(dir.path(), &with).status.success());
}

#[test]
fn bench_converge_stores_its_reference_once_and_reuses_it() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "bench",
        "--only",
        "converge",
        "--cases",
        "16x1",
        "--init",
        "ordered",
        "--greedy",
        "--long-factor",
        "2",
        "--swaps-per-pixel",
        "4,8",
        "--threads",
        "1",
        "--repeats",
        "1",
        "--references",
        "refs.json",
    ];
    let first = bluenoise(dir.path(), &args);
    assert!(first.status.success(), "{}", stderr(&first));
    let stored = std::fs::read_to_string(dir.path().join("refs.json")).unwrap();
    let refs: serde_json::Value = serde_json::from_str(&stored).unwrap();
    let entries = refs.as_object().unwrap();
    assert_eq!(entries.len(), 1, "one reference per case: {stored}");
    let (key, r) = entries.iter().next().unwrap();
    assert!(
        key.starts_with("16x16 d=1") && key.contains("Ordered"),
        "{key}"
    );
    // A change of the annealer's swaps (its revision) makes stored references stale.
    let revision = format!("revision={}", bluenoise::mask::ANNEALER_REVISION);
    assert!(key.ends_with(&revision), "{key}");
    assert!(r["e_best"].as_f64().unwrap() < r["e_random"].as_f64().unwrap());
    // A row per judged length, each naming it.
    let out = String::from_utf8_lossy(&first.stdout).into_owned();
    let rows: Vec<&str> = out.lines().filter(|l| l.starts_with("| 16×16")).collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(
        rows[0].contains("| 4 |") && rows[1].contains("| 8 |"),
        "{out}"
    );
    // The second run reads the file: same reference columns, file unchanged.
    let second = bluenoise(dir.path(), &args);
    assert!(second.status.success(), "{}", stderr(&second));
    let again = String::from_utf8_lossy(&second.stdout).into_owned();
    let cols = |l: &str| {
        l.split('|')
            .skip(5)
            .take(4)
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let rows2: Vec<&str> = again.lines().filter(|l| l.starts_with("| 16×16")).collect();
    assert_eq!(cols(rows[0]), cols(rows2[0]));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("refs.json")).unwrap(),
        stored
    );
    // The mean-LF column: one run each, so it is that run's LF over LF_best (both printed to
    // 4 decimals, so compared within their rounding).
    for row in &rows {
        let cell = |i: usize| row.split('|').nth(i).unwrap().trim().to_string();
        let (lf_best, lf): (f64, f64) = (cell(8).parse().unwrap(), cell(12).parse().unwrap());
        let mean: f64 = cell(13).parse().unwrap();
        let bound = (lf + 5e-5) / (lf_best - 5e-5).max(1e-12) + 0.005;
        assert!(mean > 0.0 && mean <= bound, "{row}");
    }
    // Value moves are part of the key: without them the same case is a new reference.
    let mut off = args.to_vec();
    off.extend(["--value-fraction", "0"]);
    let third = bluenoise(dir.path(), &off);
    assert!(third.status.success(), "{}", stderr(&third));
    let refs = read_json(dir.path(), "refs.json");
    assert_eq!(refs.as_object().unwrap().len(), 2, "{refs}");
}

#[test]
fn bench_throughput_prints_one_row_per_case_with_positive_finite_rates_and_ratios() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "bench",
        "--only",
        "throughput",
        "--sizes",
        "16",
        "--dims",
        "1,2",
        "--threads",
        "1,2",
        "--repeats",
        "1",
    ];
    let o = bluenoise(dir.path(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let header = out
        .lines()
        .find(|l| l.starts_with("| mask"))
        .unwrap_or_else(|| panic!("{out}"));
    let columns = header.matches('|').count();
    let rows: Vec<&str> = out.lines().filter(|l| l.starts_with("| 16×16")).collect();
    assert_eq!(rows.len(), 2, "{out}");
    for (row, dim) in rows.iter().zip(["1", "2"]) {
        assert_eq!(row.matches('|').count(), columns, "{row}");
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[2], dim, "{row}");
        // Every figure after the mask and d is a positive number (a rate with its unit, or
        // a ratio): no NaN, inf or zero from a timing.
        for cell in &cells[3..cells.len() - 1] {
            let number: f64 = cell
                .trim_end_matches(['×', 'M', 'k', ' '])
                .parse()
                .unwrap_or_else(|_| panic!("{cell:?} in {row}"));
            assert!(number.is_finite() && number > 0.0, "{cell:?} in {row}");
        }
    }
}

#[test]
fn generate_swaps_per_pixel_sets_the_schedule_length_and_rejects_bad_values() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["generate", "--size", "16", "--dim", "2", "--out", out];
        args.extend_from_slice(extra);
        bluenoise(dir.path(), &args)
    };
    let o = run(&["--swaps-per-pixel", "8", "--threads", "1"], "l.npy");
    assert!(o.status.success(), "{}", stderr(&o));
    let json = read_json(dir.path(), "l.json");
    assert_eq!(
        json["extra"]["schedule"]["Geometric"]["swaps_per_pixel"],
        8.0
    );
    assert_eq!(json["extra"]["budget"], "schedule");
    // The sequential annealer runs the 8 × 256 attempts of the schedule to its end.
    assert_eq!(json["swaps"], 8 * 256, "{json}");
    // Greedy swaps take the length too.
    let o = run(&["--swaps-per-pixel", "4", "--greedy"], "g.npy");
    assert!(o.status.success(), "{}", stderr(&o));
    let json = read_json(dir.path(), "g.json");
    assert_eq!(json["extra"]["schedule"]["Greedy"]["swaps_per_pixel"], 4.0);
    // A bad length is refused with a message that names it, and nothing is written.
    for bad in ["0", "-4", "nan", "inf"] {
        let o = run(&["--swaps-per-pixel", bad], "bad.npy");
        assert!(!o.status.success(), "{bad} accepted");
        assert!(
            stderr(&o).contains("swaps_per_pixel"),
            "{bad}: {}",
            stderr(&o)
        );
        assert!(!dir.path().join("bad.npy").exists(), "{bad}");
    }
    // A length and a budget cannot both be given.
    let o = run(&["--swaps-per-pixel", "8", "--swaps", "1000"], "c.npy");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--swaps"), "{}", stderr(&o));
}

/// The float32 values of a .npy written by `samples` and its shape.
fn read_samples(path: &Path) -> (Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let dict = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(dict.contains("'descr': '<f4'"), "{dict}");
    let shape: Vec<usize> = dict
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let values = bytes[10 + len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (shape, values)
}

#[test]
fn samples_writes_every_sampler_in_the_stated_shape_with_values_in_the_unit_cube() {
    let dir = tempfile::tempdir().unwrap();
    for (sampler, size, dims, spp) in [
        ("optimised", "16", "2", "4"),
        ("progressive", "16", "2", "4"),
        ("paper", "16", "3", "2"),
        ("white", "8", "1", "3"),
        ("heitz2019", "128", "4", "2"),
        ("zsobol", "16", "3", "4"),
        ("openqmc-latticebn", "16", "5", "3"),
        ("none", "8", "2", "2"),
        ("lattice", "16", "2", "4"),
        ("lattice-paper", "16", "3", "5"),
    ] {
        let out = format!("{sampler}.npy");
        let o = bluenoise(
            dir.path(),
            &[
                "samples",
                "--sampler",
                sampler,
                "--size",
                size,
                "--dims",
                dims,
                "--spp",
                spp,
                "--seed",
                "3",
                "--out",
                &out,
                "--quiet",
            ],
        );
        assert!(o.status.success(), "{sampler}: {}", stderr(&o));
        let (shape, values) = read_samples(&dir.path().join(&out));
        let want: Vec<usize> = [size, size, spp, dims]
            .iter()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(shape, want, "{sampler}");
        assert_eq!(values.len(), want.iter().product::<usize>());
        assert!(values.iter().all(|v| (0.0..1.0).contains(v)), "{sampler}");
        let json = read_json(dir.path(), &format!("{sampler}.json"));
        assert_eq!(json["sampler"], sampler);
        assert_eq!(json["spp"].as_u64(), Some(spp.parse().unwrap()));
    }
    // The optimised keys give each pixel a stratified set: at 4 spp, one sample per quarter
    // of the first dimension in every pixel; the progressive ones too, and their first two
    // samples one per half.
    for name in ["optimised", "progressive"] {
        let (_, values) = read_samples(&dir.path().join(format!("{name}.npy")));
        for pixel in values.chunks(4 * 2) {
            let mut q: Vec<usize> = pixel.chunks(2).map(|s| (s[0] * 4.0) as usize).collect();
            q.sort_unstable();
            assert_eq!(q, [0, 1, 2, 3], "{name}");
            let mut h: Vec<usize> = pixel[..4]
                .chunks(2)
                .map(|s| (s[0] * 2.0) as usize)
                .collect();
            h.sort_unstable();
            assert_eq!(h, [0, 1], "{name}");
        }
    }
    // The lattice kinds shift a rank-1 lattice: every 1-D projection of a pixel's N samples
    // holds one sample in each interval of width 1/N (the lattice's strata, moved by the
    // pixel's shift).
    for (name, n, dims) in [("lattice", 4usize, 2usize), ("lattice-paper", 5, 3)] {
        let (_, values) = read_samples(&dir.path().join(format!("{name}.npy")));
        for pixel in values.chunks(n * dims) {
            for d in 0..dims {
                let mut s: Vec<f32> = pixel.chunks(dims).map(|x| x[d]).collect();
                s.sort_by(f32::total_cmp);
                let gaps: Vec<f32> = s.windows(2).map(|w| w[1] - w[0]).collect();
                let wrap = s[0] + 1.0 - s[n - 1];
                for g in gaps.iter().chain([&wrap]) {
                    assert!((g - 1.0 / n as f32).abs() < 1e-5, "{name} dim {d}: {s:?}");
                }
            }
        }
    }
    let spec = read_json(dir.path(), "lattice.json");
    assert_eq!(spec["error_mask"]["pattern"], "lattice");
    assert_eq!(spec["error_mask"]["spp"], 4);
    let spec = read_json(dir.path(), "progressive.json");
    assert_eq!(spec["key_spec"]["progressive"], true);
    assert_eq!(
        read_json(dir.path(), "optimised.json")["key_spec"]["progressive"],
        false
    );
}

#[test]
fn samples_refuses_bad_values_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--sampler", "heitz2019", "--spp", "3"], "spp = 3"),
        (&["--sampler", "heitz2019", "--spp", "512"], "spp = 512"),
        (
            &["--sampler", "heitz2019", "--spp", "4", "--size", "64"],
            "--size 64",
        ),
        (
            &["--sampler", "heitz2019", "--spp", "4", "--dims", "9"],
            "dims = 9",
        ),
        (&["--sampler", "optimised", "--spp", "0"], "--spp 0"),
        (
            &["--sampler", "optimised", "--spp", "4", "--size", "0"],
            "width = 0",
        ),
        (
            &["--sampler", "optimised", "--spp", "4", "--dims", "0"],
            "dims = 0",
        ),
        (&["--sampler", "sobol", "--spp", "4"], "--sampler sobol"),
        (
            &["--sampler", "white", "--spp", "4", "--out", "x.png"],
            "x.png",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["samples"];
        args.extend_from_slice(extra);
        for (flag, value) in [("--size", "128"), ("--out", "s.npy")] {
            if !args.contains(&flag) {
                args.extend([flag, value]);
            }
        }
        let o = bluenoise(dir.path(), &args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!dir.path().join("s.npy").exists());
    }
}

/// `generate --energy error` writes a mask of the stratified start's values (the histogram
/// kept) with a sidecar that records the spec, `--from` that sidecar makes it bit for bit, and
/// flags that do not belong are refused by name.
#[test]
fn generate_energy_error_writes_a_reproducible_mask_and_refuses_what_does_not_belong() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| bluenoise(dir.path(), args);
    let o = run(&[
        "generate",
        "--energy",
        "error",
        "--pattern",
        "lattice",
        "--spp",
        "8",
        "--size",
        "24",
        "--integrands",
        "16",
        "--swaps-per-pixel",
        "32",
        "--seed",
        "4",
        "--out",
        "e.npy",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = read_json(dir.path(), "e.json");
    assert_eq!(json["method"], "error-anneal");
    assert_eq!(json["extra"]["error_mask"]["spp"], 8);
    assert_eq!(json["extra"]["error_mask"]["integrands"], 16);
    let ratio = json["extra"]["error_energy_ratio"].as_f64().unwrap();
    assert!(ratio > 0.0 && ratio < 0.8, "E/E_random {ratio}");
    let o = run(&[
        "generate",
        "--from",
        "e.json",
        "--out",
        "again.npy",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("e.npy")).unwrap(),
        std::fs::read(dir.path().join("again.npy")).unwrap()
    );
    for (args, want) in [
        (
            &["--pattern", "lattice"][..],
            "--pattern is an option of --energy error",
        ),
        (
            &["--edge-width", "0"][..],
            "--edge-width is an option of --energy error",
        ),
        (
            &["--energy", "error", "--frames", "4", "--progressive"][..],
            "--progressive is not an option of --energy error --frames",
        ),
        (
            &["--energy", "error", "--pattern", "hex"][..],
            "--pattern hex",
        ),
        (
            &["--energy", "error", "--spp", "9000", "--dim", "3"][..],
            "lattice size = 9000",
        ),
        (
            &["--energy", "error", "--swaps", "100"][..],
            "--swaps-per-pixel",
        ),
        (
            &["--energy", "error", "--method", "white"][..],
            "--method is not an option of --energy error",
        ),
        (
            &["--energy", "error", "--frames", "4", "--init", "white"][..],
            "--init is not an option of --energy error",
        ),
    ] {
        let mut full = vec!["generate", "--size", "8", "--out", "bad.npy"];
        full.extend_from_slice(args);
        let o = run(&full);
        assert!(!o.status.success(), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
    let o = run(&[
        "generate", "--from", "e.json", "--spp", "4", "--out", "x.npy",
    ]);
    assert!(!o.status.success());
}

#[test]
fn generate_from_a_sidecar_makes_the_same_mask_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [&[&str]; 3] = [
        &[
            "--size",
            "24",
            "--dim",
            "2",
            "--seed",
            "3",
            "--swaps-per-pixel",
            "8",
        ],
        &[
            "--size",
            "16",
            "--dim",
            "3",
            "--seed",
            "4",
            "--swaps",
            "5000",
            "--threads",
            "1",
            "--init",
            "white",
        ],
        &[
            "--size",
            "16",
            "--dim",
            "1",
            "--method",
            "void-and-cluster",
            "--seed",
            "2",
        ],
    ];
    for (i, flags) in runs.iter().enumerate() {
        let first = format!("first{i}.npy");
        let mut args = vec!["generate", "--quiet", "--out", &first];
        args.extend_from_slice(flags);
        let o = bluenoise(dir.path(), &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let again = format!("again{i}.npy");
        let sidecar = format!("first{i}.json");
        let o = bluenoise(
            dir.path(),
            &["generate", "--quiet", "--from", &sidecar, "--out", &again],
        );
        assert!(o.status.success(), "{flags:?}: {}", stderr(&o));
        assert_eq!(
            std::fs::read(dir.path().join(&first)).unwrap(),
            std::fs::read(dir.path().join(&again)).unwrap(),
            "{flags:?}"
        );
    }
    // The mask file names its sidecar too.
    let o = bluenoise(
        dir.path(),
        &[
            "generate",
            "--quiet",
            "--from",
            "first0.npy",
            "--out",
            "third.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Flags that describe the run are refused beside --from, by name.
    let o = bluenoise(
        dir.path(),
        &[
            "generate",
            "--from",
            "first0.json",
            "--seed",
            "9",
            "--out",
            "x.npy",
        ],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--seed"), "{}", stderr(&o));
    // A time budget cannot be made again: refused with the reason, nothing written.
    let o = bluenoise(
        dir.path(),
        &[
            "generate",
            "--quiet",
            "--size",
            "16",
            "--seconds",
            "0.05",
            "--out",
            "timed.npy",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bluenoise(
        dir.path(),
        &["generate", "--from", "timed.json", "--out", "timed2.npy"],
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("timed.json") && e.contains("time budget"), "{e}");
    assert!(!dir.path().join("timed2.npy").exists());
    // Another annealer revision's sidecar: refused by name, nothing written; one that records
    // none (written before sidecars did) is made again with a note that says so.
    let text = std::fs::read_to_string(dir.path().join("first0.json")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let revision = bluenoise::mask::ANNEALER_REVISION;
    json["extra"]["annealer_revision"] = serde_json::json!(revision + 1);
    std::fs::write(dir.path().join("other-revision.json"), json.to_string()).unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "generate",
            "--from",
            "other-revision.json",
            "--out",
            "other.npy",
        ],
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("annealer_revision") && e.contains(&format!("revision {revision}")),
        "{e}"
    );
    assert!(!dir.path().join("other.npy").exists());
    json["extra"]
        .as_object_mut()
        .unwrap()
        .remove("annealer_revision");
    std::fs::write(dir.path().join("no-revision.json"), json.to_string()).unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "generate",
            "--quiet",
            "--from",
            "no-revision.json",
            "--out",
            "unversioned.npy",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no annealer revision"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(dir.path().join("first0.npy")).unwrap(),
        std::fs::read(dir.path().join("unversioned.npy")).unwrap()
    );
}

#[test]
fn the_shipped_example_masks_are_made_again_from_their_sidecars() {
    let dir = tempfile::tempdir().unwrap();
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/masks");
    // Every shipped .npy (the PNGs are the same runs, quantised); each sidecar records the
    // annealer revision that made it, this build's, so no caution comes with it.
    for name in [
        "bluenoise_64_d1",
        "bluenoise_64_d2",
        "bluenoise_64_d4",
        "bluenoise_128_d1",
        "bluenoise_128_d2",
        "bluenoise_128_d4",
    ] {
        let sidecar = assets.join(format!("{name}.json"));
        let out = format!("{name}.npy");
        let o = bluenoise(
            dir.path(),
            &[
                "generate",
                "--quiet",
                "--from",
                sidecar.to_str().unwrap(),
                "--out",
                &out,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!stderr(&o).contains("revision"), "{}", stderr(&o));
        let shipped = bluenoise::io::read_mask(&assets.join(&out)).unwrap();
        let made = bluenoise::io::read_mask(&dir.path().join(&out)).unwrap();
        assert_eq!(shipped.values(), made.values(), "{name}");
    }
}

/// `report --masks progressive` makes one key table, for the largest spp asked for, and
/// renders every spp with it; per-spp samplers get a table per spp.
#[test]
fn report_renders_every_spp_with_one_progressive_table_for_the_largest() {
    let dir = tempfile::tempdir().unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "report",
            "--scene",
            "soft-shadows",
            "--masks",
            "progressive,optimised",
            "--spp",
            "1,4",
            "--width",
            "16",
            "--height",
            "16",
            "--mask-size",
            "16",
            "--reference-spp",
            "16",
            "--key-attempts",
            "4",
            "--cache",
            "cache",
            "--out",
            "out",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut tables: Vec<String> = std::fs::read_dir(dir.path().join("cache/keys"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    tables.sort();
    // Optimised: one table at 1 and one at 4 spp; progressive: one more at 4 spp only.
    let at = |spp: &str| tables.iter().filter(|t| t.contains(spp)).count();
    assert_eq!(
        (tables.len(), at("-spp1-"), at("-spp4-")),
        (3, 1, 2),
        "{tables:?}"
    );
    let csv = std::fs::read_to_string(dir.path().join("out/results.csv")).unwrap();
    for spp in ["1", "4"] {
        assert!(
            csv.lines()
                .any(|l| l.contains("progressive") && l.split(',').any(|f| f == spp)),
            "no progressive row at {spp} spp:\n{csv}"
        );
    }
}

/// `report --repeats 3` renders every sampler three times (its own seeds: a key table per
/// seed) and gives every ratio a standard error; the CSV says how many renders each row holds.
#[test]
fn report_repeats_renders_and_gives_ratios_a_standard_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "report",
            "--scene",
            "soft-shadows",
            "--masks",
            "optimised,heitz2019,white",
            "--spp",
            "2",
            "--width",
            "16",
            "--height",
            "16",
            "--mask-size",
            "16",
            "--reference-spp",
            "16",
            "--key-attempts",
            "4",
            "--repeats",
            "3",
            "--cache",
            "cache",
            "--out",
            "out",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let tables = std::fs::read_dir(dir.path().join("cache/keys"))
        .unwrap()
        .count();
    assert_eq!(tables, 3, "one optimised table per repeat");
    let csv = std::fs::read_to_string(dir.path().join("out/results.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",repeats"), "{csv}");
    assert_eq!(
        csv.lines().skip(1).filter(|l| l.ends_with(",3")).count(),
        3,
        "{csv}"
    );
    let summary = std::fs::read_to_string(dir.path().join("out/summary.md")).unwrap();
    assert!(summary.contains(" ± "), "{summary}");
    assert!(summary.contains("Over 3 renders"), "{summary}");
    let bad = bluenoise(dir.path(), &["report", "--repeats", "0", "--out", "x"]);
    assert!(!bad.status.success());
    assert!(stderr(&bad).contains("--repeats 0"), "{}", stderr(&bad));
}

/// `report --masks oracle` measures keys arranged with the scene's own errors (below white's
/// low-pass error on a small soft-shadow image); no other command can use the oracle.
#[test]
fn report_measures_the_oracle_and_other_commands_refuse_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = bluenoise(
        dir.path(),
        &[
            "report",
            "--scene",
            "soft-shadows",
            "--masks",
            "oracle,white",
            "--spp",
            "2",
            "--width",
            "24",
            "--height",
            "24",
            "--mask-size",
            "24",
            "--reference-spp",
            "256",
            "--cache",
            "cache",
            "--out",
            "out",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.path().join("out/results.csv")).unwrap();
    let lowpass = |mask: &str| -> f64 {
        let line = csv
            .lines()
            .find(|l| l.split(',').nth(1) == Some(mask))
            .unwrap_or_else(|| panic!("no {mask} row:\n{csv}"));
        line.split(',').nth(5).unwrap().parse().unwrap()
    };
    assert!(lowpass("oracle") < 0.5 * lowpass("white"), "{csv}");
    let refused = bluenoise(
        dir.path(),
        &[
            "samples",
            "--sampler",
            "oracle",
            "--size",
            "8",
            "--spp",
            "1",
            "--out",
            "s.npy",
        ],
    );
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("oracle"), "{}", stderr(&refused));
}

#[test]
fn generate_refuses_a_name_in_use_before_it_anneals() {
    // Each run asks for hours of annealing (a 2048² mask at 10⁴ attempts per pixel, a 128² × 64
    // volume likewise); a name in use must stop it at once, not after the work. The deadline
    // only tells a refusal from a run that went on to anneal: it is 3 orders of magnitude
    // above the refusal's time and below the work's.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, extra) in [
        ("m.npy", &["--size", "2048"][..]),
        ("v.npy", &["--size", "128", "--frames", "64"][..]),
    ] {
        std::fs::write(d.join(name), b"kept").unwrap();
        let mut args = vec!["generate", "--dim", "2", "--swaps-per-pixel", "10000"];
        args.extend(extra);
        args.extend(["--quiet", "--out", name]);
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_bluenoise"))
            .args(&args)
            .current_dir(d)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break Some(status);
            }
            if std::time::Instant::now() > deadline {
                child.kill().unwrap();
                break None;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(status.is_some(), "{name}: generate went on to anneal");
        assert!(
            !out.status.success() && err.contains("already exists"),
            "{name}: {err}"
        );
        assert_eq!(std::fs::read(d.join(name)).unwrap(), b"kept");
    }
}
