//! `sil budget --check`: memory figures are held against a limits file (exit 1 when one is
//! exceeded), timing figures are only reported.

use std::process::Command;

fn budget_with(limits: &str) -> std::process::Output {
    let dir = std::env::temp_dir().join(format!("rlv-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("b{}.toml", limits.len()));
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
    let needed = report["memory_bytes"]["solver_workspace_needed_k30"]
        .as_u64()
        .unwrap();
    let capacity = report["memory_bytes"]["solver_workspace_capacity"]
        .as_u64()
        .unwrap();
    assert!(
        needed > 0 && needed < capacity,
        "the guidance problem fits the workspace"
    );
    let needed_k50 = report["memory_bytes"]["solver_workspace_needed_k50"]
        .as_u64()
        .unwrap();
    assert!(
        needed_k50 > needed && needed_k50 < capacity,
        "K = 50 needs more than K = 30 and still fits the SIL workspace ({needed_k50} B)"
    );
    let needed_k64 = report["memory_bytes"]["solver_workspace_needed_k64"]
        .as_u64()
        .unwrap();
    assert!(
        needed_k64 > needed_k50 && needed_k64 < capacity,
        "the planner's largest node count (64) fits the SIL workspace ({needed_k64} B)"
    );

    let tight = budget_with("[memory_bytes]\ntrajectory_table = 100\n");
    assert_eq!(tight.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&tight.stderr).contains("BUDGET EXCEEDED: trajectory_table"));

    let unknown = budget_with("[memory_bytes]\nno_such_item = 100\n");
    assert_eq!(unknown.status.code(), Some(2));
}
