#!/usr/bin/env python3
"""Fails when a library crate of the workspace depends on a sibling workspace crate.

Only the task crate (`screwdriver`) may depend on the libraries; see docs/ARCHITECTURE.md."""
import json
import subprocess
import sys

TASK_CRATES = {"screwdriver"}

meta = json.loads(subprocess.check_output(
    ["cargo", "metadata", "--format-version", "1", "--no-deps", "--offline"]))
members = {p["name"] for p in meta["packages"]}
bad = []
for package in meta["packages"]:
    if package["name"] in TASK_CRATES:
        continue
    for dep in package["dependencies"]:
        if dep["name"] in members:
            bad.append(f'{package["name"]} -> {dep["name"]} ({dep.get("kind") or "normal"})')
if bad:
    print("layering check failed: library crates must not depend on sibling crates:")
    print("\n".join("  " + b for b in bad))
    sys.exit(1)
print(f"layering check: {len(members)} workspace crates, no library depends on a sibling")
