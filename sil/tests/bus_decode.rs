//! `sil bus decode` on a capture made through the link model, on random bytes, and on a
//! missing file.

use std::process::Command;

use fsw::bus::{Transmitter, vectors};
use fsw::config::MAX_FRAME_BYTES;
use rand::{RngCore, SeedableRng};
use sil::link::{LinkConfig, LinkPipe};

/// A scratch directory of the calling test's own, removed when it is dropped.
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("rlv-sil-test-")
        .tempdir()
        .unwrap()
}

fn sil(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sil"))
        .args(args)
        .output()
        .unwrap()
}

/// 200 frames through a link that drops 5 % and corrupts 5 % with bursts.
fn capture() -> (Vec<u8>, sil::link::PipeStats) {
    let mut tx = Transmitter::new();
    let mut pipe = LinkPipe::new(LinkConfig {
        drop_prob: 0.05,
        burst_prob: 0.05,
        seed: 11,
        ..LinkConfig::default()
    })
    .unwrap();
    let samples = vectors::samples();
    let mut out = Vec::new();
    for k in 0..200u64 {
        let mut buf = [0u8; MAX_FRAME_BYTES];
        let n = tx
            .send(k * 2000, samples[(k % 9) as usize].body, &mut buf)
            .unwrap();
        pipe.send(k * 2000, &buf[..n]);
    }
    pipe.deliver(u64::MAX / 2000, &mut out);
    (out, pipe.stats())
}

#[test]
fn decodes_a_link_capture_and_counts_its_faults() {
    let (bytes, stats) = capture();
    let dir = scratch();
    let path = dir.path().join("capture.bin");
    std::fs::write(&path, &bytes).unwrap();
    let out = sil(&["bus", "decode", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let summary = &lines.last().unwrap()["summary"];
    let ok = summary["frames_ok"].as_u64().unwrap();
    let errors = summary["errors"].as_u64().unwrap();
    assert!(
        stats.dropped > 0 && stats.bursts > 0,
        "the capture exercises both faults"
    );
    // A burst can insert a 0x00, splitting one frame into two bad ones, so errors ≥ bursts;
    // a 32-bit burst leaves a frame intact with probability 2^-32, so no hit frame decodes.
    assert_eq!(ok, stats.frames_out - stats.bursts);
    assert!(
        errors >= stats.bursts,
        "{errors} errors for {} bursts",
        stats.bursts
    );
    assert_eq!(
        summary["seq_gaps"].as_u64().unwrap(),
        stats.dropped + stats.bursts
    );
    assert_eq!(lines.len() as u64, ok + errors + 1);
    assert!(lines.iter().any(|l| l["kind"] == "Telemetry"));
}

#[test]
fn random_bytes_give_counted_errors_and_exit_zero() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut bytes = vec![0u8; 64 * 1024];
    rng.fill_bytes(&mut bytes);
    let dir = scratch();
    let path = dir.path().join("random.bin");
    std::fs::write(&path, &bytes).unwrap();
    let out = sil(&["bus", "decode", path.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.starts_with("65536 bytes: 0 frames ok"), "{last}");
    let summary = sil::busdecode::decode_stream(&bytes, |_| {});
    assert!(
        summary.errors > 100,
        "about 256 zero bytes close about as many frames"
    );
    assert_eq!(summary.frames_ok, 0);
}

#[test]
fn missing_file_is_a_clear_error_with_exit_code_2() {
    let out = sil(&["bus", "decode", "/nonexistent/capture.bin"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("/nonexistent/capture.bin"), "{err}");
}
