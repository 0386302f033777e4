//! `sil budget --check`: memory figures are held against a limits file (exit 1 when one is
//! exceeded), timing figures are only reported.

use std::process::Command;

fn budget_with(limits: &str) -> std::process::Output {
    let dir = tempfile::Builder::new()
        .prefix("rlv-budget-")
        .tempdir()
        .unwrap();
    let file = dir.path().join("budgets.toml");
    std::fs::write(&file, limits).unwrap();
    Command::new(env!("CARGO_BIN_EXE_sil"))
        .args(["budget", "--json", "--check", file.to_str().unwrap()])
        .output()
        .unwrap()
}

#[test]
fn committed_budgets_hold_and_a_tight_limit_fails() {
    let ok = budget_with(include_str!("../../budgets.toml"));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    let capacity = report["memory_bytes"]["solver_workspace_capacity"]
        .as_u64()
        .unwrap();
    // Each node count needs more than the one before, and all fit the SIL workspace (which
    // is sized for the planner's largest, K = 64).
    let mut smaller = 0;
    for key in [
        "solver_workspace_needed_k30",
        "solver_workspace_needed_k50",
        "solver_workspace_needed_k64",
    ] {
        let needed = report["memory_bytes"][key].as_u64().unwrap();
        assert!(
            needed > smaller && needed < capacity,
            "{key}: {needed} B must exceed the smaller node count's {smaller} B and fit the \
             SIL workspace ({capacity} B)"
        );
        smaller = needed;
    }

    // The workspace at every node count the planner accepts, from setups alone: one row per
    // K in order, the planner's sizes, growing with K, and at K = 30 and 50 exactly the need
    // of the full guidance calls above (the workspace depends on the pattern only; the K = 64
    // item is taken from this sweep).
    let rows = report["solver_workspace_by_nodes"].as_array().unwrap();
    let ks: Vec<u64> = rows.iter().map(|r| r["nodes"].as_u64().unwrap()).collect();
    assert_eq!(ks, (5..=64).collect::<Vec<u64>>());
    let mut before = 0;
    for r in rows {
        let k = r["nodes"].as_u64().unwrap();
        let bytes = r["bytes"].as_u64().unwrap();
        assert_eq!(
            r["n"].as_u64().unwrap(),
            10 * k + 14 * (k - 1) + 1,
            "K = {k}"
        );
        // Every optional constraint is on in the nominal scenario (`guidance::socp::rows`).
        let zero = 7 + 7 * (k - 1) + 8;
        let nonneg = 2 * k + 14 * (k - 1) + 4;
        let soc =
            4 * k + 4 * k + 3 * (k - 1) + 4 * (k - 1) + 4 * (k - 1) + 11 * k + 4 * k + 3 * (k - 1);
        assert_eq!(r["m"].as_u64().unwrap(), zero + nonneg + soc, "K = {k}");
        assert!(r["nnz_l"].as_u64().unwrap() > 0, "K = {k}");
        assert!(bytes > before && bytes < capacity, "K = {k}: {bytes} B");
        before = bytes;
        if let Some(key) = match k {
            30 => Some("solver_workspace_needed_k30"),
            50 => Some("solver_workspace_needed_k50"),
            _ => None,
        } {
            assert_eq!(
                bytes,
                report["memory_bytes"][key].as_u64().unwrap(),
                "{key}"
            );
        }
    }

    // The human summary states the memory target against the K = 50 figure.
    let k50 = report["memory_bytes"]["solver_workspace_needed_k50"]
        .as_u64()
        .unwrap();
    let verdict = if k50 <= 256 * 1024 { "met" } else { "not met" };
    let line = format!(
        "issue 9 target: K = 50 within 256 KiB: {:.1} KiB, {verdict}",
        k50 as f64 / 1024.0
    );
    assert!(
        String::from_utf8_lossy(&ok.stderr).contains(&line),
        "{line}"
    );

    // The solver comparison: one cold guidance call per node count, every SOCP solved by
    // both backends on the same problem, and the next call one update period later. The
    // times are reported, never asserted; what is asserted is that the comparison is of
    // equal answers on the flight's problems.
    check_comparisons(&report["solver_comparison"], false);
    check_comparisons(&report["solver_comparison_next_call"], true);

    let tight = budget_with("[memory_bytes]\ntrajectory_table = 100\n");
    assert_eq!(tight.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&tight.stderr).contains("BUDGET EXCEEDED: trajectory_table"));

    let unknown = budget_with("[memory_bytes]\nno_such_item = 100\n");
    assert_eq!(unknown.status.code(), Some(2));
}

