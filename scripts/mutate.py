#!/usr/bin/python3
"""Mutation testing of the safety code: each mutant is one small change to one line, and some test must fail on it.

  scripts/mutate.py [--sample K] [--seed S] [--file F]... [--match KEY]... [--list] [--jobs N] [--out DIR]
                    [--in-place BUILD_DIR | --work DIR [--keep]]

The safety code is the supervisor (mode logic), the command limiter, the RX checks, the E2E check and the TX guard
(TARGETS below, each with the test programs that hold it). Operators, one per mutant, on code only (comments, string
and character literals and preprocessor lines are left alone):
  relational   <  <=  >  >=  ==  !=   each to its neighbour (< to <=, <= to <, ..., == to !=, != to ==)
  logical      && to ||, || to &&
  arithmetic   binary + to -, - to +, * to / (spaced operators only: never a pointer, a sign or a template)
  constant     an integer literal n to n + 1; true to false, false to true
  condition    if (c) to if (!(c)): the condition removed as a guard
By default the sources are copied (git ls-files, working-tree contents) into a scratch folder with its own Release
build, so the checkout is never modified. --in-place BUILD_DIR (what ./scripts/test.sh uses, with the release stage's
build/) mutates the checkout's file itself and rebuilds only the test programs in that tree: no second build. The
original text is saved to out/mutation/.restore/ before each mutation, restored after it and on SIGINT/SIGTERM, and
a run that finds a saved text left by a killed run restores it before anything else. The unmutated build must pass
every test program first. For each mutant: write the
mutated file, rebuild the test programs (ninja), run them (a time limit per program; a time-out counts as killed),
restore the file. A mutant that does not compile is stillborn and not counted.

A surviving mutant fails the run unless tests/mutation/explained.txt lists it (file, line, operator, original text
-> mutated text, then ' # ' and the reason it cannot be told apart: an equivalent mutant). --sample K picks K
mutants deterministically (--seed) from the full list: what ./scripts/test.sh runs as its `mutation` stage.
Results: DIR/mutants.csv (one row per mutant) and DIR/summary.md (score per file: killed / (killed + survived)).
Exit 0 when every counted mutant was killed or explained, 1 otherwise, 2 on a usage or set-up error.
"""

import argparse
import csv
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# file -> the test programs whose tests hold it (they are built and run for each of its mutants).
TARGETS = {
    "firmware/core/src/supervisor.cpp": ["latctl_controller_unit_tests", "latctl_controller_closed_loop_tests"],
    "firmware/core/src/command_limiter.cpp": ["latctl_controller_unit_tests", "latctl_limits_golden_core_tests",
                                              "latctl_controller_closed_loop_tests"],
    "firmware/app/src/rx_checks.cpp": ["app_rx_checks_test", "app_fw_cycle_test"],
    "dbc/include/latctl/dbc/e2e.hpp": ["dbc_codec_test", "app_rx_checks_test", "app_fw_cycle_test",
                                       "app_tx_guard_test"],
    "firmware/app/src/tx_guard.cpp": ["app_tx_guard_test", "app_fw_cycle_test"],
}
PER_PROGRAM_TIMEOUT_S = 120

RELATIONAL = [("<=", "<"), (">=", ">"), ("==", "!="), ("!=", "=="), ("<", "<="), (">", ">=")]


