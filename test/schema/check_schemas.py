#!/usr/bin/env python3
"""Checks the example manifests in the tree against the JSON Schemas in docs/schemas, and that
the deliberately broken ones in test/data/schema_invalid are rejected.

Uses Debian's python3-jsonschema (4.10, Draft 2020-12). Usage: check_schemas.py <source dir>
"""
import json
import pathlib
import sys

import jsonschema


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    schemas = {name: json.loads((root / "docs/schemas" / f"{name}.schema.json").read_text())
               for name in ("robot", "scenario", "world")}
    store = {s["$id"]: s for s in schemas.values()}
    validators = {}
    for name, schema in schemas.items():
        jsonschema.Draft202012Validator.check_schema(schema)
        resolver = jsonschema.RefResolver.from_schema(schema, store=store)
        validators[name] = jsonschema.Draft202012Validator(schema, resolver=resolver)

    def kind_of(doc):
        if isinstance(doc, dict) and "robots" in doc:
            return "scenario"
        if isinstance(doc, dict) and ("bounds" in doc or "obstacles" in doc):
            return "world"
        return "robot"

    examples = sorted(list((root / "scenarios").rglob("*.json")) + list((root / "docs/examples").rglob("*.json"))
                      + list((root / "test/data/valid").glob("*.json"))
                      + list((root / "test/data/distributed").glob("*.json"))
                      + list((root / "test/data/quick").glob("*.json")))
    failures = 0
    for path in examples:
        doc = json.loads(path.read_text())
        errors = sorted(validators[kind_of(doc)].iter_errors(doc), key=lambda e: list(e.path))
        for e in errors:
            print(f"FAIL {path.relative_to(root)}: /{'/'.join(map(str, e.path))}: {e.message}")
        failures += bool(errors)
        if not errors:
            print(f"ok   {path.relative_to(root)} ({kind_of(doc)})")

    invalid = sorted((root / "test/data/schema_invalid").glob("*.json"))
    for path in invalid:
        doc = json.loads(path.read_text())
        if any(True for _ in validators[kind_of(doc)].iter_errors(doc)):
            print(f"ok   {path.relative_to(root)} rejected as it should be")
        else:
            print(f"FAIL {path.relative_to(root)} was accepted but is invalid")
            failures += 1

    # The HTTP API takes a scenario's task entry: its schema (docs/schemas/tasks.openapi.json)
    # accepts every task of the shipped scenarios and refuses what the parser refuses.
    api = json.loads((root / "docs/schemas/tasks.openapi.json").read_text())
    entry = jsonschema.Draft202012Validator(api["components"]["schemas"]["TaskEntry"])
    tasks = [t for path in examples for t in json.loads(path.read_text()).get("tasks", [])
             if isinstance(json.loads(path.read_text()), dict)]
    for bad in ({"params": {}}, {"kind": "x", "colour": "red"}, {"kind": "x", "params": {"p": [1]}}, {"kind": "a b"}):
        tasks_ok = not any(True for _ in entry.iter_errors(bad))
        if tasks_ok:
            print(f"FAIL the API's TaskEntry accepts {bad}")
            failures += 1
    for t in tasks:
        errors = list(entry.iter_errors(t))
        if errors:
            print(f"FAIL the API's TaskEntry refuses a scenario's task {t}: {errors[0].message}")
            failures += 1
    print(f"ok   the API's TaskEntry accepts the scenarios' {len(tasks)} task(s) and refuses 4 bad ones")

    if not examples or not invalid:
        print("FAIL no manifests found to check")
        return 1
    print(f"{len(examples) + len(invalid) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
