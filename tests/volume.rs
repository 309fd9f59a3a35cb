//! Integration tests of volumes through the binary: `generate --frames`, `--from`, PNG slice
//! sets, `analyze` on a volume, and bad input refused by name with nothing written.

mod common;

use std::path::Path;

use common::{bluenoise, stderr};

use bluenoise::io::{read_volume, read_volume_npy};

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const SMALL: [&str; 8] = [
    "--size",
    "12",
    "--dim",
    "2",
    "--frames",
    "5",
    "--swaps-per-pixel",
    "8",
];

#[test]
fn a_volume_is_written_as_npy_and_made_again_from_its_sidecar_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, extra) in [
        ("p.npy", vec!["--sigma-t", "1.2"]),
        (
            "f.npy",
            vec!["--temporal", "ema:0.2", "--combine", "product"],
        ),
        (
            "e.npy",
            vec![
                "--energy",
                "error",
                "--temporal",
                "box:3",
                "--integrands",
                "8",
            ],
        ),
    ] {
        let mut args = vec!["generate"];
        args.extend(SMALL);
        args.extend(&extra);
        args.extend(["--out", name]);
        let o = bluenoise(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v = read_volume_npy(&d.join(name)).unwrap();
        assert_eq!((v.width(), v.height(), v.frames(), v.dim()), (12, 12, 5, 2));
        let json_name = name.replace(".npy", ".json");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(&json_name)).unwrap()).unwrap();
        assert_eq!(json["frames"], 5);
        assert_eq!(json["format"], "npy");
        if name == "e.npy" {
            // The error annealer's spec, and every pixel walking its lattice: each frame is
            // frame 0 shifted by frac(t · z / 5) per dimension (z coprime with 5).
            assert_eq!(json["error_volume"]["temporal"]["kind"], "box");
            assert_eq!(json["error_volume"]["integrands"], 8);
            assert!(json["spec"].is_null());
            for t in 1..5 {
                let steps: Vec<i64> = v
                    .slice_values(t)
                    .iter()
                    .zip(v.slice_values(0))
                    .map(|(&a, &b)| {
                        ((a as f64 - b as f64).rem_euclid(1.0) * 5.0).round() as i64 % 5
                    })
                    .collect();
                for k in 0..2 {
                    let first = steps[k];
                    assert!(first % 5 != 0, "frame {t} repeats frame 0 in dimension {k}");
                    assert!(
                        steps.iter().skip(k).step_by(2).all(|&s| s == first),
                        "frame {t}, dimension {k}: {steps:?}"
                    );
                }
            }
        }
        let again = format!("again_{name}");
        let o = bluenoise(d, &["generate", "--from", &json_name, "--out", &again]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(d.join(name)).unwrap(),
            std::fs::read(d.join(&again)).unwrap(),
            "{name}"
        );
    }
    // --from refuses run flags beside it.
    let o = bluenoise(d, &["generate", "--from", "p.json", "--frames", "3"]);
    assert!(!o.status.success());
    // The sidecar records the annealers' revisions, this build's; another's is refused by name
    // with nothing written, and none recorded (an older sidecar) is made again with a note.
    let text = std::fs::read_to_string(d.join("p.json")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let revisions = &json["annealer_revisions"];
    assert_eq!(
        revisions["volume"],
        bluenoise::mask::VOLUME_ANNEALER_REVISION
    );
    assert_eq!(revisions["mask"], bluenoise::mask::ANNEALER_REVISION);
    json["annealer_revisions"]["volume"] =
        serde_json::json!(bluenoise::mask::VOLUME_ANNEALER_REVISION - 1);
    std::fs::write(d.join("old.json"), json.to_string()).unwrap();
    let o = bluenoise(d, &["generate", "--from", "old.json", "--out", "old.npy"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("annealer_revisions"), "{}", stderr(&o));
    assert!(!d.join("old.npy").exists());
    json.as_object_mut().unwrap().remove("annealer_revisions");
    std::fs::write(d.join("no-revision.json"), json.to_string()).unwrap();
    let o = bluenoise(
        d,
        &[
            "generate",
            "--from",
            "no-revision.json",
            "--out",
            "unversioned.npy",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no annealer revisions"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(d.join("p.npy")).unwrap(),
        std::fs::read(d.join("unversioned.npy")).unwrap()
    );
}

#[test]
fn png_slices_round_trip_and_analyze_reads_npy_and_slice_sets() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec!["generate"];
    args.extend(SMALL);
    args.extend(["--out", "v.npy"]);
    assert!(bluenoise(d, &args).status.success());
    let exact = read_volume_npy(&d.join("v.npy")).unwrap();
    for (bits, steps) in [("16", 65536.0f32), ("8", 256.0)] {
        let name = format!("s{bits}.png");
        let mut args = vec!["generate"];
        args.extend(SMALL);
        args.extend(["--bits", bits, "--out", &name]);
        let o = bluenoise(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        for t in 0..5 {
            assert!(d.join(format!("s{bits}_{t}.png")).exists());
        }
        // Read back through any slice: every value within half a code of the exact one.
        let v = read_volume(&d.join(format!("s{bits}_3.png")), None).unwrap();
        assert_eq!((v.frames(), v.dim()), (5, 2));
        for (a, b) in v.values().iter().zip(exact.values()) {
            assert!((a - b).abs() <= 0.5 / steps + 1e-7, "{a} {b}");
        }
    }
    for file in ["v.npy", "s16_0.png"] {
        let o = bluenoise(
            d,
            &["analyze", file, "--volume", "--json", "--permutations", "1"],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(a["frames"], 5);
        assert_eq!(a["slices"].as_array().unwrap().len(), 5);
        let ratio = a["mean_energy_ratio"].as_f64().unwrap();
        assert!(ratio > 0.9 && ratio < 1.0, "{ratio}");
        let lf = a["temporal"][0]["low_frequency_power"].as_f64().unwrap();
        assert!(lf.is_finite() && lf >= 0.0, "{lf}");
    }
    // A .npy volume is found without --volume.
    let o = bluenoise(d, &["analyze", "v.npy", "--permutations", "0"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("12x12x5"));
}

#[test]
fn bad_volume_input_is_refused_by_name_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (flags, name) in [
        (vec!["--frames", "0"], "frames"),
        (vec!["--frames", "257"], "frames"),
        (vec!["--frames", "4", "--sigma-t", "0"], "sigma_t"),
        (vec!["--frames", "4", "--sigma-t", "-1"], "sigma_t"),
        (vec!["--frames", "4", "--sigma-t", "nan"], "sigma_t"),
        (vec!["--frames", "4", "--temporal", "ema:0"], "alpha"),
        (vec!["--frames", "4", "--temporal", "ema:1.5"], "alpha"),
        (vec!["--frames", "4", "--temporal", "ema:nan"], "alpha"),
        (vec!["--frames", "4", "--spatial", "ema:0.1"], "filter"),
        (
            vec!["--frames", "4", "--combine", "separate:2"],
            "spatial_weight",
        ),
        (vec!["--sigma-t", "1"], "--frames"),
        (
            vec!["--frames", "4", "--energy", "error", "--spp", "17"],
            "spp",
        ),
        (
            vec!["--frames", "4", "--energy", "error", "--temporal", "ema:2"],
            "alpha",
        ),
        (
            vec!["--frames", "4", "--energy", "error", "--pattern", "sobol"],
            "--pattern",
        ),
        (
            vec!["--frames", "4", "--energy", "error", "--sigma-t", "2"],
            "--sigma-t",
        ),
        (vec!["--frames", "4", "--out", "v.exr"], "EXR"),
    ] {
        let mut args = vec!["generate", "--size", "8"];
        args.extend(&flags);
        if !flags.contains(&"--out") {
            args.extend(["--out", "v.npy"]);
        }
        let o = bluenoise(d, &args);
        assert!(!o.status.success(), "{flags:?}");
        let e = stderr(&o);
        assert!(e.contains(name), "{flags:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(files(d).is_empty(), "{flags:?}: {:?}", files(d));
    }
    // A slice set with a slice missing, or one of another size, is refused naming it.
    let mut args = vec!["generate"];
    args.extend(SMALL);
    args.extend(["--out", "s.png"]);
    assert!(bluenoise(d, &args).status.success());
    std::fs::rename(d.join("s_2.png"), d.join("kept.png")).unwrap();
    let o = bluenoise(d, &["analyze", "s_0.png", "--volume"]);
    assert!(
        !o.status.success() && stderr(&o).contains("s_2.png"),
        "{}",
        stderr(&o)
    );
    let o = bluenoise(d, &["analyze", "s_0.png", "--frames", "6"]);
    assert!(
        !o.status.success() && stderr(&o).contains("missing"),
        "{}",
        stderr(&o)
    );
    let o = bluenoise(d, &["generate", "--size", "9", "--out", "s_2.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bluenoise(d, &["analyze", "s_0.png", "--volume"]);
    assert!(
        !o.status.success() && stderr(&o).contains("slice = 2"),
        "{}",
        stderr(&o)
    );
    // An existing file is kept: nothing of the set is replaced.
    let before = std::fs::read(d.join("s_0.png")).unwrap();
    let mut args = vec!["generate"];
    args.extend(SMALL);
    args.extend(["--seed", "9", "--out", "s.png"]);
    let o = bluenoise(d, &args);
    assert!(!o.status.success() && stderr(&o).contains("already exists"));
    assert_eq!(std::fs::read(d.join("s_0.png")).unwrap(), before);
}
