#!/usr/bin/env python3
"""Docs that match the tree and the code: every relative link in the Markdown files resolves, and
every option docs/cli.md names under a subcommand's heading is in that subcommand's --help.

check_docs.py SOURCE_DIR GRANSTIFF_BINARY
"""
import pathlib
import re
import subprocess
import sys

root = pathlib.Path(sys.argv[1])
granstiff = sys.argv[2]
failures = []

pages = [root / "README.md", root / "bench" / "README.md", *sorted((root / "docs").glob("*.md"))]
link = re.compile(r"\]\(([^)\s]+)\)")
for page in pages:
    for lineno, line in enumerate(page.read_text().splitlines(), 1):
        for target in link.findall(line):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            path = target.split("#", 1)[0]
            if not (page.parent / path).exists():
                failures.append(f"{page.relative_to(root)}:{lineno}: link to {target}, which does not exist")

helps = {}


def help_of(sub):
    if sub not in helps:
        helps[sub] = subprocess.run([granstiff, sub, "--help"], capture_output=True, text=True).stdout
    return helps[sub]


cli = (root / "docs" / "cli.md").read_text()
subcommands = set(re.findall(r"^## `granstiff (\w+)", cli, flags=re.M))
sections = re.split(r"^## ", cli, flags=re.M)[1:]
checked = 0
for section in sections:
    heading = section.splitlines()[0]
    m = re.match(r"`granstiff (\w+)", heading)
    if not m:
        continue
    sub = m.group(1)
    if not help_of(sub):
        failures.append(f"docs/cli.md: `granstiff {sub} --help` printed nothing")
        continue
    for code in re.findall(r"`([^`]*)`", section):
        # An option after another subcommand's name (`simulate --resume`) is that one's.
        owner = sub
        for word in re.findall(r"(?:^|\s)([a-z]+) --", code):
            if word in subcommands:
                owner = word
        for option in re.findall(r"(--[a-z][a-z0-9-]*)", code):
            checked += 1
            text = help_of(owner)
            if not re.search(re.escape(option) + r"(?![a-z0-9-])", text):
                failures.append(f"docs/cli.md: {option} under `granstiff {sub}` is not in `granstiff {owner} --help`")

if checked == 0:
    failures.append("docs/cli.md: no option found to check (the headings' form changed?)")
if failures:
    print("\n".join(failures))
    sys.exit(1)
print(f"{len(pages)} pages' links resolve; {checked} documented options exist")
