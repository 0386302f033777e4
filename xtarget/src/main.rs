//! # rlv cross-target check (`xtarget`)
//!
//! Replays a bus trace recorded on the host (`sil fly --set sim.capture=true` writes
//! `trace.bin`) through the flight software, with the embedded SOCP solver, and checks that
//! every downlink byte equals the recording (`fsw::replay`). Built for a flight target
//! (`thumbv7em-none-eabihf`, `riscv32imac-unknown-none-elf`) it is a freestanding program
//! with no runtime but two Linux system calls (`write`, `exit_group`), so it runs under QEMU's
//! user-mode emulator (`qemu-arm`, `qemu-riscv32`); built for the host it is an ordinary
//! program. Every build prints the same one-line summary (`fsw::replay::ReplaySummary`):
//! equal lines on the host and the targets show that the flight code computes bit-identical
//! results on them.
//!
//! The trace is embedded at build time: `RLV_TRACE=path/to/trace.bin cargo build -p
//! xtarget --release --target riscv32imac-unknown-none-elf`. For a Cortex-M7 with its
//! double-precision FPU, build `thumbv7em-none-eabihf` with `RUSTFLAGS="-C
//! target-cpu=cortex-m7"` (the default build leaves doubles to software). `xtarget/run.sh` does the
//! whole check (`docs/xtarget.md`). Exit status: 0 identical, 1 a difference (printed with
//! its step and byte), 2 no or a malformed trace.
#![cfg_attr(target_os = "none", no_std, no_main)]
#![cfg_attr(not(target_os = "none"), forbid(unsafe_code))]

use core::fmt::Write;

use fsw::FlightSoftware;
use fsw::exec::NullCounter;
use fsw::guidance::scvx::Scvx;
use fsw::replay::{Trace, TraceSolver, replay};
use fsw::solver::IpmSolver;

/// The trace, embedded by `build.rs` from `RLV_TRACE` (empty when unset).
static TRACE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/trace.bin"));

/// The embedded solver with the workspace `sil` gives it (`sil::fly_cmd::EmbeddedSolver`:
/// K = 64 plus 10 %). The size does not change the results, only what fits.
type Solver = IpmSolver<104_600, 66_100>;

/// The target's name in progress lines.
const TARGET: &str = if cfg!(target_arch = "arm") {
    "thumbv7em"
} else if cfg!(target_arch = "riscv32") {
    "riscv32imac"
} else {
    "host"
};

