#!/usr/bin/env python3
"""Reads ThreadSanitizer reports (the log files of TSAN_OPTIONS=log_path) and fails on those that
concern comutar's code.

Fast DDS is Debian's build, not instrumented: TSan sees its pthread locks but not its atomics,
and what it reports of Fast DDS alone (a mutex unlocked on a path TSan cannot follow) is Fast
DDS's, not ours: it is counted, not failed on. A report fails the run when comutar's code made the
access or the lock call it is about:
  - a data race (or a use after free) in which one of the two accesses is in comutar's code (the
    first frame that is not the standard library's);
  - a mutex misused (unlocked unlocked, destroyed locked) by comutar's code.
Lock-order cycles are not detected (the job runs with detect_deadlocks=0): Fast DDS calls our
listeners holding its reader's recursive mutex, and our listeners take it again to read the
sample, which TSan counts as a cycle (docs/architecture.md, "Threads").
Usage: tsan_check.py DIR...   (every log.* file in each; exit 0: none of ours; 1: some, printed;
                               2: no folder given)
"""
import glob
import os
import re
import sys

LOCK_WRAPPERS = ("std::", "__gthread", "comutar::MutexLock", "comutar::Mutex::", "void std::", "std::unique_lock",
                 "std::lock_guard", "std::scoped_lock")


def frames(stack):
    """The function names of a stack's frames, innermost first."""
    return re.findall(r"^\s+#\d+ (.+?) (?:/|\.\./|<null>|\()", stack, re.M)


def ours(name):
    return "comutar::" in name or "comutar" in name.split("(")[0] and not name.startswith("eprosima")


def lock_caller(stack):
    """The first frame above the lock function and the standard library's wrappers of it."""
    for name in frames(stack)[1:]:
        if not name.startswith(LOCK_WRAPPERS):
            return name
    return ""


ACCESS = ("Write of size", "Read of size", "Previous write", "Previous read", "Atomic write", "Atomic read",
          "Previous atomic")


def first_own_frame(stack):
    """The first frame of the stack outside the standard library and TSan's interceptors."""
    for name in frames(stack):
        if not name.startswith(LOCK_WRAPPERS) and not name.startswith(("pthread_", "operator ", "__tsan")):
            return name
    return ""


def classify(report):
    kind = re.search(r"WARNING: ThreadSanitizer: ([a-z\- ]+)", report)
    if kind is None:
        return None, False
    kind = kind.group(1).strip()
    stacks = re.split(r"\n\s*\n", report)
    if "race" in kind or "use after free" in kind:
        accesses = [s for s in stacks if s.lstrip().startswith(ACCESS) or "WARNING" in s]
        return kind, any(ours(first_own_frame(s)) for s in accesses)
    return kind, ours(lock_caller(stacks[0]))


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    counts, failing = {}, []
    paths = sorted(p for d in sys.argv[1:] for p in glob.glob(os.path.join(d, "log.*")))
    for path in paths:
        with open(path, errors="replace") as f:
            text = f.read()
        for report in text.split("=================="):
            kind, mine = classify(report)
            if kind is None:
                continue
            counts[(kind, mine)] = counts.get((kind, mine), 0) + 1
            if mine:
                failing.append(report.strip())
    for (kind, mine), n in sorted(counts.items()):
        print(f"tsan: {n} {kind} report(s) {'in comutar code' if mine else 'within Fast DDS (not ours)'}")
    for report in failing[:20]:
        print("==================\n" + report)
    if failing:
        print(f"tsan: {len(failing)} report(s) in comutar code")
        return 1
    print(f"tsan: none in comutar code ({len(paths)} log file(s))")
    return 0


if __name__ == "__main__":
    sys.exit(main())
