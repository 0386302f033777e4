//! The shipped databases, the CSV contract and the `tools aerodb` command.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;
use tools::aero::booster_database;
use tools::aero::database::{HEADER, Kind, UNITS, read_csv};
use tools::aero::newtonian::stagnation_cp;

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/aero")
}

fn tools_bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tools"))
}

/// A scratch directory of the calling test's own, removed when it is dropped.
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("rlv-aerodb-")
        .tempdir()
        .unwrap()
}

#[test]
fn regenerating_reproduces_the_shipped_databases_exactly() {
    for (kind, file) in [
        (Kind::Newtonian, "booster_newtonian.csv"),
        (Kind::Reference, "booster_reference.csv"),
    ] {
        let shipped = std::fs::read(data_dir().join(file)).unwrap();
        let fresh = booster_database(kind);
        assert!(
            fresh.as_bytes() == shipped.as_slice(),
            "{file} differs from a fresh generation: run `tools aerodb{} --out data/aero/{file}`",
            if kind == Kind::Reference {
                " --empirical"
            } else {
                ""
            }
        );
    }
}

#[test]
fn the_command_with_defaults_writes_the_shipped_bytes() {
    for (flag, file) in [
        (None, "booster_newtonian.csv"),
        (Some("--empirical"), "booster_reference.csv"),
    ] {
        let dir = scratch();
        let out = dir.path().join(file);
        let mut cmd = tools_bin();
        cmd.arg("aerodb").arg("--out").arg(&out);
        if let Some(f) = flag {
            cmd.arg(f);
        }
        let st = cmd.output().unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        assert_eq!(
            std::fs::read(&out).unwrap(),
            std::fs::read(data_dir().join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn the_shipped_lawgs_geometry_is_the_booster() {
    let shipped = std::fs::read_to_string(data_dir().join("booster.wgs")).unwrap();
    let wf = tools::aero::geometry::BodySpec::booster().wireframe();
    assert_eq!(
        shipped,
        tools::aero::lawgs::write(&wf),
        "regenerate: tools lawgs --out data/aero/booster.wgs"
    );
    let (back, _) = tools::aero::lawgs::parse(&shipped).unwrap();
    assert_eq!(back, wf);
}

#[test]
fn shipped_databases_follow_the_contract() {
    for (kind, file) in [
        ("newtonian", "booster_newtonian.csv"),
        ("reference", "booster_reference.csv"),
    ] {
        let text = std::fs::read_to_string(data_dir().join(file)).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("# rlv-aerodb v1"));
        assert!(text.contains(&format!("\n{HEADER}\n{UNITS}\n")));
        let t = read_csv(&text).unwrap();
        let meta = |k: &str| {
            t.metadata
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.clone())
        };
        assert_eq!(meta("database").as_deref(), Some(kind));
        assert_eq!(meta("s_ref_m2").as_deref(), Some("7.0685"));
        assert_eq!(meta("l_ref_m").as_deref(), Some("3"));
        assert_eq!(meta("b_ref_m").as_deref(), Some("3"));
        assert_eq!(t.rows.len(), 2 * 11 * 181);
        assert_eq!(t.rows[0][..3], [4.599, 0.8, 0.0]);
        assert_eq!(t.rows[t.rows.len() - 1][..3], [6.38697, 5.0, 180.0]);
        let ratio = 64.0 * (2.0 * std::f64::consts::PI / 64.0).sin() / (2.0 * std::f64::consts::PI)
            * std::f64::consts::PI
            * 2.25
            / 7.0685;
        for r in &t.rows {
            // x_CP at L/2 for the cylinder, both CGs, every Mach, extrapolated ends included.
            assert!((r[5] - 6.0).abs() < 1e-9, "{r:?}");
            if kind == "newtonian" && (r[2] == 0.0 || r[2] == 180.0) {
                assert!((r[3] - stagnation_cp(r[1]) * ratio).abs() < 1e-12, "{r:?}");
            }
        }
    }
}

#[test]
fn strict_reader_rejects_malformed_files() {
    let text = booster_database(Kind::Newtonian);
    let bad_units = text.replace(UNITS, "m,-,rad,-,-,m,-,-,-");
    assert!(read_csv(&bad_units).unwrap_err().contains("units"));
    let no_meta = text.replace("# s_ref_m2 = 7.0685\n", "");
    assert!(read_csv(&no_meta).unwrap_err().contains("s_ref_m2"));
    let nan = text.replacen("4.599,0.8,1,", "4.599,0.8,1,NaN,", 1);
    assert!(read_csv(&nan).is_err());
    let mut lines: Vec<&str> = text.lines().collect();
    lines.remove(20);
    let missing = lines.join("\n");
    assert!(read_csv(&missing).unwrap_err().contains("rows"));
    lines = text.lines().collect();
    lines.swap(20, 21);
    let unsorted = lines.join("\n");
    let e = read_csv(&unsorted).unwrap_err();
    assert!(e.contains("line 21") && e.contains("alpha_deg"), "{e}");
}

#[test]
fn single_point_json() {
    let out = tools_bin()
        .args(["aerodb", "--mach", "2", "--alpha-deg", "180", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ratio = 64.0 * (2.0 * std::f64::consts::PI / 64.0).sin() / (2.0 * std::f64::consts::PI)
        * std::f64::consts::PI
        * 2.25
        / 7.0685;
    let cd = v["cd"].as_f64().unwrap();
    assert!((cd - stagnation_cp(2.0) * ratio).abs() < 1e-12, "{v}");
    assert!((v["ca"].as_f64().unwrap() + cd).abs() < 1e-12);
    assert!(v["cn"].as_f64().unwrap().abs() < 1e-12 && v["cl"].as_f64().unwrap().abs() < 1e-12);
    assert!((v["xcp_m"].as_f64().unwrap() - 6.0).abs() < 1e-9);
    for k in ["ca", "cn", "cd", "cl", "cm", "xcp_m"] {
        assert!(v[k].is_number(), "{k} missing in {v}");
    }
    // With the corrections the base-first drag drops (flat face 0.85) and gains base drag.
    let out = tools_bin()
        .args([
            "aerodb",
            "--mach",
            "2",
            "--alpha-deg",
            "180",
            "--json",
            "--empirical",
        ])
        .output()
        .unwrap();
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["database"], "reference");
    let want = (0.85 * stagnation_cp(2.0) + 0.125) * ratio;
    assert!((r["cd"].as_f64().unwrap() - want).abs() < 1e-12, "{r}");
}

#[test]
fn bad_arguments_are_named() {
    let run = |args: &[&str]| {
        let o = tools_bin().arg("aerodb").args(args).output().unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (code, e) = run(&["--mach", "2,x", "--out", "/dev/null"]);
    assert_eq!(code, Some(2));
    assert!(e.contains("--mach") && e.contains("'x'"), "{e}");
    let (code, e) = run(&["--mach", "2,1", "--out", "/dev/null"]);
    assert_eq!(code, Some(2));
    assert!(e.contains("increasing"), "{e}");
    let (_, e) = run(&["--alpha-step-deg", "0", "--out", "/dev/null"]);
    assert!(e.contains("alpha"), "{e}");
    let (_, e) = run(&["--diameter-m=-3", "--out", "/dev/null"]);
    assert!(e.contains("diameter_m"), "{e}");
    let (_, e) = run(&["--alpha-deg", "30"]);
    assert!(e.contains("exactly one --mach"), "{e}");
    let (_, e) = run(&["--lawgs", "/nonexistent.wgs", "--out", "/dev/null"]);
    assert!(e.contains("/nonexistent.wgs"), "{e}");
    let (_, e) = run(&["--s-ref-m2", "0", "--out", "/dev/null"]);
    assert!(e.contains("--s-ref-m2"), "{e}");
}

#[test]
fn lawgs_input_gives_the_same_database_as_the_generated_body() {
    let dir = scratch();
    let wgs = dir.path().join("body.wgs");
    let st = tools_bin()
        .args(["lawgs", "--n-circ", "32", "--out"])
        .arg(&wgs)
        .output()
        .unwrap();
    assert!(st.status.success());
    let (a, b) = (
        dir.path().join("from_body.csv"),
        dir.path().join("from_lawgs.csv"),
    );
    let args = [
        "aerodb",
        "--mach",
        "2,4",
        "--alpha-step-deg",
        "10",
        "--json",
    ];
    let o1 = tools_bin()
        .args(args)
        .args(["--n-circ", "32", "--out"])
        .arg(&a)
        .output()
        .unwrap();
    let o2 = tools_bin()
        .args(args)
        .arg("--lawgs")
        .arg(&wgs)
        .arg("--out")
        .arg(&b)
        .output()
        .unwrap();
    assert!(
        o1.status.success() && o2.status.success(),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    let ra = read_csv(&std::fs::read_to_string(&a).unwrap()).unwrap();
    let rb = read_csv(&std::fs::read_to_string(&b).unwrap()).unwrap();
    assert_eq!(ra.rows, rb.rows);
    let v: serde_json::Value = serde_json::from_slice(&o2.stdout).unwrap();
    assert_eq!(v["rows"], 2 * 2 * 19);
}

#[test]
fn plots_are_png_files() {
    let dir = scratch();
    let png = dir.path().join("fig5.png");
    let o = tools_bin()
        .args(["aeroplot", "--in"])
        .arg(data_dir().join("booster_reference.csv"))
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: 1800 x 600.
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1800);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 600);
}
