//! Writes a CBF problem (as `tools socp` reads it, `P` restored from its epigraph) as JSON in
//! the solver form `min ½x'Px + c'x, Ax + s = b, s ∈ K` for external benchmark harnesses
//! (`tools/bench/qoco_bar.py`): `{"n", "m", "a": [colptr, rowval, nzval], "p": [..] | null,
//! "c", "b", "cones": [["z"|"l"|"q", dim], ...]}`.
//! `cargo run --release -p tools --example cbf_to_json -- IN.cbf OUT.json`
use fsw::solver::Cone;
fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(output)) = (args.next(), args.next()) else {
        anyhow::bail!("usage: cbf_to_json IN.cbf OUT.json");
    };
    let text = std::fs::read_to_string(&input)?;
    let p = tools::socp::cbf::parse(&text).map_err(|e| anyhow::anyhow!("{input}: {e}"))?;
    let cones: Vec<(&str, usize)> = p
        .cones
        .iter()
        .map(|c| match *c {
            Cone::Zero(d) => ("z", d),
            Cone::Nonnegative(d) => ("l", d),
            Cone::SecondOrder(d) => ("q", d),
        })
        .collect();
    let json = serde_json::json!({
        "n": p.n,
        "m": p.m,
        "a": [p.colptr, p.rowval, p.nzval],
        "p": p.p,
        "c": p.c,
        "b": p.b,
        "cones": cones,
    });
    std::fs::write(&output, serde_json::to_string(&json)?)?;
    Ok(())
}
