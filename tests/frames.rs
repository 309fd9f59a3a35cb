//! Integration tests of `render --frames` and `report --frames`, run in a temporary folder.

mod common;

use std::path::Path;
use std::process::Output;

use common::{bluenoise, stderr};

use bluenoise::mask::{Mask, Volume};

/// A 2-D mask `m.npy` and a 3-slice volume `v.npy` of dimension `dim` in `dir`.
fn inputs(dir: &Path, dim: usize) {
    let mask = Mask::stratified(8, 8, dim, 1).unwrap();
    bluenoise::io::write_npy(&dir.join("m.npy"), &mask, true).unwrap();
    let slices: Vec<Mask> = (0..3).map(|s| Mask::white(8, 8, dim, s).unwrap()).collect();
    let volume = Volume::from_slices(&slices).unwrap();
    bluenoise::io::write_volume_npy(&dir.join("v.npy"), &volume, true).unwrap();
}

/// A small, fast frame report of soft-shadows (d = 2) with `extra` flags.
fn report(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "report",
        "--scene",
        "soft-shadows",
        "--width",
        "16",
        "--height",
        "12",
        "--reference-spp",
        "16",
        "--mask",
        "m.npy",
        "--out",
        "r",
        "--frames",
        "5",
        "--from",
        "2",
    ];
    args.extend_from_slice(extra);
    bluenoise(dir, &args)
}

#[test]
fn report_frames_writes_the_stated_columns_for_every_method_and_frame() {
    let dir = tempfile::tempdir().unwrap();
    inputs(dir.path(), 2);
    let o = report(
        dir.path(),
        &[
            "--methods",
            "white,static,golden,volume",
            "--volume",
            "v.npy",
            "--repeats",
            "2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.path().join("r/frames.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "scene,method,accumulate,spp,frame,rmse,lowpass_rmse,flicker,raw_rmse,\
         raw_lowpass_rmse,raw_flicker,repeats"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4 * 5);
    for (i, row) in rows.iter().enumerate() {
        let (method, frame) = (["white", "static", "golden", "volume"][i / 5], i % 5);
        assert_eq!(row.len(), 12, "{row:?}");
        assert_eq!(
            &row[..5],
            ["soft-shadows", method, "ema:0.1", "1", &frame.to_string()]
        );
        assert_eq!(row[11], "2");
        for (c, v) in row[5..11].iter().enumerate() {
            // Flicker (columns 7 and 10 of the row) is empty at frame 0 only.
            if frame == 0 && (c == 2 || c == 5) {
                assert_eq!(*v, "", "{row:?}");
            } else {
                let x: f64 = v.parse().unwrap();
                assert!(x.is_finite() && x >= 0.0, "{row:?}");
            }
        }
        if frame == 0 {
            // The EMA's first frame is the raw frame.
            assert_eq!(row[5], row[8]);
        }
    }
    let summary = std::fs::read_to_string(dir.path().join("r/frames-summary.md")).unwrap();
    assert!(summary.contains("frames 2–4 of 5"), "{summary}");
    assert!(summary.contains("Targets of the volume"), "{summary}");
    for name in [
        "frames-lowpass-1spp.png",
        "frames-rmse-1spp.png",
        "frames-flicker-1spp.png",
        "frames-images.png",
    ] {
        assert!(dir.path().join("r").join(name).exists(), "{name}");
    }
}

#[test]
fn report_frames_without_a_volume_says_so() {
    let dir = tempfile::tempdir().unwrap();
    inputs(dir.path(), 2);
    let o = report(dir.path(), &["--methods", "golden", "--accumulate", "mean"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = std::fs::read_to_string(dir.path().join("r/frames-summary.md")).unwrap();
    assert!(summary.contains("No volume given"), "{summary}");
    let csv = std::fs::read_to_string(dir.path().join("r/frames.csv")).unwrap();
    assert!(csv
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("soft-shadows,golden,mean,1,0,"));
}

#[test]
fn bad_frame_input_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    inputs(dir.path(), 2);
    let cases: [(&[&str], &str); 5] = [
        (&["--accumulate", "ema:1.5"], "alpha = 1.5"),
        (&["--accumulate", "ema:0"], "alpha = 0"),
        (&["--methods", "volume"], "needs a volume"),
        (&["--methods", "golden,sparkle"], "method = sparkle"),
        (
            &["--methods", "volume", "--volume", "w.npy"],
            "volume dimension = 1",
        ),
    ];
    let volume_1d = Volume::from_slices(&[Mask::white(8, 8, 1, 1).unwrap()]).unwrap();
    bluenoise::io::write_volume_npy(&dir.path().join("w.npy"), &volume_1d, true).unwrap();
    for (extra, want) in cases {
        let o = report(dir.path(), extra);
        assert!(!o.status.success(), "{extra:?}");
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
    }
    let o = bluenoise(
        dir.path(),
        &[
            "render", "--frames", "0", "--out", "x.png", "--width", "8", "--height", "8",
        ],
    );
    assert!(stderr(&o).contains("frames = 0"), "{}", stderr(&o));
    // The sequence's flags need --frames.
    let o = bluenoise(
        dir.path(),
        &["render", "--accumulate", "mean", "--out", "x.png"],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--frames"), "{}", stderr(&o));
}

#[test]
fn render_frames_writes_the_last_frame_and_every_frame_on_request() {
    let dir = tempfile::tempdir().unwrap();
    inputs(dir.path(), 2);
    let o = bluenoise(
        dir.path(),
        &[
            "render",
            "--frames",
            "3",
            "--accumulate",
            "ema:0.5",
            "--method",
            "golden",
            "--mask",
            "m.npy",
            "--width",
            "16",
            "--height",
            "12",
            "--out",
            "f.png",
            "--every-frame",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let last = image::open(dir.path().join("f.png")).unwrap().to_rgb8();
    assert_eq!(last.dimensions(), (16, 12));
    let third = image::open(dir.path().join("f-0002.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(last, third);
    assert!(dir.path().join("f-0000.png").exists() && dir.path().join("f-0001.png").exists());
    assert!(!dir.path().join("f-0003.png").exists());
}
