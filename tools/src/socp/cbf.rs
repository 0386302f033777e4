//! Reader and writer of the Conic Benchmark Format (CBF, CBLIB) for SOCPs.
//!
//! Supported: `VER` (1–3), `OBJSENSE` (`MIN`/`MAX`), `VAR` and `CON` with the cones `F`, `L+`,
//! `L-`, `L=` and `Q`, `OBJACOORD`, `OBJBCOORD`, `ACOORD`, `BCOORD`. Anything else (integer
//! variables, `QR`, PSD, exponential or power cones, parametric blocks) is refused with the
//! line number, as is every malformed or out-of-range entry.
//!
//! CBF states constraints as `g = A x + b ∈ K`; the solver form is `A' x + s = b'`, `s ∈ K'`.
//! The mapping (rows keep their order; `F` rows are dropped):
//! - `L=`, `L+`, `Q` rows: `s = g`, i.e. `A' = −A`, `b' = b` (cones `Zero`, `Nonnegative`,
//!   `SecondOrder`);
//! - `L-` rows: `s = −g ≥ 0`, i.e. `A' = A`, `b' = −b`;
//! - variable cones `L+`, `L-`, `L=`, `Q` on `x` become extra rows `s = ±x` after the
//!   constraint rows;
//! - `MAX` negates the objective; the constant `OBJBCOORD` is kept in
//!   [`OwnedProblem::objective_offset`] (reported objective = solver objective + offset, with
//!   the sign restored for `MAX`).

use std::fmt;

use fsw::solver::{Cone, ConicProblem, CscMatrix};

/// A conic problem that owns its data (CSC `A`, cones in row order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OwnedProblem {
    /// Variables.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Column pointers of `A`.
    pub colptr: Vec<usize>,
    /// Row indices of `A`.
    pub rowval: Vec<usize>,
    /// Values of `A`.
    pub nzval: Vec<f64>,
    /// Upper triangle of `P` as (colptr, rowval, nzval), if any.
    pub p: Option<(Vec<usize>, Vec<usize>, Vec<f64>)>,
    /// Linear cost (minimisation form).
    pub c: Vec<f64>,
    /// Right-hand side.
    pub b: Vec<f64>,
    /// Cones in row order.
    pub cones: Vec<Cone>,
    /// Constant added to the objective.
    pub objective_offset: f64,
    /// `true` if the file maximised (the costs were negated).
    pub maximise: bool,
}

impl OwnedProblem {
    /// Borrowed view for the solvers.
    pub fn view(&self) -> ConicProblem<'_> {
        ConicProblem {
            p: self.p.as_ref().map(|(cp, rv, nz)| CscMatrix {
                m: self.n,
                n: self.n,
                colptr: cp,
                rowval: rv,
                nzval: nz,
            }),
            c: &self.c,
            a: CscMatrix {
                m: self.m,
                n: self.n,
                colptr: &self.colptr,
                rowval: &self.rowval,
                nzval: &self.nzval,
            },
            b: &self.b,
            cones: &self.cones,
        }
    }

    /// Objective of the original file given the solver's (minimisation) objective.
    pub fn file_objective(&self, solver_objective: f64) -> f64 {
        let v = solver_objective + self.objective_offset;
        if self.maximise { -v } else { v }
    }

    /// Builds `A` (CSC) from triplets `(row, col, value)`, summing duplicates.
    pub fn from_triplets(
        n: usize,
        m: usize,
        mut trip: Vec<(usize, usize, f64)>,
        c: Vec<f64>,
        b: Vec<f64>,
        cones: Vec<Cone>,
    ) -> Self {
        trip.sort_by_key(|t| (t.1, t.0));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(trip.len());
        let mut nzval: Vec<f64> = Vec::with_capacity(trip.len());
        let mut last: Option<(usize, usize)> = None;
        for (r, col, v) in trip {
            if last == Some((r, col)) {
                if let Some(x) = nzval.last_mut() {
                    *x += v;
                }
                continue;
            }
            last = Some((r, col));
            rowval.push(r);
            nzval.push(v);
            colptr[col + 1] += 1;
        }
        for j in 0..n {
            colptr[j + 1] += colptr[j];
        }
        Self {
            n,
            m,
            colptr,
            rowval,
            nzval,
            p: None,
            c,
            b,
            cones,
            objective_offset: 0.0,
            maximise: false,
        }
    }
}

