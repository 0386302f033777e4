//! `tools target-profile`: the instructions a flight target executes, per function, per
//! part of the flight software and per guidance call, counted from QEMU's execution log.
//!
//! QEMU's user-mode emulators run the freestanding `xtarget` replay of a recorded flight
//! (`docs/xtarget.md`). With `-d in_asm,exec,nochain` QEMU logs every translation block (TB)
//! once when it translates it (`IN: symbol`, then one line per guest instruction) and every
//! execution of a block (`Trace 0: host [flags/pc/…] symbol`; `nochain` makes it log each
//! one). A block runs from its first instruction to its last, so the instructions executed
//! are the sum over executions of the block's length. `xtarget/profile.sh` runs the
//! Cortex-M7 build this way and feeds the log to this command through a pipe.
//!
//! Instructions are not cycles: QEMU is not cycle accurate, and a Cortex-M7's cycles per
//! instruction depend on its caches, memories and pipelines (dual issue, FPU latencies).
//! The counts are exact for the code that ran; the report converts them to time only at a
//! stated clock and one instruction per cycle, as a scale.
//!
//! A guidance call runs from the planner's entry (the first block of
//! `<… as fsw::traj::TrajectoryPlanner>::plan`) to the return into its caller (the first
//! block afterwards of the function whose block ran just before the entry); everything in
//! between is the call's, whatever crate it is in. Its SOCPs are the entries into
//! `<… as fsw::solver::ConicSolver>::solve`.

use std::collections::HashMap;
use std::io::BufRead;
use std::path::PathBuf;

use anyhow::Context;
use serde::Serialize;

/// Arguments of `tools target-profile`.
#[derive(clap::Args, Debug, Clone)]
pub struct TargetProfileArgs {
    /// QEMU log written with `-d in_asm,exec,nochain` (a file or a named pipe; `-` for
    /// standard input).
    #[arg(long, value_name = "FILE")]
    pub log: PathBuf,
    /// Stop after this many complete guidance calls (closing the log ends a QEMU writing
    /// into a pipe); 0 reads the whole log.
    #[arg(long, default_value_t = 0)]
    pub calls: usize,
    /// Functions listed in the human report.
    #[arg(long, default_value_t = 20)]
    pub top: usize,
    /// Clock for the time scale of the human report, MHz (an STM32H7's Cortex-M7: 480).
    #[arg(long = "clock-mhz", default_value_t = 480.0)]
    pub clock_mhz: f64,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Where a function belongs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// `fsw::solver`: the interior-point solver.
    Solver,
    /// `fsw::guidance` and `fsw::traj`: the SCvx planner, its discretisation and tables.
    Guidance,
    /// `libm`.
    Libm,
    /// `core`, `compiler_builtins`, `__aeabi_*` and `mem*` routines.
    Runtime,
    /// Everything else: the rest of the flight software and the replay harness.
    Flight,
}

impl Part {
    /// The part of a function, from its demangled name (`nalgebra`, `heapless` and the
    /// like count as flight software: the control law uses them too).
    pub fn of(name: &str) -> Part {
        let path = name.trim_start_matches('<');
        let starts = |p: &str| path.starts_with(p);
        if starts("fsw::solver") {
            Part::Solver
        } else if starts("fsw::guidance") || starts("fsw::traj") {
            Part::Guidance
        } else if starts("libm") {
            Part::Libm
        } else if starts("core::")
            || starts("compiler_builtins")
            || starts("__aeabi")
            || starts("mem")
        {
            Part::Runtime
        } else {
            Part::Flight
        }
    }
}