/// The checks of one `solver_comparison` array (`next`: the next call's).
fn check_comparisons(cmp: &serde_json::Value, next: bool) {
    let cmp = cmp.as_array().unwrap();
    let nodes: Vec<u64> = cmp.iter().map(|c| c["nodes"].as_u64().unwrap()).collect();
    assert_eq!(nodes, [30, 50]);
    for c in cmp {
        let k = c["nodes"].as_u64().unwrap();
        assert_eq!(c["converged"], true, "K = {k}: the call must converge");
        // The planner's variable count (7 states and 3 controls per node, 14 virtual-control
        // entries per interval, the time dilation).
        assert_eq!(c["n"].as_u64().unwrap(), 10 * k + 14 * (k - 1) + 1);
        assert_eq!(c["target_ratio"].as_f64().unwrap(), 3.0);
        let solves = c["solves"].as_array().unwrap();
        assert!(solves.len() >= 2, "K = {k}: {} SOCPs", solves.len());
        let (mut emb, mut cla, mut par) = (0.0, 0.0, 0.0);
        for (i, s) in solves.iter().enumerate() {
            for side in ["embedded", "clarabel", "clarabel_parametric"] {
                assert_eq!(s[format!("{side}_status")], "Solved", "K = {k}, SOCP {i}");
                let it = s[format!("{side}_iterations")].as_u64().unwrap();
                assert!(
                    (5..=60).contains(&it),
                    "K = {k}, SOCP {i}: {side} {it} iterations"
                );
            }
            let d = s["rel_objective_diff"].as_f64().unwrap();
            assert!(d <= 1e-6, "K = {k}, SOCP {i}: objectives differ by {d:e}");
            let d = s["parametric_rel_objective_diff"].as_f64().unwrap();
            assert!(
                d <= 1e-6,
                "K = {k}, SOCP {i}: parametric objective differs by {d:e}"
            );
            emb += s["embedded_ms"].as_f64().unwrap();
            cla += s["clarabel_ms"].as_f64().unwrap();
            par += s["clarabel_parametric_ms"].as_f64().unwrap();
        }
        // The call figures are the sums of the SOCPs' (plus the one embedded setup).
        let setup = c["embedded_setup_ms"].as_f64().unwrap();
        let call_e = c["embedded_call_ms"].as_f64().unwrap();
        let call_c = c["clarabel_call_ms"].as_f64().unwrap();
        // The first call pays the embedded setup; the next finds the pattern set up (its
        // figure is the pattern check).
        assert!(setup > 0.0, "K = {k}: setup {setup} ms");
        assert!((call_e - emb - setup).abs() <= 1e-9 * call_e);
        assert!((call_c - cla).abs() <= 1e-9 * call_c);
        // A per-call ratio is the quotient of its call figures; its per-SOCP range is ordered.
        let ratios = |key: &str, call: f64| {
            let ratio = c[format!("ratio_{key}call")].as_f64().unwrap();
            assert!((ratio - call / call_e).abs() <= 1e-12 * ratio, "{key}");
            let lo = c[format!("ratio_{key}socp_min")].as_f64().unwrap();
            let hi = c[format!("ratio_{key}socp_max")].as_f64().unwrap();
            assert!(lo > 0.0 && lo <= hi && hi.is_finite(), "{key}: {lo}..{hi}");
        };
        ratios("", call_c);
        // Parametric Clarabel: one setup for the call (its pattern is fixed), then updates.
        let par_setup = c["clarabel_parametric_setup_ms"].as_f64().unwrap();
        let call_p = c["clarabel_parametric_call_ms"].as_f64().unwrap();
        assert_eq!(par_setup > 0.0, !next, "K = {k}: setup {par_setup} ms");
        assert!((call_p - par - par_setup).abs() <= 1e-9 * call_p);
        // The next call starts one update period (10 s) later, and its subproblems are
        // warm-started from the previous solutions (the first from the last call's).
        let t = c["call_time_s"].as_f64().unwrap();
        let warm = c["embedded_warm_started"].as_u64().unwrap();
        if next {
            assert_eq!(t, 10.0, "K = {k}");
            assert!(warm >= 1, "K = {k}: no SOCP warm-started");
        } else {
            assert_eq!(t, 0.0, "K = {k}");
            // The first SOCP has no hint.
            assert!(!solves[0]["embedded_warm_started"].as_bool().unwrap());
            assert!((warm as usize) < solves.len());
        }
        ratios("parametric_", call_p);
    }
}
