#!/usr/bin/env python3
"""The house rules of comutar's tree, checked (docs/architecture.md explains them).

1. A core module includes only its own headers, the SDK ("comutar/...") and the headers of the
   modules it may use: those it DEPENDS on in core/CMakeLists.txt, and theirs in turn. The
   table comes from the build (<build>/comutar_modules.txt, written by cmake/ComutarModules.cmake).
2. Third-party walls: Fast DDS and the generated types only in core/src/dds/; FCL only in
   core/src/feasibility/ and sim/; SQLite and cpp-httplib only in core/src/dispatch/; sim/ uses
   no core module; plugins use only the SDK.
3. Size: no function over 80 lines and no source file over 700 lines in core/, apps/, sim/.
   Function lengths come from pmccabe (Debian). Functions still over the limit are listed in
   long_functions.txt with their length; a listed one may not grow, a new one may not appear,
   and one that shrank under the limit must leave the list.

Usage: check_layout.py <source dir> <module table>
Prints every violation and exits 1 if there is any.
"""
import pathlib
import re
import subprocess
import sys

MAX_FUNCTION_LINES = 80
MAX_FILE_LINES = 700
NS = "__ns__"  # stands for "::" in nested namespace names while pmccabe reads them
SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".c"}
INCLUDE = re.compile(r'^\s*#\s*include\s+([<"])([^">]+)[">]', re.M)
FAST_DDS_PREFIXES = ("fastdds/", "fastrtps/", "fastcdr/")


def generated_prefixes(root):
    """"<package>/msg/" of every package fastddsgen generates types for (idl/CMakeLists.txt):
    comutar's own (idl/comutar) and the ROS 2 ones (idl/ros2/<package>)."""
    idl = root / "idl"
    packages = {"comutar"}
    for folder in (idl, idl / "ros2"):
        if folder.is_dir():
            packages |= {p.name for p in folder.iterdir() if p.is_dir() and p.name != "ros2"}
    return tuple(f"{p}/msg/" for p in sorted(packages))


# Outside core/src/dds, a few files may use Fast DDS directly, each for a reason.
DDS_ALLOWED = {
    "bench/data_plane_latency.cpp": "the raw Fast DDS baseline the data plane is measured against",
    "test/interop/interop_test.cpp": "decodes comutar's topics with the generated types, as a DDS tool would",
    "test/fuzz/fuzz_messages.cpp": "feeds the generated decoders the bytes a peer could send",
    "test/fuzz/make_seeds.cpp": "writes fuzz_messages' seeds with the generated types",
}
# C programs under test/interop are Cyclone DDS peers: they include the C headers Cyclone's idlc
# writes from the installed IDL, which share the generated types' paths but are not Fast DDS's.
CYCLONE_PEERS = "test/interop/"


def load_modules(table):
    deps = {}
    for line in pathlib.Path(table).read_text().splitlines():
        if ":" in line:
            name, rest = line.split(":", 1)
            deps[name.strip()] = rest.split()
    closure = {}

    def reach(m, seen):
        for d in deps.get(m, []):
            if d not in seen:
                seen.add(d)
                reach(d, seen)
        return seen

    for m in deps:
        closure[m] = reach(m, set())
    return deps, closure


def sources(root, *folders):
    for folder in folders:
        for p in sorted((root / folder).rglob("*")):
            if p.suffix in SOURCE_SUFFIXES and p.is_file():
                yield p


def includes(path):
    return INCLUDE.findall(path.read_text(errors="replace"))


def check_modules(root, deps, closure, errors):
    core = root / "core" / "src"
    for p in sources(root, "core/src"):
        rel = p.relative_to(core)
        if len(rel.parts) < 2:
            errors.append(f"core/src/{rel}: a core source belongs in a module folder")
            continue
        module = rel.parts[0]
        if module not in deps:
            errors.append(f"core/src/{rel}: folder '{module}' is not a module in core/CMakeLists.txt")
            continue
        allowed = closure[module] | {module}
        for kind, name in includes(p):
            if kind != '"':
                continue
            head = name.split("/", 1)[0]
            if name.startswith(generated_prefixes(root)):
                if module != "dds":
                    errors.append(f"core/src/{rel}: includes {name}: generated DDS types belong to module dds")
            elif head == "comutar":
                continue  # the SDK, open to every module
            elif p.name.endswith("_test.cpp") and (root / "test" / "support" / name).is_file():
                continue  # tests beside their module use the shared test helpers (test/support)
            elif "/" not in name:
                errors.append(f"core/src/{rel}: includes \"{name}\" without its module prefix")
            elif head not in deps:
                errors.append(f"core/src/{rel}: includes {name}: '{head}' is not a module")
            elif head not in allowed:
                errors.append(f"core/src/{rel}: module {module} includes {name}, but {module} may use only: "
                              f"{', '.join(sorted(allowed - {module})) or 'no other module'}")

