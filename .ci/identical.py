#!/usr/bin/env python3
"""Check that a refactor changed no output: run every shipped study (shrunk exactly as
the test suite shrinks it, from the SHIPPED table in tests/common/shipped.rs) with two
binaries, and compare the folders file by file.

    python3 .ci/identical.py run BIN OUT          # run every shipped study with BIN into OUT
    python3 .ci/identical.py diff OUT_A OUT_B     # compare two such runs; exit 1 on a difference

What may differ between two runs of the same code is masked before comparing: the
commit, the creation time, wall-clock durations and rates (JSON keys, CSV columns and
text), the thread team's mode counts, the folder paths, and the order of rows in the
stores that parallel jobs append to (depositions.csv, samples.csv: compared as sets).
report.html is built from the folder's other files and is not compared. Everything else
(every number, every CSV row, every SVG element) must be equal byte for byte; checked on
two runs of one binary, which compare equal. Not part of .ci/run: it needs a binary built from the base commit.
"""
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Fields that record when, where and by which commit a run happened, not what it computed.
MASKS = [
    (re.compile(rb'"commit":\s*"[^"]*"'), b'"commit": "*"'),
    (re.compile(rb'"created_utc":\s*"[^"]*"'), b'"created_utc": "*"'),
    (re.compile(rb'"(\w*wall\w*|\w*elapsed\w*|seconds|\w*duration\w*|\w*_per_s)":\s*[0-9.eE+-]+'), rb'"\1": *'),
    # The thread team's choice of mode follows the machine's load (results are the same bits).
    (re.compile(rb'"(shared_jobs|solo_jobs|switches)":\s*[0-9]+'), rb'"\1": *'),
    (re.compile(rb'\b(in|took|after) [0-9.]+ ?(s|ms|min)\b'), rb'\1 <t>'),
    (re.compile(rb'[0-9.eE+-]+ (impacts|particle-steps|runs|samples|packings)/s'), rb'<r> \1/s'),
    (re.compile(rb'\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ'), b'<time>'),
    (re.compile(rb'[0-9a-f]{40}(-dirty)?'), b'<sha>'),
]


def shipped():
    """The (file, overrides) pairs of tests/common/shipped.rs."""
    text = open(os.path.join(ROOT, "tests/common/shipped.rs")).read()
    table = text[text.index("pub const SHIPPED"):]
    table = table[: table.index("\n];")]
    table = re.sub(r"//[^\n]*", "", table)
    out = []
    for m in re.finditer(r'\(\s*"([^"]+\.toml)",\s*&\[(.*?)\]\s*,?\s*\)', table, re.S):
        sets = [json.loads('"' + s + '"') for s in re.findall(r'"((?:[^"\\]|\\.)*)"', m.group(2))]
        out.append((m.group(1), sets))
    return out


def run(binary, out):
    """Run every shipped study with `binary` into `out/<study>`, in a copy of the repository's data."""
    os.makedirs(out, exist_ok=True)
    sandbox = os.path.join(out, "_sandbox")
    shutil.rmtree(sandbox, ignore_errors=True)
    for sub in ["studies", "data", "benches/pack"]:
        shutil.copytree(os.path.join(ROOT, sub), os.path.join(sandbox, sub))
    failed = 0
    for study, sets in shipped():
        name = study[: -len(".toml")]
        dest = os.path.abspath(os.path.join(out, name))
        shutil.rmtree(dest, ignore_errors=True)
        args = [binary, "run", f"studies/{study}", "--quiet", "--output", dest]
        for s in sets:
            args += ["--set", s]
        r = subprocess.run(args, cwd=sandbox, capture_output=True)
        print(f"{name}: exit {r.returncode}", flush=True)
        failed += r.returncode != 0
    return failed


# CSV columns that hold wall-clock time, masked value by value.
TIME_COLUMN = re.compile(r"wall|elapsed|seconds|duration|_per_s$")
# Stores appended in the order parallel jobs finish: compared as sets of rows.
STORES = {"depositions.csv", "samples.csv"}
# Built from the folder's other files (src/report/page.rs), plus wall times: not compared.
DERIVED = {"report.html"}


def masked_csv(data, name):
    lines = data.split(b"\n")
    head = next((i for i, l in enumerate(lines) if l and not l.startswith(b"#")), None)
    if head is None:
        return data
    cols = [i for i, c in enumerate(lines[head].decode().split(",")) if TIME_COLUMN.search(c)]
    rows = []
    for l in lines[head + 1:]:
        cells = l.split(b",")
        for i in cols:
            if i < len(cells):
                cells[i] = b"*"
        rows.append(b",".join(cells))
    if name in STORES:
        rows.sort()
    return b"\n".join(lines[: head + 1] + rows)


def masked(path, folder):
    data = open(path, "rb").read()
    if path.endswith(".csv"):
        data = masked_csv(data, os.path.basename(path))
    data = data.replace(os.path.abspath(folder).encode(), b"<folder>")
    for pattern, repl in MASKS:
        data = pattern.sub(repl, data)
    return data


def diff(a, b):
    """Compare two run folders; print each differing or missing file."""
    bad = 0
    studies = sorted(d for d in os.listdir(a) if not d.startswith("_"))
    for study in studies:
        fa, fb = os.path.join(a, study), os.path.join(b, study)
        names = set()
        for root_dir in (fa, fb):
            for d, _, files in os.walk(root_dir):
                names |= {os.path.relpath(os.path.join(d, f), root_dir) for f in files}
        for n in sorted(names):
            if os.path.basename(n) in DERIVED:
                continue
            pa, pb = os.path.join(fa, n), os.path.join(fb, n)
            if not (os.path.exists(pa) and os.path.exists(pb)):
                print(f"{study}/{n}: only in {'first' if os.path.exists(pa) else 'second'}")
                bad += 1
            elif masked(pa, fa) != masked(pb, fb):
                la, lb = masked(pa, fa).splitlines(), masked(pb, fb).splitlines()
                first = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
                print(f"{study}/{n}: differs from line {first + 1}")
                if os.environ.get("SHOW"):
                    for side in (la, lb):
                        print("   ", side[first][:300] if first < len(side) else "<end>")
                bad += 1
    print(f"{len(studies)} studies compared, {bad} files differ")
    return bad


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "run":
        sys.exit(1 if run(os.path.abspath(sys.argv[2]), sys.argv[3]) else 0)
    if len(sys.argv) == 4 and sys.argv[1] == "diff":
        sys.exit(1 if diff(sys.argv[2], sys.argv[3]) else 0)
    print(__doc__)
    sys.exit(2)
