#!/usr/bin/env python3
"""Fails when a library crate of the workspace depends on a sibling workspace crate.

Only the task crate (`screwdriver`) and the root facade (`dexterous`) may depend on the
libraries; no crate may depend on the facade. See docs/ARCHITECTURE.md."""
import json
import subprocess
import sys

TASK_CRATES = {"screwdriver"}
FACADE = "dexterous"

meta = json.loads(subprocess.check_output(
    ["cargo", "metadata", "--format-version", "1", "--no-deps", "--offline"]))
members = {p["name"] for p in meta["packages"]}
bad = []
for package in meta["packages"]:
    if package["name"] == FACADE:
        continue
    if package["name"] in TASK_CRATES:
        bad.extend(f'{package["name"]} -> {FACADE}' for d in package["dependencies"]
                   if d["name"] == FACADE)
        continue
    for dep in package["dependencies"]:
        if dep["name"] in members:
            bad.append(f'{package["name"]} -> {dep["name"]} ({dep.get("kind") or "normal"})')
if bad:
    print("layering check failed: library crates must not depend on sibling crates:")
    print("\n".join("  " + b for b in bad))
    sys.exit(1)
print(f"layering check: {len(members)} workspace crates, no library depends on a sibling")