# SQLite and cpp-httplib: the task service's module, and the store bench's raw baseline.
SERVICE_HEADERS = ("sqlite3.h", "httplib.h")
SERVICE_ALLOWED = {"bench/dispatcher_bench.cpp": "the raw SQLite baseline the store is measured against"}


def check_walls(root, deps, errors):
    checked = ["core", "sim", "apps", "plugins", "bench", "test"]
    for p in sources(root, *checked):
        rel = p.relative_to(root).as_posix()
        for kind, name in includes(p):
            generated = name.startswith(generated_prefixes(root))
            cyclone_peer = rel.startswith(CYCLONE_PEERS) and rel.endswith(".c") and generated
            dds = name.startswith(FAST_DDS_PREFIXES) or (generated and not cyclone_peer)
            if dds and not rel.startswith("core/src/dds/") and rel not in DDS_ALLOWED:
                errors.append(f"{rel}: includes {name}: Fast DDS and its types only in core/src/dds/")
            if name.startswith("fcl/") and not (rel.startswith("core/src/feasibility/") or rel.startswith("sim/")):
                errors.append(f"{rel}: includes {name}: FCL only in core/src/feasibility/ and sim/")
            if name.startswith("openssl/") and not rel.startswith("core/src/security/"):
                errors.append(f"{rel}: includes {name}: OpenSSL only in core/src/security/")
            if name in SERVICE_HEADERS and not rel.startswith("core/src/dispatch/") and rel not in SERVICE_ALLOWED:
                errors.append(f"{rel}: includes {name}: SQLite and cpp-httplib only in core/src/dispatch/")
            head = name.split("/", 1)[0]
            if rel.startswith("sim/") and kind == '"' and head in deps:
                errors.append(f"{rel}: includes {name}: sim/ uses the SDK only, no core module")
            plugin_code = rel.startswith("plugins/") and not rel.endswith("_test.cpp")
            if plugin_code and kind == '"' and head in deps:
                errors.append(f"{rel}: includes {name}: plugins use the SDK (comutar/...) only")


def measured(root):
    """{(path, function): lines} for core/, apps/, sim/, from pmccabe."""
    lengths = {}
    for p in sources(root, "core", "apps", "sim"):
        if p.name.endswith("_test.cpp"):
            continue
        # pmccabe does not know C++17's `namespace a::b {`; one name keeps the braces balanced.
        text = re.sub(r"^namespace (\w+)::([\w:]+) \{", lambda m: "namespace " + m.group(1) + NS +
                      m.group(2).replace("::", NS) + " {", p.read_text(), flags=re.M)
        out = subprocess.run(["pmccabe"], input=text, capture_output=True, text=True).stdout
        for line in out.splitlines():
            cols = line.split("\t")
            if len(cols) < 6:
                continue
            lines = int(cols[4])
            function = cols[5].split(": ", 1)[-1].strip().replace(NS, "::")
            rel = p.relative_to(root).as_posix()
            key = (rel, function)
            lengths[key] = max(lengths.get(key, 0), lines)
    return lengths


def load_allowed(path):
    allowed = {}
    for raw in path.read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where, lines = line.rsplit(None, 1)
        file, function = where.split(":", 1)
        allowed[(file, function)] = int(lines)
    return allowed


def check_sizes(root, errors):
    allowed_file = root / "test" / "layout" / "long_functions.txt"
    allowed = load_allowed(allowed_file)
    lengths = measured(root)
    for (file, function), lines in sorted(lengths.items()):
        limit = allowed.get((file, function))
        if lines > MAX_FUNCTION_LINES and limit is None:
            errors.append(f"{file}: {function} is {lines} lines (at most {MAX_FUNCTION_LINES}): split it")
        elif limit is not None and lines > limit:
            errors.append(f"{file}: {function} grew to {lines} lines (listed at {limit}): split it")
    for (file, function), limit in sorted(allowed.items()):
        lines = lengths.get((file, function))
        if lines is None or lines <= MAX_FUNCTION_LINES:
            errors.append(f"test/layout/long_functions.txt: {file}:{function} is "
                          f"{'gone' if lines is None else f'{lines} lines now'}: remove it from the list")
    for p in sources(root, "core", "apps", "sim"):
        n = len(p.read_text(errors="replace").splitlines())
        if n > MAX_FILE_LINES:
            errors.append(f"{p.relative_to(root).as_posix()}: {n} lines (at most {MAX_FILE_LINES}): split the file")


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1]).resolve()
    deps, closure = load_modules(sys.argv[2])
    errors = []
    check_modules(root, deps, closure, errors)
    check_walls(root, deps, errors)
    check_sizes(root, errors)
    for e in errors:
        print(e)
    print(f"layout: {len(errors)} violation(s) in {len(deps)} modules")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
