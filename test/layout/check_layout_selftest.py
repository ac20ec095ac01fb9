#!/usr/bin/env python3
"""The layout check itself, on small trees made here: a clean tree passes; each kind of violation
(a module including one it may not use, a bare include, Fast DDS outside dds/, FCL outside
feasibility/, SQLite outside dispatch/, a core module from a plugin, a function over 80 lines, a file over 700 lines, a
stale entry in the list of long functions) fails with its own message.
Usage: check_layout_selftest.py <check_layout.py>"""
import pathlib
import shutil
import subprocess
import sys
import tempfile

CHECK = sys.argv[1]


def tree(files):
    root = pathlib.Path(tempfile.mkdtemp(prefix="comutar_layout_"))
    base = {
        "core/src/model/value.hpp": "#pragma once\n",
        "core/src/robot/robot.cpp": '#include "model/value.hpp"\nint f() { return 1; }\n',
        "core/src/distributed/node.hpp": "#pragma once\n",
        "test/layout/long_functions.txt": "# none\n",
        "test/support/test_support.hpp": "#pragma once\n",
    }
    base.update(files)
    for rel, text in base.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    (root / "modules.txt").write_text("model: \nrobot: model\ndistributed: robot\ndds: model\nfeasibility: model\n")
    return root


def run(files):
    root = tree(files)
    try:
        r = subprocess.run([sys.executable, CHECK, str(root), str(root / "modules.txt")], capture_output=True, text=True)
    finally:
        shutil.rmtree(root)
    return r.returncode, r.stdout


def expect(name, files, rc, message=None):
    got, out = run(files)
    if got != rc or (message and message not in out):
        print(f"FAIL {name}: rc {got} (expected {rc}), output:\n{out}")
        return False
    print(f"ok   {name}")
    return True


long_body = "int g() {\n" + "".join(f"  int v{i} = {i};\n" for i in range(90)) + "  return 0;\n}\n"
cases = [
    ("a clean tree passes", {}, 0, "0 violation(s)"),
    ("an include against the directions", {"core/src/robot/bad.cpp": '#include "distributed/node.hpp"\n'}, 1,
     "module robot includes distributed/node.hpp"),
    ("an include without its module", {"core/src/robot/bad.cpp": '#include "value.hpp"\n'}, 1, "without its module prefix"),
    ("Fast DDS outside dds/", {"core/src/robot/bad.cpp": "#include <fastdds/dds/topic/Topic.hpp>\n"}, 1,
     "Fast DDS and its types only in core/src/dds/"),
    ("FCL outside feasibility/", {"core/src/robot/bad.cpp": "#include <fcl/fcl.h>\n"}, 1, "FCL only in"),
    ("SQLite outside dispatch/", {"core/src/robot/bad.cpp": "#include <sqlite3.h>\n"}, 1,
     "SQLite and cpp-httplib only in core/src/dispatch/"),
    ("a plugin using a core module", {"plugins/p/p.cpp": '#include "robot/robot.hpp"\n'}, 1, "plugins use the SDK"),
    ("a test beside its module using the test helpers", {"core/src/robot/x_test.cpp": '#include "test_support.hpp"\n'}, 0,
     "0 violation(s)"),
    ("a function over 80 lines", {"core/src/robot/long.cpp": long_body}, 1, "g is 93 lines (at most 80)"),
    ("a file over 700 lines", {"core/src/robot/big.cpp": "int x;\n" * 701}, 1, "701 lines (at most 700)"),
    ("a listed function that shrank", {"test/layout/long_functions.txt": "core/src/robot/robot.cpp:f 90\n"}, 1,
     "remove it from the list"),
]
ok = all([expect(*c) for c in cases])
print(f"{sum(1 for _ in cases)} cases: {'all passed' if ok else 'some failed'}")
sys.exit(0 if ok else 1)
