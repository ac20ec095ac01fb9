#!/usr/bin/env python3
"""The ROS 2 package comutar ships (packaging/ros2/comutar) describes the wire exactly: every struct
of idl/comutar/msg/*.idl has a .msg with the same fields in the same order and types of the same
wire layout (an IDL enum is an int32 with one constant per enumerator, in order), every .msg is a
struct of the IDL, each .msg is listed in the package's CMakeLists.txt, and every name follows
ROS 2's rules (messages CamelCase, fields snake_case, constants UPPER_CASE).
Usage: msg_matches_idl.py <idl dir> <package dir>. Prints each mismatch; exit 1 when there is one."""
import pathlib
import re
import sys

PRIMITIVES = {
    "double": "float64", "float": "float32", "long": "int32", "unsigned long": "uint32", "long long": "int64",
    "unsigned long long": "uint64", "short": "int16", "unsigned short": "uint16", "boolean": "bool",
    "octet": "byte", "string": "string", "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16",
    "int32": "int32", "uint32": "uint32", "int64": "int64", "uint64": "uint64",
}


def idl_structs(idl_dir):
    """{struct: [(field, ros type)]} and {enum: [values]} from the IDL, comments stripped."""
    code = ""
    for f in sorted(pathlib.Path(idl_dir).glob("*.idl")):
        code += "\n".join(line.split("//")[0] for line in f.read_text().splitlines()) + "\n"
    enums = {m.group(1): [v.strip() for v in m.group(2).split(",") if v.strip()]
             for m in re.finditer(r"enum\s+(\w+)\s*\{([^}]*)\}", code)}
    structs = {}
    for m in re.finditer(r"struct\s+(\w+)\s*\{([^}]*)\}", code):
        fields = []
        for decl in m.group(2).split(";"):
            decl = re.sub(r"@\w+", "", decl).strip()
            if not decl:
                continue
            array = re.match(r"(.*\S)\s+(\w+)\s*\[(\d+)\]$", decl)
            typ, name, size = (array.groups() if array else (*decl.rsplit(None, 1), None))
            seq = re.match(r"sequence<\s*(.*?)\s*>$", typ)
            base = seq.group(1) if seq else typ
            if base in PRIMITIVES:
                ros = PRIMITIVES[base]
            elif base in enums:
                ros = "int32"
            elif base == "builtin_interfaces::msg::Time":
                ros = "builtin_interfaces/Time"
            else:
                ros = base.split("::")[-1]
            ros += "[]" if seq else ""
            ros += f"[{size}]" if size else ""
            fields.append((name, ros, base if base in enums else None))
        structs[m.group(1)] = fields
    return structs, enums


def msg_file(path):
    """[(field, type)] and {constant: value} of a .msg."""
    fields, constants = [], {}
    for line in path.read_text().splitlines():
        line = line.split("#")[0].strip()
        if not line:
            continue
        typ, rest = line.split(None, 1)
        if "=" in rest:
            name, value = (s.strip() for s in rest.split("=", 1))
            constants[name] = (typ, value)
        else:
            fields.append((rest.strip(), typ))
    return fields, constants


def main():
    idl_dir, package = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    structs, enums = idl_structs(idl_dir)
    problems = []
    msgs = {p.stem: p for p in (package / "msg").glob("*.msg")}
    listed = set(re.findall(r'"msg/(\w+)\.msg"', (package / "CMakeLists.txt").read_text()))
    for name in sorted(set(structs) - set(msgs)):
        problems.append(f"struct {name} has no msg/{name}.msg")
    for name in sorted(set(msgs) - set(structs)):
        problems.append(f"msg/{name}.msg is no struct of the IDL")
    for name in sorted(set(msgs) ^ listed):
        problems.append(f"msg/{name}.msg is {'not ' if name in msgs else ''}listed in CMakeLists.txt"
                        + ("" if name in msgs else " but does not exist"))
    for name in sorted(set(structs) & set(msgs)):
        if not re.fullmatch(r"[A-Z][A-Za-z0-9]*", name):
            problems.append(f"{name}: a ROS 2 message name is CamelCase")
        fields, constants = msg_file(msgs[name])
        want = [(f, t) for f, t, _ in structs[name]]
        if fields != want:
            problems.append(f"{name}.msg fields {fields} differ from the IDL's {want}")
        for field, _ in fields:
            if not re.fullmatch(r"[a-z][a-z0-9]*(_[a-z0-9]+)*", field):
                problems.append(f"{name}.{field}: a ROS 2 field name is snake_case")
        for _, _, enum in structs[name]:
            for index, value in enumerate(enums.get(enum, [])):
                if constants.get(value) != ("int32", str(index)):
                    problems.append(f"{name}.msg lacks 'int32 {value}={index}' for enum {enum}")
        for constant in constants:
            if not re.fullmatch(r"[A-Z][A-Z0-9_]*", constant):
                problems.append(f"{name}.{constant}: a ROS 2 constant is UPPER_CASE")
    for p in problems:
        print("mismatch:", p)
    print(f"{len(structs)} structs, {len(msgs)} .msg files, {len(problems)} mismatches")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
