#!/usr/bin/env python3
"""docs/json.md's keys against the documents the program prints: every key of `run --json`'s
document (on the simulated bench, and the document of a fit that failed) is in docs/json.md,
in its example or named in its text, and every key the example shows is one the document has.
A new key the reference does not show, or a documented one that is gone, fails here. Run by
ctest: check_json_docs.py GYROCAL DOCS/json.md WORKDIR."""
import json
import os
import re
import shutil
import subprocess
import sys

gyrocal, doc_path, work = sys.argv[1], sys.argv[2], sys.argv[3]
doc = open(doc_path, encoding="utf-8").read()
problems = []


def example_of(text):
    """The first ```json block, its elisions (…) taken out so that it parses."""
    m = re.search(r"```json\n(.*?)\n```", text, re.S)
    if not m:
        return None
    body = m.group(1)
    body = re.sub(r"\[\[…[^\]]*…\]\]", "[]", body)  # [[…12 × 12…]]
    body = re.sub(r"\[…\]", "[]", body)
    body = re.sub(r"\{…\}", "{}", body)
    body = re.sub(r",\s*…", "", body)  # [1, 2, …] and {"a": 1, …}
    return json.loads(body)


def paths(value, prefix=""):
    """Every key path of a document ('a.b', 'steps[].id'), and each path's value kinds."""
    out = {}
    if isinstance(value, dict):
        for k, v in value.items():
            p = f"{prefix}.{k}" if prefix else k
            out.setdefault(p, set()).add(type(v).__name__)
            for q, kinds in paths(v, p).items():
                out.setdefault(q, set()).update(kinds)
    elif isinstance(value, list):
        for v in value:
            for q, kinds in paths(v, prefix + "[]").items():
                out.setdefault(q, set()).update(kinds)
    return out


def run(*args):
    out = subprocess.run([gyrocal, *args], capture_output=True, text=True)
    try:
        return json.loads(out.stdout)
    except json.JSONDecodeError as e:
        problems.append(f"gyrocal {' '.join(args)}: not one JSON document ({e})")
        return {}


try:
    example = example_of(doc)
except json.JSONDecodeError as e:
    example, problems = None, [f"{doc_path}: the example does not parse once its … are out: {e}"]
if example is None and not problems:
    problems.append(f"{doc_path}: no ```json example")
documented = paths(example or {})
# The example elides repeats ("std": {"alpha_rad": {…}}): a key is shown where the example shows
# it under a key of the same name (alpha_rad.xy under any alpha_rad).
def tail(p, n=2):
    return ".".join(p.replace("[]", "").split(".")[-n:])
shown_tails = {tail(p) for p in documented}
# The names the text gives: `a.b`, `{x, y}` lists, quoted keys in the text.
prose = re.sub(r"```.*?```", "", doc, flags=re.S)
named = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", " ".join(re.findall(r"`([^`]+)`", prose))))

session = os.path.join(work, "json-docs-session")
shutil.rmtree(session, ignore_errors=True)  # a new session each time
documents = {
    "run --json (sim)": run("run", "--session", session, "--source", "sim,seed=3", "--json"),
    "fit --json (a session that is not there)": run(
        "fit", "--session", os.path.join(work, "no-such-session"), "--json"),
}
seen = {}
for what, document in documents.items():
    found = paths(document)
    for p, kinds in found.items():
        seen.setdefault(p, set()).update(kinds)
        leaf = p.rsplit(".", 1)[-1].replace("[]", "")
        if p not in documented and tail(p) not in shown_tails and leaf not in named:
            problems.append(f"{doc_path}: {what} has `{p}`, which the reference does not name")
for p in sorted(documented):
    parent = p.rsplit(".", 1)[0] if "." in p else ""
    # A key under an object the documents print as null (not fitted, no temperature) cannot be
    # seen here; every other documented key must be.
    if p not in seen and (not parent or "dict" in seen.get(parent, set())):
        problems.append(f"{doc_path}: the example shows `{p}`, which no document has")
for p in problems:
    print(p)
print(f"{len(seen)} key paths checked against {len(documented)} in the example, "
      f"{len(problems)} problems")
sys.exit(1 if problems else 0)
