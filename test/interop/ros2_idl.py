#!/usr/bin/env python3
"""Rewrites comutar's IDL the way ROS 2's rosidl does for DDS: structs go into a `dds_` module
and get a trailing underscore, so that Cyclone DDS registers the same type names as Fast DDS
with -typeros2 (comutar::msg::dds_::RobotPose_). The interop test's independent peer is built
from this output. Usage: ros2_idl.py <out dir> <idl files...>"""
import pathlib
import re
import sys

out = pathlib.Path(sys.argv[1])
files = [pathlib.Path(p) for p in sys.argv[2:]]
out.mkdir(parents=True, exist_ok=True)
texts = {f: f.read_text() for f in files}
names = sorted({n for t in texts.values() for n in re.findall(r"\bstruct\s+(\w+)", t)}, key=len, reverse=True)
for f, text in texts.items():
    if "module msg {" not in text:
        sys.exit(f"{f}: expected 'module msg {{'")
    text = text.replace("module msg {", "module msg { module dds_ {", 1)
    text = text.rstrip() + "\n};\n"
    for n in names:
        text = re.sub(rf"\b{n}\b(?!_)", f"{n}_", text)
    (out / f.name).write_text(text)