/// Demangles a Rust legacy symbol (`_ZN…E`: length-prefixed path components, `$…$`
/// escapes, a trailing `h` hash) into `a::b::c`; other names are returned as they are.
pub fn demangle(sym: &str) -> String {
    let Some(mut rest) = sym.strip_prefix("_ZN") else {
        return sym.to_string();
    };
    let mut parts: Vec<String> = Vec::new();
    while let Some(len_digits) = rest.find(|c: char| !c.is_ascii_digit()) {
        if len_digits == 0 {
            break;
        }
        let Ok(len) = rest[..len_digits].parse::<usize>() else {
            break;
        };
        let body = &rest[len_digits..];
        let Some(ident) = body.get(..len) else {
            break;
        };
        rest = &body[len..];
        let is_hash = ident.len() == 17
            && ident.starts_with('h')
            && ident[1..].chars().all(|c| c.is_ascii_hexdigit());
        if !is_hash {
            parts.push(unescape(ident));
        }
    }
    if parts.is_empty() {
        return sym.to_string();
    }
    parts.join("::")
}

fn unescape(ident: &str) -> String {
    let ident = ident
        .strip_prefix('_')
        .filter(|s| s.starts_with('$'))
        .unwrap_or(ident);
    let mut out = String::with_capacity(ident.len());
    let mut s = ident;
    while !s.is_empty() {
        if let Some(r) = s.strip_prefix("..") {
            out.push_str("::");
            s = r;
        } else if s.starts_with('$') {
            let Some(end) = s[1..].find('$') else {
                out.push_str(s);
                break;
            };
            let code = &s[1..=end];
            match code {
                "LT" => out.push('<'),
                "GT" => out.push('>'),
                "C" => out.push(','),
                "RF" => out.push('&'),
                "BP" => out.push('*'),
                "LP" => out.push('('),
                "RP" => out.push(')'),
                "SP" => out.push('@'),
                _ => match code
                    .strip_prefix('u')
                    .and_then(|h| u32::from_str_radix(h, 16).ok())
                    .and_then(char::from_u32)
                {
                    Some(c) => out.push(c),
                    None => out.push_str(&s[..end + 2]),
                },
            }
            s = &s[end + 2..];
        } else {
            let c = s.chars().next().unwrap_or(' ');
            out.push(c);
            s = &s[c.len_utf8()..];
        }
    }
    out
}

/// Instructions of one function.
#[derive(Clone, Debug, Serialize)]
pub struct FunctionCount {
    /// Demangled name (`?` for blocks QEMU logged without a symbol).
    pub name: String,
    /// Part of the flight software.
    pub part: Part,
    /// Instructions executed.
    pub instructions: u64,
    /// Entries (executions of the function's first block).
    pub entries: u64,
}

/// One guidance call.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CallCount {
    /// Instructions of the whole call (planner, solver, `libm`, runtime).
    pub instructions: u64,
    /// Of which in `fsw::solver`.
    pub solver_instructions: u64,
    /// SOCPs solved (entries into the solver).
    pub socps: u64,
    /// Instructions of the solver's setup (ordering and symbolic factorisation: functions
    /// `order::*`, `build_symbolic`, `permute_pattern`, `ldl::etree`, `ldl::row_counts`,
    /// `ldl::row_pattern`, `compose_maps`), which runs when the pattern changes.
    pub setup_instructions: u64,
}

/// The report.
#[derive(Clone, Debug, Serialize)]
pub struct TargetProfile {
    /// Instructions executed in all.
    pub instructions: u64,
    /// Instructions per part.
    pub by_part: Vec<(Part, u64)>,
    /// Every function, most instructions first.
    pub functions: Vec<FunctionCount>,
    /// The complete guidance calls, in order.
    pub calls: Vec<CallCount>,
    /// Block executions whose translation the log did not show (0 in a complete log).
    pub untranslated_executions: u64,
}

#[derive(Clone, Copy)]
struct Block {
    len: u32,
    func: u32,
}

