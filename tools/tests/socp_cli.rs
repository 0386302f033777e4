//! `tools socp` end to end: write a CBF file, solve it with both backends through the binary,
//! and check the JSON; malformed CBF exits with an error naming the file and line;
//! `--dump-guidance` writes the guidance SOCPs as CBF files that the binary solves again.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn tools() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tools"))
}

/// `tools socp --solver both --json --cbf FILE`, which must succeed; its JSON report.
fn solve_both_json(file: &std::path::Path) -> serde_json::Value {
    let out = tools()
        .args(["socp", "--solver", "both", "--json", "--cbf"])
        .arg(file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn write_then_solve_both_backends() {
    let dir = std::env::temp_dir().join(format!("rlv_socp_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pd10.cbf");
    let out = tools()
        .args(["socp", "--write-pd", "10", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = solve_both_json(&file);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["solver"], "embedded");
    assert_eq!(runs[1]["solver"], "clarabel");
    for r in runs {
        assert_eq!(r["status"], "Solved");
    }
    assert!(v["relative_objective_difference"].as_f64().unwrap() < 1e-6);
    assert!(runs[0]["workspace_bytes"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).ok();
}

/// A problem beyond the embedded solver's 16-bit indices (n + m > 65 535): `--solver
/// embedded` exits with the refusal and its sizes, `--solver both` still reports Clarabel's
/// solve and says why the embedded run is missing.
#[test]
fn both_reports_clarabel_when_the_embedded_solver_refuses() {
    let dir = std::env::temp_dir().join(format!("rlv_socp_big_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("big.cbf");
    // min x0 s.t. x0 - 1 >= 0, with 70 000 free variables: optimum 1.
    let n = 70_000;
    std::fs::write(
        &file,
        format!(
            "VER\n3\nOBJSENSE\nMIN\nVAR\n{n} 1\nF {n}\nCON\n1 1\nL+ 1\n\
             OBJACOORD\n1\n0 1.0\nACOORD\n1\n0 0 1.0\nBCOORD\n1\n0 -1.0\n"
        ),
    )
    .unwrap();
    let out = tools()
        .args(["socp", "--solver", "embedded", "--cbf"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("70001") && err.contains("65535"), "{err}");
    let v = solve_both_json(&file);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    assert_eq!(runs[0]["solver"], "clarabel");
    assert_eq!(runs[0]["status"], "Solved");
    assert!((runs[0]["objective"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert!(v["relative_objective_difference"].is_null());
    assert!(
        v["embedded_refused"].as_str().unwrap().contains("65535"),
        "{v}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn malformed_cbf_reports_line() {
    let dir = std::env::temp_dir().join(format!("rlv_socp_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.cbf");
    std::fs::write(
        &file,
        "VER\n3\nVAR\n2 1\nF 2\nCON\n1 1\nL+ 1\nACOORD\n1\n0 5 1.0\n",
    )
    .unwrap();
    let out = tools().args(["socp", "--cbf"]).arg(&file).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.cbf") && err.contains("line 11") && err.contains("variable index 5"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn dump_guidance_writes_readable_cbf_files() {
    let dir = std::env::temp_dir().join(format!("rlv_socp_dump_{}", std::process::id()));
    let out = tools()
        .args(["socp", "--nodes", "30", "--dump-guidance"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains("guidance_k30_"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no CBF written");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("K = 30: {} SOCPs", files.len())),
        "{text}"
    );
    // The first SOCP of a call is solved by both backends through the binary.
    let out = tools()
        .args(["socp", "--solver", "both", "--json", "--cbf"])
        .arg(&files[0])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"][0]["status"], "Solved");
    assert!(v["relative_objective_difference"].as_f64().unwrap() < 1e-6);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tools socp --bench` times cold solves: its repetitions re-solve each SOCP with the
/// vectors of the previous solve, which the warm start would take as its starting point
/// (then a repetition ends in fewer iterations and the ratio is of another computation).
/// The binary checks that every timed repetition repeats the first solve and fails
/// otherwise, so here it must succeed, on the guidance SOCPs and the synthetic family.
#[test]
fn bench_repetitions_repeat_the_cold_solve() {
    for extra in [&[][..], &["--synthetic", "--instances", "1"][..]] {
        let out = tools()
            .args(["socp", "--bench", "--nodes", "10", "--reps", "2", "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let row = &rows[0];
        assert_eq!(row["nodes"], 10, "{extra:?}");
        assert!(row["iter_embedded"].as_f64().unwrap() >= 5.0, "{row}");
        assert!(row["embedded_ms"].as_f64().unwrap() > 0.0, "{row}");
    }
}