/// A CBF syntax or content error, with the 1-based line number.
#[derive(Debug, Clone, PartialEq)]
pub struct CbfError {
    /// Line of the file where the problem was found (0: end of file / whole file).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for CbfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "CBF: {}", self.message)
        } else {
            write!(f, "CBF line {}: {}", self.line, self.message)
        }
    }
}

impl std::error::Error for CbfError {}

#[derive(Clone, Copy, Debug, PartialEq)]
enum CbfCone {
    Free,
    Pos,
    Neg,
    Zero,
    Quad,
    /// Rotated quadratic cone; accepted only as the epigraph of a diagonal `P` (see
    /// [`write`]).
    QuadRot,
}

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    line: usize,
}

impl<'a> Lines<'a> {
    /// Next non-empty, non-comment line (trimmed).
    fn next_content(&mut self) -> Option<&'a str> {
        for (i, l) in self.it.by_ref() {
            self.line = i + 1;
            let t = l.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            return Some(t);
        }
        None
    }

    fn err(&self, message: impl Into<String>) -> CbfError {
        CbfError {
            line: self.line,
            message: message.into(),
        }
    }

    fn expect(&mut self, what: &str) -> Result<&'a str, CbfError> {
        self.next_content().ok_or_else(|| CbfError {
            line: 0,
            message: format!("unexpected end of file, expected {what}"),
        })
    }
}

fn parse_usize(l: &Lines<'_>, tok: Option<&str>, what: &str) -> Result<usize, CbfError> {
    let t = tok.ok_or_else(|| l.err(format!("missing {what}")))?;
    t.parse::<usize>()
        .map_err(|_| l.err(format!("{what}: '{t}' is not a non-negative integer")))
}

fn parse_f64(l: &Lines<'_>, tok: Option<&str>, what: &str) -> Result<f64, CbfError> {
    let t = tok.ok_or_else(|| l.err(format!("missing {what}")))?;
    let v = t
        .parse::<f64>()
        .map_err(|_| l.err(format!("{what}: '{t}' is not a number")))?;
    if !v.is_finite() {
        return Err(l.err(format!("{what}: '{t}' is not finite")));
    }
    Ok(v)
}

fn no_more(l: &Lines<'_>, mut toks: std::str::SplitWhitespace<'_>) -> Result<(), CbfError> {
    match toks.next() {
        Some(t) => Err(l.err(format!("unexpected extra token '{t}'"))),
        None => Ok(()),
    }
}

/// Reads the cone list of a `VAR` or `CON` section: header `total count`, then `count` lines.
fn read_cones(
    l: &mut Lines<'_>,
    section: &str,
) -> Result<(usize, Vec<(CbfCone, usize)>), CbfError> {
    let head = l.expect(&format!("{section} header"))?;
    let mut t = head.split_whitespace();
    let total = parse_usize(l, t.next(), &format!("{section} size"))?;
    let count = parse_usize(l, t.next(), &format!("{section} cone count"))?;
    no_more(l, t)?;
    let mut cones = Vec::with_capacity(count.min(1 << 20));
    let mut sum = 0usize;
    for _ in 0..count {
        let line = l.expect(&format!("{section} cone"))?;
        let mut t = line.split_whitespace();
        let name = t.next().unwrap_or("");
        let kind = match name {
            "F" => CbfCone::Free,
            "L+" => CbfCone::Pos,
            "L-" => CbfCone::Neg,
            "L=" => CbfCone::Zero,
            "Q" => CbfCone::Quad,
            "QR" if section == "CON" => CbfCone::QuadRot,
            other => {
                return Err(l.err(format!(
                    "unsupported cone '{other}' (supported: F, L+, L-, L=, Q; QR only as the last CON cone holding a diagonal quadratic objective)"
                )));
            }
        };
        let dim = parse_usize(l, t.next(), "cone dimension")?;
        no_more(l, t)?;
        if dim == 0 || (kind == CbfCone::Quad && dim < 2) || (kind == CbfCone::QuadRot && dim < 3) {
            return Err(l.err(format!("cone {name} of dimension {dim} is invalid")));
        }
        sum = sum.saturating_add(dim);
        cones.push((kind, dim));
    }
    if sum != total {
        return Err(l.err(format!(
            "{section} cones cover {sum} entries but the header says {total}"
        )));
    }
    Ok((total, cones))
}