#[derive(Default)]
struct Counter {
    /// Translated blocks: guest pc → length and function.
    blocks: HashMap<u32, Block>,
    /// Execution counts per block pc.
    execs: HashMap<u32, u64>,
    names: Vec<String>,
    parts: Vec<Part>,
    entry_pc: Vec<Option<u32>>,
    by_name: HashMap<String, u32>,
    untranslated: u64,
    plan_fn: Option<u32>,
    solve_fn: Option<u32>,
    /// The call being counted, and the function it returns into.
    call: Option<(CallCount, u32)>,
    calls: Vec<CallCount>,
    /// Function of the last executed block.
    last_fn: Option<u32>,
    setup_fns: Vec<bool>,
}

impl Counter {
    fn function(&mut self, sym: &str) -> u32 {
        if let Some(&f) = self.by_name.get(sym) {
            return f;
        }
        let name = if sym.is_empty() {
            "?".to_string()
        } else {
            demangle(sym)
        };
        let f = self.names.len() as u32;
        let part = Part::of(&name);
        if name.ends_with("as fsw::traj::TrajectoryPlanner>::plan") {
            self.plan_fn = Some(f);
        }
        if name.ends_with("as fsw::solver::ConicSolver>::solve") && part == Part::Solver {
            self.solve_fn = Some(f);
        }
        let setup = part == Part::Solver
            && [
                "::order::",
                "::build_symbolic",
                "::permute_pattern",
                "::ldl::etree",
                "::ldl::row_counts",
                "::ldl::row_pattern",
                "::compose_maps",
            ]
            .iter()
            .any(|p| name.contains(p));
        self.setup_fns.push(setup);
        self.names.push(name);
        self.parts.push(part);
        self.entry_pc.push(None);
        self.by_name.insert(sym.to_string(), f);
        f
    }

    /// One execution of the block at `pc`.
    fn exec(&mut self, pc: u32) {
        let Some(&b) = self.blocks.get(&pc) else {
            self.untranslated += 1;
            return;
        };
        *self.execs.entry(pc).or_insert(0) += 1;
        let f = b.func as usize;
        // A function's first executed block is its entry.
        let entry = *self.entry_pc[f].get_or_insert(pc);
        let is_entry = entry == pc;
        let caller = self.last_fn.replace(b.func);
        if is_entry && self.plan_fn == Some(b.func) && self.call.is_none() {
            if let Some(caller) = caller {
                self.call = Some((CallCount::default(), caller));
            }
        }
        match self.call.as_mut() {
            Some((_, caller)) if *caller == b.func => {
                if let Some((done, _)) = self.call.take() {
                    self.calls.push(done);
                }
            }
            Some((call, _)) => {
                call.instructions += u64::from(b.len);
                if self.parts[f] == Part::Solver {
                    call.solver_instructions += u64::from(b.len);
                }
                if self.setup_fns[f] {
                    call.setup_instructions += u64::from(b.len);
                }
                if is_entry && self.solve_fn == Some(b.func) {
                    call.socps += 1;
                }
            }
            None => {}
        }
    }

    fn report(self) -> TargetProfile {
        let mut per_fn: Vec<(u64, u64)> = vec![(0, 0); self.names.len()];
        for (pc, &n) in &self.execs {
            if let Some(b) = self.blocks.get(pc) {
                let f = b.func as usize;
                per_fn[f].0 += n * u64::from(b.len);
                if self.entry_pc[f] == Some(*pc) {
                    per_fn[f].1 += n;
                }
            }
        }
        let mut functions: Vec<FunctionCount> = per_fn
            .iter()
            .enumerate()
            .filter(|(_, c)| c.0 > 0)
            .map(|(f, &(instructions, entries))| FunctionCount {
                name: self.names[f].clone(),
                part: self.parts[f],
                instructions,
                entries,
            })
            .collect();
        functions.sort_by(|a, b| {
            b.instructions
                .cmp(&a.instructions)
                .then(a.name.cmp(&b.name))
        });
        let mut by_part: HashMap<Part, u64> = HashMap::new();
        for f in &functions {
            *by_part.entry(f.part).or_insert(0) += f.instructions;
        }
        let mut by_part: Vec<(Part, u64)> = by_part.into_iter().collect();
        by_part.sort();
        TargetProfile {
            instructions: functions.iter().map(|f| f.instructions).sum(),
            by_part,
            functions,
            calls: self.calls,
            untranslated_executions: self.untranslated,
        }
    }
}

