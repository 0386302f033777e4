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

    let tight = budget_with("[memory_bytes]\ntrajectory_table = 100\n");
    assert_eq!(tight.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&tight.stderr).contains("BUDGET EXCEEDED: trajectory_table"));

    let unknown = budget_with("[memory_bytes]\nno_such_item = 100\n");
    assert_eq!(unknown.status.code(), Some(2));
}
