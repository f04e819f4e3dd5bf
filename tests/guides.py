#!/usr/bin/env python3
"""Runs every shell block of the guides as pasted, and checks the figures they quote.

Each page (README.md, docs/tutorial.md, docs/how-to/*.md) runs in a fresh
temporary folder that holds a copy of the repository's tracked files (the
folder a user works in after `git clone`), with `quadplan` on PATH, its
```sh blocks in order, each under `bash -euo pipefail`. A block fails the
test on a non-zero exit, on a quoted figure missing from its output, or when
it leaves a file outside `out/` (the one folder the guides write into).

An HTML comment just above a block, invisible on the rendered page, says what
the runner does with it:

    <!-- guide: skip display -->        not run; the reason is a word from SKIP_REASONS
    <!-- guide: fails -->               must exit non-zero
    <!-- guide: expect "clearance 0.483 m" -->   its output (stdout and stderr) holds this text

The pages size their long runs with shell variables (`${RUNS:-10}`) that they
document; the runner sets those in SIZES (or --sizes).

A table under `<!-- guide: table out/FILE -->` is checked row by row against
the table a block wrote into FILE, and `<!-- guide: expect-file out/FILE "text" -->`
checks a file a block wrote.

    python3 tests/guides.py --bin target/release [--only docs/how-to/report.md] [--keep] [--sizes "RUNS=2"]
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGES = ["README.md", "docs/tutorial.md", *sorted(f"docs/how-to/{p.name}" for p in (ROOT / "docs/how-to").glob("*.md"))]
# Why a block may be skipped: it needs something a test machine does not give it.
SKIP_REASONS = {
    "display": "opens the window",
    "browser": "serves the browser build (tests/web_test.py runs it in Chromium)",
    "slurm": "submits to a Slurm cluster (tests/slurm_single_node.sh runs the array job)",
    "build": "builds the program or the tests (the runner is given the built binary)",
    "python": "builds the Python package into a virtual environment (.ci/run does exactly this)",
    "reference": "runs another project's reference code, which the repository does not ship, in GNU Octave (by hand)",
}
# The sizes a page's long runs take here (the pages document the variables):
# the runs whose figures a page quotes keep the page's own size, so that the
# figures are checked; the two longest are cut.
SIZES = "SEEDS=10 SCENARIOS=50 SUITE_SEEDS=1"
FENCE = re.compile(r"^\s*```(\w*)\s*$")
MARK = re.compile(r"^\s*<!--\s*guide:\s*(.*?)\s*-->\s*$")


def items(page: Path):
    """Yields, in page order, ("block", line, language, text, marks) for each
    fenced block and ("table", line, rows, marks) for each table under a mark."""
    lines = page.read_text(encoding="utf-8").splitlines()
    marks, i = [], 0
    while i < len(lines):
        m = MARK.match(lines[i])
        if m:
            marks.append(m.group(1))
            i += 1
            continue
        f = FENCE.match(lines[i])
        if f and f.group(1):
            start, body = i + 1, []
            i += 1
            while i < len(lines) and not lines[i].lstrip().startswith("```"):
                body.append(lines[i])
                i += 1
            yield "block", start, f.group(1), textwrap.dedent("\n".join(body) + "\n"), marks
            marks = []
        elif lines[i].lstrip().startswith("|") and marks:
            start, rows = i + 1, []
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(lines[i])
                i += 1
            yield "table", start, rows, marks
            marks = []
            continue
        elif lines[i].strip():
            marks = []
        i += 1


def parse_marks(marks, where):
    """The block's skip reason (or None), whether it must fail, the texts its
    output must hold, and (file, text) pairs for the files it writes."""
    skip, fails, expect, expect_file = None, False, [], []
    for m in marks:
        word, _, rest = m.partition(" ")
        quoted = [q.replace('\\"', '"') for q in re.findall(r'"((?:[^"\\]|\\.)*)"', rest)]
        if word == "skip":
            if rest not in SKIP_REASONS:
                sys.exit(f"{where}: unknown skip reason {rest!r}; known: {', '.join(SKIP_REASONS)}")
            skip = rest
        elif word == "fails":
            fails = True
        elif word == "expect":
            expect += quoted
        elif word == "expect-file":
            name = rest.split()[0]
            expect_file += [(name, q) for q in quoted]
        else:
            sys.exit(f"{where}: unknown mark {m!r}")
    return skip, fails, expect, expect_file


def cells(row: str):
    return [c.strip() for c in row.strip().strip("|").split("|")]


def tables(text: str):
    """The Markdown tables of a file, as (header, rows) with cells split."""
    out, rows = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            rows.append(cells(line))
        elif rows:
            if len(rows) > 2:
                out.append((rows[0], rows[2:]))
            rows = []
    return out


def check_table(rows, marks, work: Path, where):
    """Each row of a table the page quotes agrees with the row of the file's
    table that starts with the same two cells: a page column is the file
    column whose header starts with the page's header, and a page cell is the
    file's cell or its first words (the file may add the paper's figure)."""
    names = [m.split()[1] for m in marks if m.startswith("table ")]
    if not names:
        return [f"{where}: a table mark needs a file: <!-- guide: table out/FILE -->"]
    path = work / names[0]
    if not path.is_file():
        return [f"{where}: the table comes from {names[0]}, which no block wrote"]
    head, body = cells(rows[0]), [cells(r) for r in rows[2:]]
    found = tables(path.read_text(encoding="utf-8"))
    problems = []
    for row in body:
        match = None
        for fhead, frows in found:
            cols = [next((k for k, h in enumerate(fhead) if h.startswith(ph)), None) for ph in head]
            if None in cols:
                continue
            match = next((fr for fr in frows if fr[cols[0]] == row[0] and fr[cols[1]] == row[1]), None)
            if match:
                break
        if match is None:
            problems.append(f"{where}: no row {row[:2]} in a table of {names[0]} with the columns {head}")
            continue
        for ph, c, k in zip(head, row, cols):
            fc = match[k]
            if not (fc == c or fc.startswith(c + " ")):
                problems.append(f"{where}: {row[0]} {row[1]} {ph!r}: the page says {c!r}, {names[0]} says {fc!r}")
    return problems


def copy_checkout(dest: Path):
    """Copies the tracked files (as they are in the working tree) into dest."""
    files = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True
    ).stdout.decode().split("\0")
    for name in filter(None, files):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def snapshot(folder: Path):
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def run_page(page: str, bin_dir: Path, keep: bool, sizes: dict) -> list:
    failures = []
    found = [b for b in items(ROOT / page) if b[0] == "table" or b[2] in ("sh", "bash")]
    work = Path(tempfile.mkdtemp(prefix="quadplan-guide-"))
    try:
        copy_checkout(work)
        before = snapshot(work)
        env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}", **sizes)
        for item in found:
            if item[0] == "table":
                _, line, rows, marks = item
                problems = check_table(rows, marks, work, f"{page}:{line}")
                print(f"  {'ok' if not problems else 'FAIL':4} {page}:{line} (table, {len(rows) - 2} rows)")
                failures += problems
                continue
            _, line, _, text, marks = item
            where = f"{page}:{line}"
            skip, fails, expect, expect_file = parse_marks(marks, where)
            if skip:
                print(f"  skip {where}: {SKIP_REASONS[skip]}")
                continue
            t0 = time.monotonic()
            p = subprocess.run(
                ["bash", "-euo", "pipefail", "-c", text],
                cwd=work, env=env, capture_output=True, text=True, timeout=900,
            )
            out = p.stdout + p.stderr
            took = time.monotonic() - t0
            ok = (p.returncode != 0) if fails else (p.returncode == 0)
            missing = [f"the page quotes {e!r}, not in the output" for e in expect if e not in out]
            for name, e in expect_file:
                f = work / name
                if not (f.is_file() and e in f.read_text(encoding="utf-8", errors="replace")):
                    missing.append(f"the page quotes {e!r}, not in {name}")
            status = "ok" if ok and not missing else "FAIL"
            print(f"  {status:4} {where} ({took:.1f} s, exit {p.returncode})")
            if not ok:
                want = "a non-zero exit" if fails else "exit 0"
                failures.append(f"{where}: wanted {want}, got {p.returncode}\n{text}\n--- output ---\n{out[-4000:]}")
            failures += [f"{where}: {m}\n--- output ---\n{out[-2000:]}" for m in missing]
        stray = sorted(f for f in snapshot(work) - before if not f.startswith("out/"))
        if stray:
            failures.append(f"{page}: left files outside out/: {', '.join(stray[:20])}")
    finally:
        if keep:
            print(f"  kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", type=Path, required=True, help="folder that holds the quadplan binary")
    ap.add_argument("--only", action="append", help="run only this page (repeatable)")
    ap.add_argument("--keep", action="store_true", help="keep each page's folder")
    ap.add_argument("--sizes", default=SIZES, help=f"VAR=N ... for the pages' long runs (default {SIZES!r})")
    args = ap.parse_args()
    bin_dir = args.bin.resolve()
    if not (bin_dir / "quadplan").is_file():
        sys.exit(f"no quadplan binary in {bin_dir}")
    pages = args.only or PAGES
    sizes = dict(a.split("=", 1) for a in args.sizes.split())
    failures, t0 = [], time.monotonic()
    for page in pages:
        print(page)
        failures += run_page(page, bin_dir, args.keep, sizes)
    print(f"{len(pages)} pages in {time.monotonic() - t0:.0f} s")
    if failures:
        print("\n\n".join(failures), file=sys.stderr)
        sys.exit(f"{len(failures)} guide failure(s)")


if __name__ == "__main__":
    main()