/// Hex number at the start of `s` (`0x` optional).
fn hex(s: &str) -> Option<u32> {
    let s = s.trim_start_matches("0x");
    let end = s.find(|c: char| !c.is_ascii_hexdigit()).unwrap_or(s.len());
    u32::from_str_radix(s.get(..end)?, 16).ok()
}

/// Counts a QEMU `-d in_asm,exec,nochain` log, stopping after `max_calls` complete guidance
/// calls (0: the whole log). Lines that are neither a translation nor an execution are
/// skipped (QEMU logs other items too); a translation or an execution line that does not
/// parse is an error naming its line.
pub fn count(log: impl BufRead, max_calls: usize) -> anyhow::Result<TargetProfile> {
    let mut c = Counter::default();
    // The translation being read: its symbol, first pc and length.
    let mut tb: Option<(String, Option<u32>, u32)> = None;
    for (i, line) in log.lines().enumerate() {
        let line = line.with_context(|| format!("log line {}", i + 1))?;
        if let Some(rest) = line.strip_prefix("Trace ") {
            let bad = || anyhow::anyhow!("log line {}: unreadable execution `{line}`", i + 1);
            let open = rest.find('[').ok_or_else(bad)?;
            let close = rest[open..].find(']').ok_or_else(bad)? + open;
            let pc = rest[open + 1..close]
                .split('/')
                .nth(1)
                .and_then(hex)
                .ok_or_else(bad)?;
            c.exec(pc);
            if max_calls > 0 && c.calls.len() >= max_calls {
                break;
            }
        } else if let Some(sym) = line.strip_prefix("IN:") {
            tb = Some((sym.trim().to_string(), None, 0));
        } else if let Some((_, first, len)) = tb.as_mut() {
            if line.starts_with("0x") {
                let pc = hex(&line).ok_or_else(|| {
                    anyhow::anyhow!("log line {}: unreadable instruction `{line}`", i + 1)
                })?;
                first.get_or_insert(pc);
                *len += 1;
            } else if let Some((sym, Some(pc), len)) = tb.take() {
                let func = c.function(&sym);
                c.blocks.insert(pc, Block { len, func });
            }
        }
    }
    Ok(c.report())
}