def code_mask(line):
    """The line with comments, string and char literals blanked (same length), so operators are found in code only."""
    out, i, n = [], 0, len(line)
    while i < n:
        c = line[i]
        if line.startswith("//", i):
            out.append(" " * (n - i))
            break
        if c in "\"'":
            q, j = c, i + 1
            while j < n and line[j] != q:
                j += 2 if line[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


def mutants_of(path, text):
    """Every mutant of one file: (line number, column, operator, original, replacement)."""
    result = []
    in_block_comment = False
    for ln, line in enumerate(text.split("\n"), 1):
        stripped = line.strip()
        if in_block_comment:
            if "*/" in line:
                in_block_comment = False
            continue
        if stripped.startswith("/*"):
            in_block_comment = "*/" not in stripped
            continue
        if stripped.startswith("#") or stripped.startswith("static_assert") or not stripped:
            continue
        code = code_mask(line)
        taken = set()
        # Relational: longest operators first; skip <<, >>, ->, <=> and template brackets (a '<' followed by a
        # type-like token and a matching '>' on the line is a template argument list, not a comparison).
        for op, rep in RELATIONAL:
            for m in re.finditer(re.escape(op), code):
                s, e = m.start(), m.end()
                if any(k in taken for k in range(s, e)):
                    continue
                before = code[s - 1] if s > 0 else " "
                after = code[e] if e < len(code) else " "
                if op in ("<", ">") and (before in "<>-=" or after in "<>="):
                    continue
                if op in ("<=", ">=") and (before in "<>" or after == ">"):
                    continue
                if op in ("<", ">") and not (before == " " and after == " "):
                    continue  # spaced comparisons only: templates (std::array<T, N>) are never spaced
                taken.update(range(s, e))
                result.append((ln, s, "relational", op, rep))
        for op, rep in (("&&", "||"), ("||", "&&")):
            for m in re.finditer(re.escape(op), code):
                result.append((ln, m.start(), "logical", op, rep))
        for op, rep in ((" + ", " - "), (" - ", " + "), (" * ", " / ")):
            for m in re.finditer(re.escape(op), code):
                s = m.start()
                prev = code[:s].rstrip()
                if not prev or prev[-1] in "(,=?:{[!&|<>+-*/%" or prev.endswith("return"):
                    continue  # a unary sign, not a binary operator
                result.append((ln, s, "arithmetic", op, rep))
        for m in re.finditer(r"(?<![\w.])(\d+)(?:[uU]|[uU]?[lL]{1,2}|[lL]{1,2}[uU])?(?![\w.'])", code):
            if code[m.end(1):m.end(1) + 1] in ("e", "E", "x", "X"):
                continue
            result.append((ln, m.start(1), "constant", m.group(1), str(int(m.group(1)) + 1)))
        for word, rep in (("true", "false"), ("false", "true")):
            for m in re.finditer(r"\b%s\b" % word, code):
                result.append((ln, m.start(), "constant", word, rep))
        for m in re.finditer(r"\bif \(", code):
            s = m.end() - 1
            depth, j = 0, s
            while j < len(code):
                depth += code[j] == "("
                depth -= code[j] == ")"
                if depth == 0:
                    break
                j += 1
            if j < len(code):
                cond = line[s + 1:j]
                result.append((ln, s, "condition", "(" + cond + ")", "(!(" + cond + "))"))
    return result


def apply(text, mutant):
    ln, col, _, orig, rep = mutant
    lines = text.split("\n")
    line = lines[ln - 1]
    assert line[col:col + len(orig)] == orig, (ln, col, orig, line)
    lines[ln - 1] = line[:col] + rep + line[col + len(orig):]
    return "\n".join(lines)


def key(path, mutant):
    ln, col, op, orig, rep = mutant
    return f"{path}:{ln}:{col} {op} {orig.strip()} -> {rep.strip()}"


def load_explained(path):
    explained = {}
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            for n, line in enumerate(f, 1):
                line = line.rstrip("\n")
                if not line.strip() or line.lstrip().startswith("#"):
                    continue
                k, sep, why = line.partition(" # ")
                if not sep or not why.strip():
                    sys.exit(f"mutate: {path}:{n}: an entry is 'FILE:LINE:COL OP ORIG -> NEW # reason', got: {line}")
                explained[k.strip()] = why.strip()
    return explained


def run(cmd, cwd, timeout=None):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def build(bdir, programs, jobs):
    return run(["ninja", "-C", bdir, f"-j{jobs}", *programs], cwd=bdir)


def tests_pass(bdir, programs):
    """True if every program passes; a time-out counts as a failure (the mutant made a test hang)."""
    for p in programs:
        try:
            r = run([os.path.join(bdir, "bin", p), "--gtest_brief=1"], cwd=bdir, timeout=PER_PROGRAM_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            return False, f"{p}: time-out"
        if r.returncode != 0:
            failed = [l for l in r.stdout.splitlines() if "[  FAILED  ]" in l]
            return False, f"{p}: {failed[0] if failed else 'exit ' + str(r.returncode)}"
    return True, ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", type=int, help="run K mutants chosen with --seed (default: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--file", action="append", help="only this target file (repeatable)")
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    ap.add_argument("--match", action="append", help="only mutants whose FILE:LINE:COL key contains this (repeatable)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "mutation"))
    ap.add_argument("--work", help="scratch folder (default: a temporary one; reused if it holds a build)")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder")
    ap.add_argument("--in-place", metavar="BUILD_DIR", help="mutate the checkout and rebuild in this build tree")
    args = ap.parse_args()
    if args.in_place and args.work:
        print("mutate: --in-place and --work exclude each other", file=sys.stderr)
        return 2
    journal = os.path.join(ROOT, "out", "mutation", ".restore")
    restore_leftovers(journal)

    files = args.file or list(TARGETS)
    for f in files:
        if f not in TARGETS:
            print(f"mutate: --file {f}: not a target (one of {', '.join(TARGETS)})", file=sys.stderr)
            return 2
    sources = {f: open(os.path.join(ROOT, f), encoding="utf-8").read() for f in files}
    everything = [(f, m) for f in files for m in mutants_of(f, sources[f])]
    if args.match:
        everything = [(f, m) for f, m in everything if any(x in key(f, m) for x in args.match)]
    chosen = everything
    if args.sample is not None:
        if args.sample < 1:
            print("mutate: --sample must be >= 1", file=sys.stderr)
            return 2
        chosen = random.Random(args.seed).sample(everything, min(args.sample, len(everything)))
        chosen.sort(key=lambda fm: (files.index(fm[0]), fm[1][0], fm[1][1]))
    if args.list:
        for f, m in chosen:
            print(key(f, m))
        print(f"{len(chosen)} of {len(everything)} mutants", file=sys.stderr)
        return 0
    explained = load_explained(os.path.join(ROOT, "tests", "mutation", "explained.txt"))

    t0 = time.monotonic()
    if args.in_place:
        work, src = None, ROOT
        bdir = os.path.abspath(args.in_place)
        if not os.path.exists(os.path.join(bdir, "build.ninja")):
            print(f"mutate: --in-place {args.in_place}: no build.ninja there (configure and build it first)",
                  file=sys.stderr)
            return 2
    else:
        # The scratch tree: the tracked files as they are in the working tree, and a Release build of the programs.
        work = args.work or tempfile.mkdtemp(prefix="latctl-mutate-")
        src = os.path.join(work, "src")
        bdir = os.path.join(work, "build")
        copy_tree(src)
    programs = sorted({p for f in files for p in TARGETS[f]})
    if not os.path.exists(os.path.join(bdir, "build.ninja")):
        r = run(["cmake", "-S", src, "-B", bdir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                 "-DLATCTL_BUILD_BENCH=OFF", "-DLATCTL_TEST_LAYERS=core;dbc;app"], cwd=work)
        if r.returncode != 0:
            print(f"mutate: configuring the scratch build failed:\n{r.stdout[-3000:]}{r.stderr[-3000:]}", file=sys.stderr)
            return 2
    return campaign(args, files, sources, everything, chosen, explained, work, src, bdir, programs, journal, t0)


def restore_leftovers(journal):
    """Puts back any original text a killed --in-place run left in the journal."""
    if not os.path.isdir(journal):
        return
    for dirpath, _, names in os.walk(journal):
        for name in names:
            saved = os.path.join(dirpath, name)
            rel = os.path.relpath(saved, journal)
            shutil.copyfile(saved, os.path.join(ROOT, rel))
            os.remove(saved)
            print(f"mutate: restored {rel} from {saved} (left by a run that was killed)", file=sys.stderr)
    shutil.rmtree(journal, ignore_errors=True)


def copy_tree(src):
    listed = run(["git", "ls-files", "-z"], cwd=ROOT)
    if listed.returncode != 0:
        sys.exit(f"mutate: git ls-files failed in {ROOT}: {listed.stderr}")
    for rel in filter(None, listed.stdout.split("\0")):
        s, d = os.path.join(ROOT, rel), os.path.join(src, rel)
        if os.path.isfile(s) and not os.path.islink(s):
            os.makedirs(os.path.dirname(d), exist_ok=True)
            if not os.path.exists(d) or open(s, "rb").read() != open(d, "rb").read():
                shutil.copy2(s, d)


def campaign(args, files, sources, everything, chosen, explained, work, src, bdir, programs, journal, t0):
    r = build(bdir, programs, args.jobs)
    if r.returncode != 0:
        print(f"mutate: the unmutated scratch build failed:\n{r.stdout[-3000:]}", file=sys.stderr)
        return 2
    ok, why = tests_pass(bdir, programs)
    if not ok:
        print(f"mutate: the unmutated tests fail ({why}): fix them first", file=sys.stderr)
        return 2
    setup_s = time.monotonic() - t0
    print(f"mutate: {len(chosen)} of {len(everything)} mutants in {len(files)} files; scratch build and baseline "
          f"in {setup_s:.0f} s ({work or 'in place, ' + bdir})", flush=True)

    def on_signal(signo, _frame):
        raise KeyboardInterrupt(f"signal {signo}")

    signal.signal(signal.SIGTERM, on_signal)
    rows = []
    try:
        for i, (f, m) in enumerate(chosen, 1):
            path = os.path.join(src, f)
            mutated = apply(sources[f], m)
            if args.in_place:
                saved = os.path.join(journal, f)
                os.makedirs(os.path.dirname(saved), exist_ok=True)
                with open(saved, "w", encoding="utf-8") as out:
                    out.write(sources[f])
            with open(path, "w", encoding="utf-8") as out:
                out.write(mutated)
            t = time.monotonic()
            try:
                b = build(bdir, TARGETS[f], args.jobs)
                if b.returncode != 0:
                    status, detail = "stillborn", "does not compile"
                else:
                    ok, detail = tests_pass(bdir, TARGETS[f])
                    status = "survived" if ok else "killed"
                    if ok and key(f, m) in explained:
                        status, detail = "explained", explained[key(f, m)]
            finally:
                with open(path, "w", encoding="utf-8") as out:
                    out.write(sources[f])
                if args.in_place:
                    os.remove(os.path.join(journal, f))
            rows.append({"file": f, "line": m[0], "column": m[1], "operator": m[2], "original": m[3].strip(),
                         "mutated": m[4].strip(), "status": status, "detail": detail,
                         "seconds": round(time.monotonic() - t, 1)})
            print(f"  [{i}/{len(chosen)}] {status:9} {key(f, m)}  {detail}", flush=True)
    finally:
        # Leave the scratch build matching the sources for a later --work run.
        build(bdir, programs, args.jobs)
        if args.in_place:
            shutil.rmtree(journal, ignore_errors=True)
        elif not args.keep and not args.work:
            shutil.rmtree(work, ignore_errors=True)

    os.makedirs(args.out, exist_ok=True)
    tmp_csv = os.path.join(args.out, f".mutants.csv.{os.getpid()}")
    with open(tmp_csv, "w", newline="", encoding="utf-8") as out:
        w = csv.DictWriter(out, fieldnames=list(rows[0]) if rows else ["file"])
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp_csv, os.path.join(args.out, "mutants.csv"))
    lines = ["| file | mutants | killed | explained | survived | stillborn | score |", "|---|---:|---:|---:|---:|---:|---:|"]
    total = {"killed": 0, "explained": 0, "survived": 0, "stillborn": 0}
    for f in files:
        c = {s: sum(1 for r in rows if r["file"] == f and r["status"] == s) for s in total}
        for s in total:
            total[s] += c[s]
        counted = c["killed"] + c["survived"] + c["explained"]
        score = f"{(c['killed'] + c['explained']) / counted:.3f}" if counted else "-"
        lines.append(f"| {f} | {sum(c.values())} | {c['killed']} | {c['explained']} | {c['survived']} | "
                     f"{c['stillborn']} | {score} |")
    counted = total["killed"] + total["survived"] + total["explained"]
    lines.append(f"| all | {len(rows)} | {total['killed']} | {total['explained']} | {total['survived']} | "
                 f"{total['stillborn']} | {(total['killed'] + total['explained']) / counted if counted else 0:.3f} |")
    survivors = [r for r in rows if r["status"] == "survived"]
    lines += ["", f"{len(chosen)} of {len(everything)} mutants (seed {args.seed})" if args.sample else
              f"all {len(everything)} mutants", f"{time.monotonic() - t0:.0f} s in all, setup {setup_s:.0f} s", ""]
    if survivors:
        lines.append("Survivors (no test fails on them):")
        lines += [f"- `{r['file']}:{r['line']}` {r['operator']}: `{r['original']}` -> `{r['mutated']}`" for r in survivors]
    tmp_md = os.path.join(args.out, f".summary.md.{os.getpid()}")
    with open(tmp_md, "w", encoding="utf-8") as out:
        out.write("\n".join(lines) + "\n")
    os.replace(tmp_md, os.path.join(args.out, "summary.md"))
    print("\n".join(lines))
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())
