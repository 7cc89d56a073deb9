"""Reads a Touchline MCAP file with the official Python `mcap` package and prints a JSON summary.

Every message is decoded as JSON and checked against its channel's embedded JSON Schema
(declared fields only, required fields present, basic types). Exit codes: 0 ok, 2 a message
does not match, 3 the `mcap` package is missing.
"""

import json
import sys

try:
    from mcap.reader import make_reader
except ImportError:
    print("the Python package `mcap` is missing: run `pip install mcap`", file=sys.stderr)
    sys.exit(3)

TYPES = {
    "object": dict,
    "array": list,
    "string": str,
    "boolean": bool,
    "integer": int,
    "number": (int, float),
    "null": type(None),
}


def resolve(schema, root):
    ref = schema.get("$ref")
    if ref:
        node = root
        for part in ref.lstrip("#/").split("/"):
            node = node[part]
        return node
    return schema


def check(value, schema, root, where):
    schema = resolve(schema, root)
    if "enum" in schema and value not in schema["enum"]:
        raise ValueError(f"{where}: {value!r} not in {schema['enum']}")
    kinds = schema.get("type")
    if kinds is not None:
        kinds = kinds if isinstance(kinds, list) else [kinds]
        ok = any(
            isinstance(value, TYPES[k]) and not (k in ("integer", "number") and isinstance(value, bool))
            for k in kinds
        )
        if not ok:
            raise ValueError(f"{where}: {value!r} is not of type {kinds}")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                raise ValueError(f"{where}: missing required field {key}")
        extra = schema.get("additionalProperties", True)
        for key, item in value.items():
            if key in props:
                check(item, props[key], root, f"{where}.{key}")
            elif extra is False:
                raise ValueError(f"{where}: undeclared field {key}")
            elif isinstance(extra, dict):
                check(item, extra, root, f"{where}.{key}")
    if isinstance(value, list) and "items" in schema:
        for i, item in enumerate(value):
            check(item, schema["items"], root, f"{where}[{i}]")


def main():
    path = sys.argv[1]
    counts = {}
    schemas = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            if schema is None or schema.encoding != "jsonschema" or channel.message_encoding != "json":
                print(f"{channel.topic}: expected jsonschema/json", file=sys.stderr)
                sys.exit(2)
            root = json.loads(schema.data)
            schemas[channel.topic] = schema.name
            try:
                check(json.loads(message.data), root, root, channel.topic)
            except ValueError as e:
                print(f"message {message.sequence}: {e}", file=sys.stderr)
                sys.exit(2)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "chunks": summary.statistics.chunk_count if summary and summary.statistics else None,
        "message_count": summary.statistics.message_count if summary and summary.statistics else None,
    }, sort_keys=True))


if __name__ == "__main__":
    main()