/// Runs the command.
pub fn run(args: &TargetProfileArgs) -> anyhow::Result<()> {
    let report = if args.log.as_os_str() == "-" {
        count(std::io::stdin().lock(), args.calls)?
    } else {
        let file = std::fs::File::open(&args.log)
            .with_context(|| format!("cannot open {}", args.log.display()))?;
        count(std::io::BufReader::with_capacity(1 << 20, file), args.calls)
            .with_context(|| args.log.display().to_string())?
    };
    if report.instructions == 0 {
        anyhow::bail!(
            "{}: no executed instructions ({} block executions without a translation): QEMU \
             must run with -d in_asm,exec,nochain and list each block's instructions as \
             `0x… :` lines (a QEMU built without its disassembler prints `OBJD-T` lines)",
            args.log.display(),
            report.untranslated_executions
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    let total = report.instructions as f64;
    let ms = |n: u64| n as f64 / (args.clock_mhz * 1e3);
    println!(
        "{:.1} M instructions executed ({} block executions without a translation)",
        total / 1e6,
        report.untranslated_executions
    );
    for (part, n) in &report.by_part {
        println!(
            "  {:<9} {:>10.1} M  {:>5.1} %",
            format!("{part:?}").to_lowercase(),
            *n as f64 / 1e6,
            100.0 * *n as f64 / total
        );
    }
    println!(
        "guidance calls (time scale: one instruction per cycle at {} MHz)",
        args.clock_mhz
    );
    println!("  call  SOCPs  M instr  solver M  setup M  solver M/SOCP  ms at 1 IPC");
    for (k, cl) in report.calls.iter().enumerate() {
        let per = if cl.socps > 0 {
            format!(
                "{:>13.1}",
                cl.solver_instructions as f64 / cl.socps as f64 / 1e6
            )
        } else {
            format!("{:>13}", "-")
        };
        println!(
            "  {:>4}  {:>5}  {:>7.1}  {:>8.1}  {:>7.1}  {per}  {:>11.1}",
            k + 1,
            cl.socps,
            cl.instructions as f64 / 1e6,
            cl.solver_instructions as f64 / 1e6,
            cl.setup_instructions as f64 / 1e6,
            ms(cl.instructions)
        );
    }
    println!("top functions");
    for f in report.functions.iter().take(args.top) {
        println!(
            "  {:>8.1} M  {:>5.1} %  {:>9} entries  {}",
            f.instructions as f64 / 1e6,
            100.0 * f.instructions as f64 / total,
            f.entries,
            f.name
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demangles_legacy_rust_symbols() {
        assert_eq!(
            demangle("_ZN3fsw6solver3ipm3ldl15factor_in_place17ha0a15190f703001dE"),
            "fsw::solver::ipm::ldl::factor_in_place"
        );
        assert_eq!(
            demangle(
                "_ZN74_$LT$fsw..guidance..scvx..Scvx$u20$as$u20$fsw..traj..TrajectoryPlanner$GT$4plan17h3d02159b7cdda2e9E"
            ),
            "<fsw::guidance::scvx::Scvx as fsw::traj::TrajectoryPlanner>::plan"
        );
        assert_eq!(demangle("__aeabi_memcpy8"), "__aeabi_memcpy8");
        assert_eq!(Part::of("__aeabi_memcpy8"), Part::Runtime);
        assert_eq!(
            Part::of("<fsw::guidance::scvx::Scvx as fsw::traj::TrajectoryPlanner>::plan"),
            Part::Guidance
        );
        assert_eq!(Part::of("fsw::exec::Executive::step"), Part::Flight);
    }

    const PLAN: &str = "_ZN74_$LT$fsw..guidance..scvx..Scvx$u20$as$u20$fsw..traj..TrajectoryPlanner$GT$4plan17h3d02159b7cdda2e9E";
    const SOLVE: &str = "_ZN85_$LT$fsw..solver..ipm..IpmSolver$LT$_$C$_$GT$$u20$as$u20$fsw..solver..ConicSolver$GT$5solve17h17e6eaaac3615a19E";
    const FACTOR: &str = "_ZN3fsw6solver3ipm3ldl15factor_in_place17ha0a15190f703001dE";
    const ORDER: &str = "_ZN3fsw6solver3ipm5order10min_degree17h44be91482aa15effE";
    const STEP: &str = "_ZN3fsw4exec8Executive4step17h0000000000000000E";
    const NORM: &str = "_ZN3fsw5state3vec4norm17hb01e00737ba97330E";

    fn tb(pc: u32, sym: &str, len: u32) -> String {
        let mut s = format!("----------------\nIN: {sym}\n");
        for k in 0..len {
            s += &format!("0x{:08x}:  4668       mov      r0, sp\n", pc + 2 * k);
        }
        s + "\n"
    }

    fn ex(pc: u32, sym: &str) -> String {
        format!("Trace 0: 0x7f99e74000c0 [00800480/{pc:08x}/00000000/00000200] {sym}\n")
    }

    /// A flight step, then two guidance calls of two and one SOCPs (the first with the
    /// solver's setup), each ended by the executive.
    fn log() -> String {
        let mut s = String::new();
        s += &tb(0x100, STEP, 5);
        s += &ex(0x100, STEP);
        s += &tb(0x200, PLAN, 4);
        s += &ex(0x200, PLAN);
        s += &tb(0x300, SOLVE, 3);
        s += &ex(0x300, SOLVE);
        s += &tb(0x400, ORDER, 10);
        s += &ex(0x400, ORDER);
        s += &tb(0x500, FACTOR, 7);
        for _ in 0..3 {
            s += &ex(0x500, FACTOR);
        }
        // A flight-software function the planner calls is part of the call.
        s += &tb(0x600, NORM, 6);
        s += &ex(0x600, NORM);
        // A second block of the solve (not its entry) and a second SOCP.
        s += &tb(0x310, SOLVE, 2);
        s += &ex(0x310, SOLVE);
        s += &ex(0x300, SOLVE);
        s += &ex(0x500, FACTOR);
        s += &ex(0x100, STEP);
        // Second call: plan's entry again, one SOCP.
        s += &ex(0x200, PLAN);
        s += &ex(0x300, SOLVE);
        s += &ex(0x500, FACTOR);
        s += "some other QEMU line\n";
        s += &ex(0x100, STEP);
        s
    }

    #[test]
    fn counts_instructions_per_function_and_guidance_call() {
        let r = count(log().as_bytes(), 0).unwrap();
        assert_eq!(r.untranslated_executions, 0);
        // 3 steps of 5, 2 plans of 4, 3 solve entries of 3 and one block of 2, one order
        // of 10, 5 factor blocks of 7, one norm of 6.
        assert_eq!(r.instructions, 15 + 8 + 9 + 2 + 10 + 35 + 6);
        assert_eq!(r.calls.len(), 2);
        let (a, b) = (&r.calls[0], &r.calls[1]);
        assert_eq!(a.socps, 2);
        assert_eq!(a.instructions, 4 + 3 + 10 + 21 + 6 + 2 + 3 + 7);
        assert_eq!(a.solver_instructions, a.instructions - 4 - 6);
        assert_eq!(a.setup_instructions, 10);
        assert_eq!(
            (b.socps, b.instructions, b.setup_instructions),
            (1, 4 + 3 + 7, 0)
        );
        let factor = r
            .functions
            .iter()
            .find(|f| f.name == "fsw::solver::ipm::ldl::factor_in_place")
            .unwrap();
        assert_eq!((factor.instructions, factor.entries), (35, 5));
        assert_eq!(r.functions[0].name, factor.name);
        let solve = r
            .functions
            .iter()
            .find(|f| f.name.ends_with(">::solve"))
            .unwrap();
        assert_eq!((solve.instructions, solve.entries), (11, 3));
        let part = |p: Part| r.by_part.iter().find(|x| x.0 == p).map_or(0, |x| x.1);
        assert_eq!(part(Part::Flight), 15 + 6);
        assert_eq!(part(Part::Guidance), 8);
        assert_eq!(part(Part::Solver), 9 + 2 + 10 + 35);
    }

    #[test]
    fn stops_after_the_requested_calls_and_names_bad_lines() {
        let r = count(log().as_bytes(), 1).unwrap();
        assert_eq!(r.calls.len(), 1);
        // Counting stopped at the executive's block that ended the first call.
        assert_eq!(r.instructions, 5 + 4 + 3 + 10 + 21 + 6 + 2 + 3 + 7 + 5);
        let bad = format!("{}Trace 0: 0x7f [00800480]\n", tb(0x100, STEP, 1));
        let e = count(bad.as_bytes(), 0).unwrap_err().to_string();
        assert!(
            e.contains("log line 5") && e.contains("unreadable execution"),
            "{e}"
        );
        // An execution of a block never translated is counted apart, not guessed.
        let r = count(ex(0x900, STEP).as_bytes(), 0).unwrap();
        assert_eq!((r.instructions, r.untranslated_executions), (0, 1));
    }
}
