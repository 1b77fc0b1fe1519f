#!/usr/bin/python3
"""Validates every line of a JSON Lines file against a JSON Schema with Debian's python3-jsonschema
(the reference validator: MOTL's C++ never touches this).

  validate_json_lines.py SCHEMA FILE   prints "N valid" and exits 0, or names the first invalid
                                       line and what is wrong and exits 1
"""
import json
import sys

import jsonschema


def main(schema_path, path):
    with open(schema_path) as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    n = 0
    with open(path) as f:
        for number, line in enumerate(f, 1):
            try:
                document = json.loads(line)
            except json.JSONDecodeError as e:
                print(f"{path}:{number}: not JSON: {e}")
                return 1
            errors = sorted(validator.iter_errors(document), key=lambda e: list(e.absolute_path))
            if errors:
                error = errors[0]
                print(f"{path}:{number}: {'/'.join(str(p) for p in error.absolute_path)}: {error.message}")
                return 1
            n += 1
    print(f"{n} valid")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
