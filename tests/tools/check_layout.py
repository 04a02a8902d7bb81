#!/usr/bin/env python3
"""Each room's README.md says what it may include ("May include: core/base, io/."); every
#include of the room's sources must be the room itself or one of those. Run by ctest."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
include = re.compile(r'^#include "((?:core|io|app)/[^"]+)"', re.M)
problems, rooms = [], 0
for readme in sorted(root.glob("*/*/README.md")):
    room = readme.parent.relative_to(root).as_posix()
    if room.split("/")[0] not in ("core", "io", "app"):
        continue
    text = " ".join(readme.read_text().split())
    allowed = re.search(r"May include: (.*?)\.(?:\s|$)", text)
    if not allowed:
        problems.append(f"{readme}: no 'May include:' line")
        continue
    rooms += 1
    prefixes = [room + "/"]
    for item in allowed.group(1).split(","):
        item = item.strip().rstrip("/")
        if item != "the standard library only":
            prefixes.append(item + "/")
    for source in sorted(readme.parent.glob("*.[ch]pp")):
        for target in include.findall(source.read_text()):
            if not any(target.startswith(p) for p in prefixes):
                problems.append(f"{source.relative_to(root)}: includes {target}, which "
                                f"{readme.relative_to(root)} does not allow")
for p in problems:
    print(p)
print(f"{rooms} rooms checked, {len(problems)} problem(s)")
sys.exit(1 if problems or rooms == 0 else 0)
