#!/usr/bin/env python3
"""Prints the `run:` steps of a GitHub Actions workflow file as one bash script.

Usage: workflow-steps.py WORKFLOW.yml > steps.sh

tools/test uses it to run docs/ci/texfrac-verify.yml against the sample project, so the
example workflow cannot rot. It reads the small subset of YAML such workflows use: a
job-level `env:` map (exported unless already set, so the caller may override it) and
steps whose `run:` is a literal block (`run: |`) or one line; `uses:` steps (checkout,
toolchains, artifacts) are the CI service's business and are skipped. As root, `sudo` is
a no-op. Every step runs under `set -euo pipefail`, in order.
"""
import re
import sys


def indent(line):
    return len(line) - len(line.lstrip(" "))


def steps(lines):
    env, runs = [], []
    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if stripped == "env:" and indent(line) == 4:
            i += 1
            while i < len(lines) and indent(lines[i]) > 4 and lines[i].strip():
                key, _, value = lines[i].strip().partition(":")
                env.append((key.strip(), value.strip()))
                i += 1
            continue
        m = re.match(r"^(\s*)(?:- )?run:\s*(.*)$", line)
        if m:
            head = m.group(2)
            if head in ("|", "|-"):
                block, base = [], indent(line)
                i += 1
                while i < len(lines) and (not lines[i].strip() or indent(lines[i]) > base):
                    block.append(lines[i])
                    i += 1
                width = min((indent(b) for b in block if b.strip()), default=0)
                runs.append("\n".join(b[width:] for b in block).rstrip())
                continue
            runs.append(head)
        i += 1
    return env, runs


def main():
    with open(sys.argv[1]) as f:
        env, runs = steps(f.read().splitlines())
    if not runs:
        sys.exit(f"{sys.argv[1]}: no run steps")
    print("set -euo pipefail")
    print('if [ "$(id -u)" = 0 ]; then sudo() { "$@"; }; fi')
    for key, value in env:
        print(f'export {key}="${{{key}:-{value}}}"')
    for k, run in enumerate(runs, 1):
        print(f"echo '--- workflow step {k}'")
        print(run)


main()
