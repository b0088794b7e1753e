#!/usr/bin/env python3
"""Fail if any package in `cargo metadata` may only be used under a copyleft licence (GPL,
AGPL, LGPL) or has no licence field at all.

Flotilla is MIT OR Apache-2.0. A licence expression is acceptable when at least one of its
top-level `OR` alternatives (also written with `/`) names no GPL-family licence: `MIT OR
Apache-2.0 OR LGPL-2.1-or-later` is fine (we take MIT), `GPL-3.0` or `AGPL-3.0-only` is not.
"""
import json
import re
import subprocess
import sys

COPYLEFT = re.compile(r"\b(A|L)?GPL", re.IGNORECASE)


def alternatives(expression):
    """Top-level OR alternatives of an SPDX expression (old-style `/` counts as OR)."""
    expression = expression.replace("/", " OR ")
    parts, depth, current = [], 0, ""
    for token in re.split(r"(\(|\)|\s+OR\s+)", expression):
        if token == "(":
            depth += 1
        elif token == ")":
            depth -= 1
        if depth == 0 and re.fullmatch(r"\s+OR\s+", token or ""):
            parts.append(current)
            current = ""
        else:
            current += token or ""
    parts.append(current)
    return [p.strip() for p in parts if p.strip()]


def main():
    metadata = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--locked"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    bad = []
    for package in metadata["packages"]:
        licence = package.get("license")
        name = f"{package['name']} {package['version']}"
        if not licence:
            bad.append(f"{name}: no license field (license_file: {package.get('license_file')})")
        elif all(COPYLEFT.search(alt) for alt in alternatives(licence)):
            bad.append(f"{name}: {licence}")
    print(f"licence check: {len(metadata['packages'])} packages")
    if bad:
        print("packages that are not compatible with MIT OR Apache-2.0:")
        for line in bad:
            print(f"  {line}")
        sys.exit(1)
    print("licence check: every package allows MIT OR Apache-2.0 use")


if __name__ == "__main__":
    main()
