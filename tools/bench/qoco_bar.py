#!/usr/bin/env python3
"""Measures issue 9's speed bar on our own guidance SOCPs: qoco_custom (QOCOGEN's generated,
fixed-structure C solver, the source of the "3x faster than Clarabel" figure) and QOCO against
Clarabel (solver-internal times; the embedded solver optionally through its profiling
example), on the problems that `tools socp --dump-guidance` writes.

Not part of the test suite or CI (it needs packages from PyPI and a C compiler). Usage, from
the repository root (docs/solver.md, "The speed bar measured on our SOCPs"):

    python3 -m venv /tmp/qvenv
    /tmp/qvenv/bin/pip install qoco==0.3.2 qocogen==0.1.9 clarabel==0.11.1 numpy scipy
    cargo build --release -p tools --example cbf_to_json
    ./target/release/tools socp --dump-guidance /tmp/gdump --nodes 30,50
    for f in /tmp/gdump/*.cbf; do
        ./target/release/examples/cbf_to_json "$f" "/tmp/gdump/$(basename "$f" .cbf).json"
    done
    cargo build --release -p tools --example ipm_profile
    /tmp/qvenv/bin/python tools/bench/qoco_bar.py /tmp/gdump/guidance_k*.json \
        --reps 10 --embedded target/release/examples/ipm_profile

Options: --reps N (repetitions per solver, minimum and median reported; default 20),
--embedded target/release/examples/ipm_profile (also time the embedded solver on the CBF file
next to each JSON, whose CPU time per solve `ipm_profile` reports; the three solvers then run
alternately, --rounds times, default 3, and the best is kept, so a drifting machine load
hits them alike),
--custom (also generate, compile and time qoco_custom; minutes per problem at K = 50),
--cflags "..." (compiler flags for qoco_custom; default "-O3", add -march=native to match
QOCOGEN's own CMake build), --json (one JSON object per problem on stdout).

Every solver runs at Clarabel's default tolerances (1e-8 gap and feasibility; QOCO's abstol
and reltol set to 1e-8), and each objective is compared with Clarabel's.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy import sparse


def load(path):
    """Reads the JSON that `cbf_to_json` writes (solver form Ax + s = b, s in K)."""
    with open(path) as f:
        d = json.load(f)
    n, m = d["n"], d["m"]
    cp, rv, nz = d["a"]
    a = sparse.csc_matrix((nz, rv, cp), shape=(m, n))
    p = None
    if d["p"] is not None:
        pcp, prv, pnz = d["p"]
        p = sparse.csc_matrix((pnz, prv, pcp), shape=(n, n))
    cones = [(k, int(dim)) for k, dim in d["cones"]]
    return dict(
        n=n, m=m, a=a, p=p, c=np.array(d["c"]), b=np.array(d["b"]), cones=cones
    )


def qoco_form(pr):
    """Splits the rows into equalities (zero cone), then the nonnegative rows, then the
    second-order cones in their order (QOCO's G must list the orthant first)."""
    rows = {"z": [], "l": [], "q": []}
    qdims = []
    r = 0
    for kind, dim in pr["cones"]:
        rows[kind].extend(range(r, r + dim))
        if kind == "q":
            qdims.append(dim)
        r += dim
    if r != pr["m"]:
        raise ValueError(f"cone dimensions add up to {r}, not m = {pr['m']}")
    a = pr["a"].tocsr()
    eq, gl, gq = rows["z"], rows["l"], rows["q"]
    g_rows = gl + gq
    return dict(
        n=pr["n"],
        m=len(g_rows),
        p=len(eq),
        P=None if pr["p"] is None else sparse.triu(pr["p"], format="csc"),
        c=pr["c"],
        A=a[eq].tocsc() if eq else None,
        b=pr["b"][eq] if eq else None,
        G=a[g_rows].tocsc() if g_rows else None,
        h=pr["b"][g_rows] if g_rows else None,
        l=len(gl),
        nsoc=len(qdims),
        q=np.array(qdims, dtype=np.int32),
    )


def time_clarabel(pr, reps):
    import clarabel

    cones = []
    for kind, dim in pr["cones"]:
        cones.append(
            clarabel.ZeroConeT(dim)
            if kind == "z"
            else clarabel.NonnegativeConeT(dim)
            if kind == "l"
            else clarabel.SecondOrderConeT(dim)
        )
    p = pr["p"] if pr["p"] is not None else sparse.csc_matrix((pr["n"], pr["n"]))
    p = sparse.triu(p, format="csc")
    times, sol = [], None
    for _ in range(reps):
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        solver = clarabel.DefaultSolver(p, pr["c"], pr["a"], pr["b"], cones, settings)
        sol = solver.solve()
        times.append(sol.solve_time)
    return dict(status=str(sol.status), obj=sol.obj_val, iters=sol.iterations, times=times)


def time_qoco(q, reps):
    import qoco

    times, res = [], None
    for _ in range(reps):
        s = qoco.QOCO()
        s.setup(
            q["n"], q["m"], q["p"], q["P"], q["c"], q["A"], q["b"], q["G"], q["h"],
            q["l"], q["nsoc"], q["q"], verbose=False, abstol=1e-8, reltol=1e-8,
        )
        res = s.solve()
        times.append(res.solve_time_sec)
    return dict(status=str(res.status), obj=res.obj, iters=res.iters, times=times)


RUNTEST = r"""
#include <stdio.h>
#include <time.h>
#include "qoco_custom.h"
int main(void) {
    static Workspace work;
    int reps = %d;
    FILE *out = fopen("times.txt", "w");
    for (int i = 0; i < reps; ++i) {
        set_default_settings(&work);
        work.settings.verbose = 0;
        work.settings.abstol = 1e-8;
        work.settings.reltol = 1e-8;
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        load_data(&work);
        qoco_custom_solve(&work);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        fprintf(out, "%%.9e\n", (t1.tv_sec - t0.tv_sec) + (t1.tv_nsec - t0.tv_nsec) / 1e9);
    }
    fclose(out);
    printf("%%d %%.17g %%d\n", (int)work.sol.status, work.sol.obj, (int)work.sol.iters);
    return 0;
}
"""


def time_custom(q, reps, cflags):
    import qocogen

    tmp = tempfile.mkdtemp(prefix="qoco_custom_")
    try:
        t0 = time.time()
        qocogen.generate_solver(
            q["n"], q["m"], q["p"], q["P"], q["c"], q["A"], q["b"], q["G"], q["h"],
            q["l"], q["nsoc"], q["q"], output_dir=tmp, name="qoco_custom",
        )
        gen_s = time.time() - t0
        d = os.path.join(tmp, "qoco_custom")
        with open(os.path.join(d, "bench.c"), "w") as f:
            f.write(RUNTEST % reps)
        srcs = ["bench.c", "qoco_custom.c", "cone.c", "utils.c", "ldl.c", "kkt.c"]
        t0 = time.time()
        subprocess.run(
            ["gcc", *cflags.split(), "-o", "bench", *srcs, "-lm"],
            cwd=d, check=True,
        )
        cc_s = time.time() - t0
        # Code and static data of the benchmark binary (the workspace is a static struct).
        sz = subprocess.run(["size", "bench"], cwd=d, check=True, capture_output=True, text=True)
        text_b, data_b, bss_b = (int(v) for v in sz.stdout.splitlines()[1].split()[:3])
        out = subprocess.run(["./bench"], cwd=d, check=True, capture_output=True, text=True)
        code, obj, iters = out.stdout.split()
        # `enum qoco_custom_solve_status` of the generated utils.h.
        names = ["UNSOLVED", "SOLVED", "SOLVED_INACCURATE", "NUMERICAL_ERROR", "MAX_ITER"]
        status = "QOCO_CUSTOM_" + (names[int(code)] if int(code) < len(names) else code)
        with open(os.path.join(d, "times.txt")) as f:
            times = [float(v) for v in f.read().split()]
        return dict(
            status=status, obj=float(obj), iters=int(iters), times=times,
            codegen_s=gen_s, compile_s=cc_s, text_bytes=text_b, static_bytes=data_b + bss_b,
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def time_embedded(exe, json_path, reps):
    """The embedded solver through `tools/examples/ipm_profile` on the CBF file next to the
    JSON (same stem): its CPU time per solve, mean over `reps` solves."""
    cbf = os.path.splitext(json_path)[0] + ".cbf"
    out = subprocess.run([exe, cbf, str(reps)], check=True, capture_output=True, text=True)
    m = re.search(r"\(([0-9.]+) ms on the CPU\), ([0-9]+) iterations", out.stdout)
    if m is None:
        raise RuntimeError(f"unexpected ipm_profile output for {cbf}: {out.stdout[:200]}")
    return float(m.group(1)), int(m.group(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--custom", action="store_true")
    ap.add_argument("--cflags", default="-O3")
    ap.add_argument("--json", action="store_true")
    ap.add_argument(
        "--embedded",
        metavar="IPM_PROFILE",
        help="path of the built `ipm_profile` example: also time the embedded solver on the "
        "CBF file next to each JSON, alternating with the other solvers (--rounds times)",
    )
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    if args.reps < 1:
        sys.exit("--reps must be at least 1")
    for path in args.files:
        pr = load(path)
        q = qoco_form(pr)
        row = {"file": os.path.basename(path), "n": pr["n"], "m": pr["m"]}
        if args.rounds < 1:
            sys.exit("--rounds must be at least 1")
        emb = []
        for _ in range(args.rounds):
            cl = time_clarabel(pr, args.reps)
            qo = time_qoco(q, args.reps)
            if "clarabel" in row:
                row["clarabel"]["times"] += cl["times"]
                row["qoco"]["times"] += qo["times"]
            else:
                row["clarabel"], row["qoco"] = cl, qo
            if args.embedded:
                emb.append(time_embedded(args.embedded, path, args.reps))
        if emb:
            ms = min(e[0] for e in emb)
            row["embedded"] = dict(
                cpu_ms=ms,
                iters=emb[0][1],
                speedup_vs_clarabel=1e3 * min(row["clarabel"]["times"]) / ms,
            )
        if args.custom:
            row["qoco_custom"] = time_custom(q, args.reps, args.cflags)
        ref = row["clarabel"]
        tref = min(ref["times"])
        for name in ("clarabel", "qoco", "qoco_custom"):
            r = row.get(name)
            if r is None:
                continue
            r["min_ms"] = 1e3 * min(r["times"])
            r["median_ms"] = 1e3 * statistics.median(r["times"])
            r["speedup_vs_clarabel"] = tref / min(r["times"])
            r["obj_rel_diff"] = abs(r["obj"] - ref["obj"]) / max(abs(ref["obj"]), 1e-12)
            del r["times"]
        if args.json:
            print(json.dumps(row))
        else:
            print(f"{row['file']} (n {row['n']}, m {row['m']})")
            for name in ("clarabel", "qoco", "qoco_custom"):
                r = row.get(name)
                if r is None:
                    continue
                extra = ""
                if "codegen_s" in r:
                    extra = (
                        f", codegen {r['codegen_s']:.0f} s, compile {r['compile_s']:.0f} s,"
                        f" code {r['text_bytes'] / 1024:.0f} KiB,"
                        f" static data {r['static_bytes'] / 1024:.0f} KiB"
                    )
                print(
                    f"  {name:12} {r['status']:>10} {r['iters']:3d} it  min {r['min_ms']:8.3f} ms"
                    f"  median {r['median_ms']:8.3f} ms  x{r['speedup_vs_clarabel']:.2f}"
                    f"  obj diff {r['obj_rel_diff']:.1e}{extra}"
                )
            if "embedded" in row:
                e = row["embedded"]
                print(
                    f"  {'embedded':12} {'':>10} {e['iters']:3d} it  CPU {e['cpu_ms']:8.3f} ms"
                    f" (best of {args.rounds} means)  x{e['speedup_vs_clarabel']:.2f}"
                )
        sys.stdout.flush()


if __name__ == "__main__":
    main()