/// Parses CBF text into the solver form.
pub fn parse(text: &str) -> Result<OwnedProblem, CbfError> {
    let mut l = Lines {
        it: text.lines().enumerate(),
        line: 0,
    };
    let mut ver_seen = false;
    let mut maximise = false;
    let mut vars: Option<Vec<(CbfCone, usize)>> = None;
    let mut cons: Option<Vec<(CbfCone, usize)>> = None;
    let (mut n, mut mc) = (0usize, 0usize);
    let mut obj_a: Vec<(usize, f64)> = Vec::new();
    let mut obj_b = 0.0;
    let mut acoord: Vec<(usize, usize, f64, usize)> = Vec::new();
    let mut bcoord: Vec<(usize, f64, usize)> = Vec::new();
    while let Some(kw) = l.next_content() {
        match kw {
            "VER" => {
                let v = l.expect("version")?;
                let ver = parse_usize(&l, Some(v), "version")?;
                if !(1..=3).contains(&ver) {
                    return Err(l.err(format!("CBF version {ver} not supported (1 to 3)")));
                }
                ver_seen = true;
            }
            "OBJSENSE" => {
                let s = l.expect("objective sense")?;
                maximise = match s {
                    "MIN" => false,
                    "MAX" => true,
                    o => return Err(l.err(format!("objective sense '{o}' (expected MIN or MAX)"))),
                };
            }
            "VAR" => {
                let (t, c) = read_cones(&mut l, "VAR")?;
                n = t;
                vars = Some(c);
            }
            "CON" => {
                let (t, c) = read_cones(&mut l, "CON")?;
                mc = t;
                cons = Some(c);
            }
            "OBJACOORD" => {
                let h = l.expect("OBJACOORD count")?;
                let cnt = parse_usize(&l, Some(h), "OBJACOORD count")?;
                for _ in 0..cnt {
                    let line = l.expect("OBJACOORD entry")?;
                    let mut t = line.split_whitespace();
                    let j = parse_usize(&l, t.next(), "variable index")?;
                    let v = parse_f64(&l, t.next(), "coefficient")?;
                    no_more(&l, t)?;
                    if vars.is_none() || j >= n {
                        return Err(l.err(format!("variable index {j} out of range (VAR has {n})")));
                    }
                    obj_a.push((j, v));
                }
            }
            "OBJBCOORD" => {
                let v = l.expect("OBJBCOORD value")?;
                obj_b = parse_f64(&l, Some(v), "objective constant")?;
            }
            "ACOORD" => {
                let h = l.expect("ACOORD count")?;
                let cnt = parse_usize(&l, Some(h), "ACOORD count")?;
                for _ in 0..cnt {
                    let line = l.expect("ACOORD entry")?;
                    let mut t = line.split_whitespace();
                    let i = parse_usize(&l, t.next(), "constraint index")?;
                    let j = parse_usize(&l, t.next(), "variable index")?;
                    let v = parse_f64(&l, t.next(), "coefficient")?;
                    no_more(&l, t)?;
                    if cons.is_none() || i >= mc {
                        return Err(
                            l.err(format!("constraint index {i} out of range (CON has {mc})"))
                        );
                    }
                    if vars.is_none() || j >= n {
                        return Err(l.err(format!("variable index {j} out of range (VAR has {n})")));
                    }
                    acoord.push((i, j, v, l.line));
                }
            }
            "BCOORD" => {
                let h = l.expect("BCOORD count")?;
                let cnt = parse_usize(&l, Some(h), "BCOORD count")?;
                for _ in 0..cnt {
                    let line = l.expect("BCOORD entry")?;
                    let mut t = line.split_whitespace();
                    let i = parse_usize(&l, t.next(), "constraint index")?;
                    let v = parse_f64(&l, t.next(), "value")?;
                    no_more(&l, t)?;
                    if cons.is_none() || i >= mc {
                        return Err(
                            l.err(format!("constraint index {i} out of range (CON has {mc})"))
                        );
                    }
                    bcoord.push((i, v, l.line));
                }
            }
            "INT" | "PSDVAR" | "PSDCON" | "HCOORD" | "DCOORD" | "FCOORD" | "OBJFCOORD"
            | "POWCONES" | "POW*CONES" | "CHANGE" => {
                return Err(l.err(format!(
                    "section {kw} is not supported (continuous SOCPs only)"
                )));
            }
            other => return Err(l.err(format!("unknown keyword '{other}'"))),
        }
    }
    if !ver_seen {
        return Err(CbfError {
            line: 0,
            message: "missing VER section".into(),
        });
    }
    let mut vars = vars.ok_or_else(|| CbfError {
        line: 0,
        message: "missing VAR section".into(),
    })?;
    let mut cons = cons.unwrap_or_default();
    let pdiag = take_quadratic_epigraph(
        &mut vars,
        &mut cons,
        &mut n,
        &mut mc,
        &mut obj_a,
        &mut acoord,
        &mut bcoord,
    )?;

    // Constraint rows: map each CBF row to a solver row (or drop it for F) with a sign.
    let mut row_of = vec![None::<(usize, f64)>; mc];
    let mut cones = Vec::new();
    let mut m = 0usize;
    let mut r = 0usize;
    for &(k, dim) in &cons {
        let sign = match k {
            CbfCone::Neg => 1.0,
            _ => -1.0,
        };
        if k != CbfCone::Free {
            for t in 0..dim {
                row_of[r + t] = Some((m + t, sign));
            }
            cones.push(match k {
                CbfCone::Zero => Cone::Zero(dim),
                CbfCone::Pos | CbfCone::Neg => Cone::Nonnegative(dim),
                _ => Cone::SecondOrder(dim),
            });
            m += dim;
        }
        r += dim;
    }
    let mut trip: Vec<(usize, usize, f64)> = Vec::with_capacity(acoord.len() + n);
    let mut b = vec![0.0; m];
    for &(i, j, v, _) in &acoord {
        if let Some((row, sign)) = row_of[i] {
            trip.push((row, j, sign * v));
        }
    }
    for &(i, v, _) in &bcoord {
        if let Some((row, sign)) = row_of[i] {
            // s = −sign·(A x + b) … for sign = −1 (s = g): A' = −A, b' = b; for L- (sign = +1): b' = −b.
            b[row] += -sign * v;
        }
    }
    // Variable cones: s = −sign·x rows.
    let mut j = 0usize;
    for &(k, dim) in &vars {
        if k != CbfCone::Free {
            let sign = if k == CbfCone::Neg { 1.0 } else { -1.0 };
            for t in 0..dim {
                trip.push((m + t, j + t, sign));
            }
            b.extend(std::iter::repeat_n(0.0, dim));
            cones.push(match k {
                CbfCone::Zero => Cone::Zero(dim),
                CbfCone::Pos | CbfCone::Neg => Cone::Nonnegative(dim),
                _ => Cone::SecondOrder(dim),
            });
            m += dim;
        }
        j += dim;
    }
    let mut c = vec![0.0; n];
    for &(j, v) in &obj_a {
        c[j] += if maximise { -v } else { v };
    }
    let mut p = OwnedProblem::from_triplets(n, m, trip, c, b, cones);
    if let Some(d) = pdiag {
        let mut colptr = vec![0usize; n + 1];
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        for j in 0..n {
            if d[j] != 0.0 {
                rowval.push(j);
                nzval.push(d[j]);
            }
            colptr[j + 1] = rowval.len();
        }
        p.p = Some((colptr, rowval, nzval));
    }
    p.objective_offset = if maximise { -obj_b } else { obj_b };
    p.maximise = maximise;
    p.view().validate().map_err(|e| CbfError {
        line: 0,
        message: format!("problem refused: {e}"),
    })?;
    Ok(p)
}

