#!/usr/bin/env python3
"""Writes comutar's IDL in its wire form, the form installed under share/comutar/idl.

The IDL in the source tree names types as the C++ code uses them (comutar::msg::RobotPose);
fastddsgen -typeros2 puts ROS 2's names on the wire (comutar::msg::dds_::RobotPose_), as rosidl
does for every ROS 2 message. Another vendor's IDL compiler (Cyclone's idlc, RTI, OpenDDS) only
decodes a topic whose type name matches, so the installed IDL says what the wire says: every
`module msg` gets an inner `module dds_`, every struct a trailing underscore, and every reference
to a struct follows (`builtin_interfaces::msg::Time` becomes `builtin_interfaces::msg::dds_::Time_`).
Enums keep their names: their name is not on the wire. Comments are left as written.

Usage: wire_idl.py --root DIR [--root DIR...] --out DIR FILE...
(FILE is a path under one of the roots, e.g. comutar/msg/RobotPose.idl)."""
import argparse
import pathlib
import re
import sys


def split_comment(line):
    """(code, comment) of one line: the comment starts at the first // outside a string."""
    in_string = False
    for i, ch in enumerate(line):
        if ch == '"':
            in_string = not in_string
        elif not in_string and line.startswith("//", i):
            return line[:i], line[i:]
    return line, ""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", action="append", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("files", nargs="+")
    args = parser.parse_args()
    roots = [pathlib.Path(r) for r in args.root]
    sources = {}
    for rel in args.files:
        found = [r / rel for r in roots if (r / rel).is_file()]
        if not found:
            sys.exit(f"wire_idl.py: {rel} is under none of {', '.join(map(str, roots))}")
        sources[rel] = found[0].read_text()

    # Every struct, by package: a file `pkg/msg/X.idl` declares its structs in `module pkg { module msg`.
    structs = {}
    for rel, text in sources.items():
        package = pathlib.PurePosixPath(rel).parts[0]
        for name in re.findall(r"\bstruct\s+(\w+)", "\n".join(split_comment(l)[0] for l in text.splitlines())):
            structs.setdefault(package, set()).add(name)

    out = pathlib.Path(args.out)
    for rel, text in sources.items():
        package = pathlib.PurePosixPath(rel).parts[0]
        if "module msg {" not in text:
            sys.exit(f"wire_idl.py: {rel}: expected 'module msg {{'")
        lines = []
        for line in text.splitlines():
            code, comment = split_comment(line)
            if not code.lstrip().startswith("#"):
                # Qualified references first, then the package's own names unqualified.
                for pkg, names in structs.items():
                    for n in names:
                        code = re.sub(rf"\b{pkg}::msg::{n}\b", f"{pkg}::msg::dds_::{n}_", code)
                for n in sorted(structs.get(package, ()), key=len, reverse=True):
                    code = re.sub(rf"(?<!::)(?<!dds_::)\b{n}\b(?!_)", f"{n}_", code)
                code = code.replace("module msg {", "module msg { module dds_ {")
            lines.append(code + comment)
        wire = "\n".join(lines) + "\n"
        # Close the inner module where `module msg` closes: the first "  };" line after it at the
        # indentation the files use (two spaces), or a closing on the module's own line.
        wire, count = re.subn(r"(module msg \{ module dds_ \{.*?\n)(  \};)", r"\1  }; };", wire, count=1, flags=re.S)
        if count != 1:
            sys.exit(f"wire_idl.py: {rel}: cannot find where 'module msg' closes (expected a line '  }};')")
        target = out / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        if not target.exists() or target.read_text() != wire:
            target.write_text(wire)


if __name__ == "__main__":
    main()