/// Replays the embedded trace; writes the summary or the error to `out` and a progress line
/// every 10 s of flight to `err`; returns the exit status.
fn check(out: &mut dyn Write, err: &mut dyn Write) -> i32 {
    if TRACE.is_empty() {
        let _ = writeln!(
            out,
            "xtarget: no trace embedded (build with RLV_TRACE=path/to/trace.bin)"
        );
        return 2;
    }
    let trace = match Trace::parse(TRACE) {
        Ok(t) => t,
        Err(e) => {
            let _ = writeln!(out, "xtarget: {e}");
            return 2;
        }
    };
    if trace.solver() != TraceSolver::Embedded {
        let _ = writeln!(
            out,
            "xtarget: the trace was flown with Clarabel, which does not build for the targets"
        );
        return 2;
    }
    let mut fsw = FlightSoftware::new(Scvx::new(*trace.settings()), Solver::new());
    let mut progress = |sum: &fsw::replay::ReplaySummary| {
        let _ = writeln!(
            err,
            "xtarget {TARGET}: t = {} s replayed, {} downlink bytes identical",
            sum.last_us / 1_000_000,
            sum.down_bytes
        );
    };
    match replay(&trace, &mut fsw, None, &mut NullCounter, &mut progress) {
        Ok(sum) => {
            let _ = writeln!(out, "{sum}");
            0
        }
        Err(e) => {
            let _ = writeln!(out, "xtarget: {e}");
            1
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    /// Standard output (`false`) or standard error (`true`) as a `core::fmt::Write`.
    struct Std(bool);
    impl Write for Std {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            use std::io::Write as _;
            let r = if self.0 {
                std::io::stderr().write_all(s.as_bytes())
            } else {
                std::io::stdout().write_all(s.as_bytes())
            };
            r.map_err(|_| core::fmt::Error)
        }
    }
    // The flight software holds the planner and the solver workspace (about 2 MB): a big
    // stack, as `sil` uses.
    let status = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(|| check(&mut Std(false), &mut Std(true)))
        .ok()
        .and_then(|h| h.join().ok())
        .unwrap_or(101);
    std::process::ExitCode::from(status as u8)
}

/// The freestanding runtime: Linux system calls of the user-mode emulator.
#[cfg(target_os = "none")]
mod rt {
    /// Linux `write(2)` to file descriptor `fd`.
    fn write(fd: usize, bytes: &[u8]) {
        let mut rest = bytes;
        while !rest.is_empty() {
            let n = sys::call3(sys::WRITE, fd, rest.as_ptr() as usize, rest.len());
            if n <= 0 {
                return;
            }
            rest = rest.get(n as usize..).unwrap_or(&[]);
        }
    }

    /// Linux `exit_group(2)`.
    fn exit(status: i32) -> ! {
        loop {
            // `exit_group` does not return; if it did, ask again.
            sys::call3(sys::EXIT_GROUP, status as usize, 0, 0);
        }
    }

    /// A file descriptor as a `core::fmt::Write` (1: stdout, 2: stderr).
    struct Fd(usize);
    impl core::fmt::Write for Fd {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            write(self.0, s.as_bytes());
            Ok(())
        }
    }

    /// Entered from `_start` with the stack the emulator set up.
    #[unsafe(no_mangle)]
    extern "C" fn xtarget_main() -> ! {
        exit(super::check(&mut Fd(1), &mut Fd(2)))
    }

    #[panic_handler]
    fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
        use core::fmt::Write as _;
        let _ = writeln!(Fd(1), "xtarget: panic: {info}");
        exit(101)
    }

    #[cfg(target_arch = "riscv32")]
    mod sys {
        pub const WRITE: usize = 64;
        pub const EXIT_GROUP: usize = 94;
        core::arch::global_asm!(
            ".section .text._start, \"ax\"",
            ".global _start",
            "_start:",
            "  andi sp, sp, -16",
            "  call xtarget_main",
        );
        pub fn call3(n: usize, a0: usize, a1: usize, a2: usize) -> isize {
            let ret: isize;
            // SAFETY: a Linux system call with plain integer arguments; `write` only reads
            // the buffer the caller passes with its length.
            unsafe {
                core::arch::asm!("ecall", inlateout("a0") a0 as isize => ret,
                    in("a1") a1, in("a2") a2, in("a7") n, options(nostack));
            }
            ret
        }
    }

    #[cfg(target_arch = "arm")]
    mod sys {
        pub const WRITE: usize = 4;
        pub const EXIT_GROUP: usize = 248;
        core::arch::global_asm!(
            ".section .text._start, \"ax\"",
            ".global _start",
            ".thumb_func",
            "_start:",
            "  mov r0, sp",
            "  bic r0, r0, #7",
            "  mov sp, r0",
            "  bl xtarget_main",
        );
        pub fn call3(n: usize, a0: usize, a1: usize, a2: usize) -> isize {
            let ret: isize;
            // SAFETY: as above (EABI: number in r7, `svc 0`). r7 is the Thumb frame pointer,
            // which inline asm may not name: it is saved around the call.
            unsafe {
                core::arch::asm!("push {{r7}}", "mov r7, r3", "svc 0", "pop {{r7}}",
                    inlateout("r0") a0 as isize => ret, in("r1") a1, in("r2") a2, in("r3") n);
            }
            ret
        }
    }
}
