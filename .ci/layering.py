#!/usr/bin/env python3
"""Fails when a crate of the workspace depends on one it must not.

A library crate depends on no workspace crate. The task crate (`screwdriver`) depends on the
libraries only; the harness (`screwdriver-lab`) on the task crate and the libraries. The root
facade (`dexterous`) may depend on any of them; no crate depends on the facade, and the task
crate never on the harness. See docs/ARCHITECTURE.md."""
import json
import subprocess
import sys

TASK_CRATE = "screwdriver"
HARNESS = "screwdriver-lab"
FACADE = "dexterous"

meta = json.loads(subprocess.check_output(
    ["cargo", "metadata", "--format-version", "1", "--no-deps", "--offline"]))
members = {p["name"] for p in meta["packages"]}
bad = []
for package in meta["packages"]:
    if package["name"] == FACADE:
        continue
    if package["name"] in (TASK_CRATE, HARNESS):
        allowed = members - {FACADE, HARNESS} if package["name"] == TASK_CRATE else members - {FACADE}
        bad.extend(f'{package["name"]} -> {d["name"]}' for d in package["dependencies"]
                   if d["name"] in members and d["name"] not in allowed)
        continue
    for dep in package["dependencies"]:
        if dep["name"] in members:
            bad.append(f'{package["name"]} -> {dep["name"]} ({dep.get("kind") or "normal"})')
if bad:
    print("layering check failed: a crate depends on one it must not (libraries on none, the task crate on libraries, the harness on the task crate and libraries, none on the facade):")
    print("\n".join("  " + b for b in bad))
    sys.exit(1)
print(f"layering check: {len(members)} workspace crates, each depends only on the layers below it")