/// Recognises the epigraph of a diagonal quadratic objective written by [`write`] (last
/// `CON` cone `QR`, last variable `t` free with cost 1 and used only in that cone's first
/// row, second row the constant 1, then one `√p_jj · x_j` per row) and turns it back into
/// `diag(P)`. Any other use of `QR` is refused.
#[allow(clippy::type_complexity)]
fn take_quadratic_epigraph(
    vars: &mut Vec<(CbfCone, usize)>,
    cons: &mut Vec<(CbfCone, usize)>,
    n: &mut usize,
    mc: &mut usize,
    obj_a: &mut Vec<(usize, f64)>,
    acoord: &mut Vec<(usize, usize, f64, usize)>,
    bcoord: &mut Vec<(usize, f64, usize)>,
) -> Result<Option<Vec<f64>>, CbfError> {
    let refuse = |what: &str| CbfError {
        line: 0,
        message: format!(
            "QR cone: {what} (QR is supported only as the epigraph of a diagonal quadratic objective, as `tools socp` writes it)"
        ),
    };
    let nqr = cons.iter().filter(|c| c.0 == CbfCone::QuadRot).count();
    if nqr == 0 {
        return Ok(None);
    }
    let Some(&(CbfCone::QuadRot, d)) = cons.last() else {
        return Err(refuse("not the last CON cone"));
    };
    if nqr > 1 {
        return Err(refuse("more than one"));
    }
    if *n == 0 || vars.last().map(|v| v.0) != Some(CbfCone::Free) {
        return Err(refuse("the last variable is not free"));
    }
    let (t, r0) = (*n - 1, *mc - d);
    let in_cone = |i: usize| i >= r0;
    let mut row_var: Vec<Option<(usize, f64)>> = vec![None; d];
    for &(i, j, v, line) in acoord.iter() {
        if in_cone(i) {
            let r = i - r0;
            let ok = row_var[r].is_none() && r != 1 && ((r == 0) == (j == t));
            if !ok || (r == 0 && v != 1.0) {
                return Err(CbfError {
                    line,
                    ..refuse("unexpected coefficient")
                });
            }
            row_var[r] = Some((j, v));
        } else if j == t {
            return Err(CbfError {
                line,
                ..refuse("the epigraph variable appears in another constraint")
            });
        }
    }
    let mut b1 = 0.0;
    for &(i, v, line) in bcoord.iter() {
        if in_cone(i) {
            if i - r0 != 1 {
                return Err(CbfError {
                    line,
                    ..refuse("constant outside the second row")
                });
            }
            b1 += v;
        }
    }
    if b1 != 1.0 {
        return Err(refuse("the second row is not the constant 1"));
    }
    if obj_a.iter().filter(|e| e.0 == t).map(|e| e.1).sum::<f64>() != 1.0 {
        return Err(refuse("the epigraph variable's cost is not 1"));
    }
    let mut diag = vec![0.0; t];
    for (r, rv) in row_var.iter().enumerate() {
        match (r, *rv) {
            (0, Some(_)) | (1, None) => {}
            (r, Some((j, a))) if r >= 2 && diag[j] == 0.0 && a != 0.0 => diag[j] = a * a,
            _ => return Err(refuse("a row is not one distinct variable")),
        }
    }
    acoord.retain(|e| !in_cone(e.0));
    bcoord.retain(|e| !in_cone(e.0));
    obj_a.retain(|e| e.0 != t);
    cons.pop();
    *mc = r0;
    if let Some(last) = vars.last_mut() {
        last.1 -= 1;
        if last.1 == 0 {
            vars.pop();
        }
    }
    *n = t;
    Ok(Some(diag))
}

/// Writes a problem in CBF (version 3).
///
/// CBF has no quadratic objective. A diagonal `P ≥ 0` (what guidance uses) is written
/// exactly as its epigraph: an extra free variable `t` with cost 1 and a last `QR` cone
/// `(t, 1, √p_jj·x_j …)`, i.e. `2t ≥ Σ p_jj x_j²`. [`parse`] turns that cone back into `P`.
/// Any other `P` is refused.
pub fn write(p: &ConicProblem<'_>) -> Result<String, String> {
    use std::fmt::Write as _;
    p.validate().map_err(|e| e.to_string())?;
    let (n, m) = (p.n(), p.m());
    // Diagonal P entries (j, p_jj), p_jj > 0.
    let mut quad: Vec<(usize, f64)> = Vec::new();
    if let Some(q) = &p.p {
        for j in 0..n {
            for k in q.colptr[j]..q.colptr[j + 1] {
                let v = q.nzval[k];
                if q.rowval[k] != j && v != 0.0 {
                    return Err("CBF output supports only a diagonal quadratic objective".into());
                }
                if v < 0.0 {
                    return Err("P has a negative diagonal entry".into());
                }
                if v > 0.0 {
                    quad.push((j, v));
                }
            }
        }
    }
    let epi = !quad.is_empty();
    let (nv, mq) = if epi {
        (n + 1, m + quad.len() + 2)
    } else {
        (n, m)
    };
    let mut o = String::new();
    let _ = writeln!(
        o,
        "# written by rlv tools socp: s = b - A x in K\nVER\n3\n\nOBJSENSE\nMIN\n\nVAR\n{nv} 1\nF {nv}\n"
    );
    let _ = writeln!(o, "CON\n{mq} {}", p.cones.len() + usize::from(epi));
    for c in p.cones {
        let _ = match *c {
            Cone::Zero(d) => writeln!(o, "L= {d}"),
            Cone::Nonnegative(d) => writeln!(o, "L+ {d}"),
            Cone::SecondOrder(d) => writeln!(o, "Q {d}"),
        };
    }
    if epi {
        let _ = writeln!(o, "QR {}", quad.len() + 2);
    }
    let nzc = p.c.iter().filter(|v| **v != 0.0).count() + usize::from(epi);
    let _ = writeln!(o, "\nOBJACOORD\n{nzc}");
    for (j, v) in p.c.iter().enumerate() {
        if *v != 0.0 {
            let _ = writeln!(o, "{j} {v:e}");
        }
    }
    if epi {
        let _ = writeln!(o, "{n} 1");
    }
    // Keep explicit zeros of A: they hold places in the sparsity pattern.
    let extra = if epi { quad.len() + 1 } else { 0 };
    let _ = writeln!(o, "\nACOORD\n{}", p.a.nnz() + extra);
    for j in 0..n {
        for k in p.a.colptr[j]..p.a.colptr[j + 1] {
            let _ = writeln!(o, "{} {j} {:e}", p.a.rowval[k], -p.a.nzval[k]);
        }
    }
    if epi {
        let _ = writeln!(o, "{m} {n} 1");
        for (r, &(j, v)) in quad.iter().enumerate() {
            let _ = writeln!(o, "{} {j} {:e}", m + 2 + r, v.sqrt());
        }
    }
    let nzb = p.b.iter().filter(|v| **v != 0.0).count() + usize::from(epi);
    let _ = writeln!(o, "\nBCOORD\n{nzb}");
    for (i, v) in p.b.iter().enumerate() {
        if *v != 0.0 {
            let _ = writeln!(o, "{i} {v:e}");
        }
    }
    if epi {
        let _ = writeln!(o, "{} 1", m + 1);
    }
    Ok(o)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const SMALL: &str = "# min x0 + x1 s.t. (1, x0, x1) in Q\nVER\n3\n\nOBJSENSE\nMIN\n\nVAR\n2 1\nF 2\n\nCON\n3 1\nQ 3\n\nOBJACOORD\n2\n0 1.0\n1 1\n\nACOORD\n2\n1 0 1.0\n2 1 1.0\n\nBCOORD\n1\n0 1.0\n";

    #[test]
    fn parses_small_socp() {
        let p = parse(SMALL).unwrap();
        assert_eq!((p.n, p.m), (2, 3));
        assert_eq!(p.cones, vec![Cone::SecondOrder(3)]);
        assert_eq!(p.b, vec![1.0, 0.0, 0.0]);
        assert_eq!(p.nzval, vec![-1.0, -1.0]);
    }

    #[test]
    fn write_then_parse_round_trips() {
        let p = parse(SMALL).unwrap();
        let text = write(&p.view()).unwrap();
        let q = parse(&text).unwrap();
        assert_eq!(p.colptr, q.colptr);
        assert_eq!(p.rowval, q.rowval);
        assert_eq!(p.nzval, q.nzval);
        assert_eq!(p.b, q.b);
        assert_eq!(p.c, q.c);
        assert_eq!(p.cones, q.cones);
    }

    #[test]
    fn diagonal_quadratic_objective_round_trips() {
        let mut p = parse(SMALL).unwrap();
        p.p = Some((vec![0, 0, 1], vec![1], vec![2.5]));
        let text = write(&p.view()).unwrap();
        assert!(text.contains("QR 3"), "{text}");
        let q = parse(&text).unwrap();
        assert_eq!((q.n, q.m), (p.n, p.m));
        assert_eq!(
            (&q.colptr, &q.rowval, &q.nzval),
            (&p.colptr, &p.rowval, &p.nzval)
        );
        assert_eq!((&q.b, &q.c, &q.cones), (&p.b, &p.c, &p.cones));
        let (pc, pr, pv) = q.p.clone().unwrap();
        assert_eq!((pc, pr), (vec![0, 0, 1], vec![1]));
        assert!((pv[0] - 2.5).abs() < 1e-15);
        // Off-diagonal P is refused; a QR cone used otherwise is refused by the reader.
        p.p = Some((vec![0, 0, 2], vec![0, 1], vec![1.0, 1.0]));
        assert!(write(&p.view()).unwrap_err().contains("diagonal"));
        assert!(text.ends_with("\n4 1\n"), "{text}");
        let bad = text.replace("\n4 1\n", "\n4 2\n");
        assert!(parse(&bad).unwrap_err().message.contains("constant 1"));
    }

    #[test]
    fn errors_carry_line_numbers() {
        let bad = SMALL.replace("2 1 1.0", "2 7 1.0");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.line, 24, "{e}");
        assert!(e.message.contains("variable index 7"), "{e}");
        let bad = SMALL.replace("Q 3", "QR 3");
        let e = parse(&bad).unwrap_err();
        assert!(e.message.contains("QR cone"), "{e}");
        let bad = SMALL.replace("3 1\nQ 3", "3 2\nQ 2\nQ 1");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.line, 15, "{e}");
        let bad = SMALL.replace("1 0 1.0", "1 0 abc");
        assert_eq!(parse(&bad).unwrap_err().line, 23);
        let bad = SMALL.replace("3 1\nQ 3", "4 1\nQ 3");
        assert!(parse(&bad).unwrap_err().message.contains("header says 4"));
        assert!(
            parse("VER\n3\nVAR\n1 1\nF 1\nACOORD\n1\n0 0 1\n")
                .unwrap_err()
                .message
                .contains("constraint index")
        );
        let e = parse("VER\n9\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(
            parse("VAR\n1 1\nF 1\n")
                .unwrap_err()
                .message
                .contains("VER")
        );
    }

    #[test]
    fn maps_negative_and_variable_cones() {
        // max x s.t. x - 2 <= 0 (L-), x in L+.  → min −x, x ≤ 2.
        let t = "VER\n3\nOBJSENSE\nMAX\nVAR\n1 1\nL+ 1\nCON\n1 1\nL- 1\nOBJACOORD\n1\n0 1\nOBJBCOORD\n0.5\nACOORD\n1\n0 0 1\nBCOORD\n1\n0 -2\n";
        let p = parse(t).unwrap();
        assert_eq!(p.cones, vec![Cone::Nonnegative(1), Cone::Nonnegative(1)]);
        assert_eq!(p.b, vec![2.0, 0.0]);
        assert_eq!(p.nzval, vec![1.0, -1.0]);
        assert_eq!(p.c, vec![-1.0]);
        assert_eq!(p.file_objective(-2.0), 2.5);
    }
}
