#!/usr/bin/env python3
"""Reads messages/*.lcm and writes their definitions as JSON: the one description of the bus
types that armlog's csv columns, its generic decoder and its MCAP JSON Schemas come from.

    lcm_schema.py --json OUT.json   A.lcm B.lcm ...   the JSON alone
    lcm_schema.py --cpp OUT.cpp     A.lcm B.lcm ...   a C++ source defining
                                                      arm::armlog::kLcmSchemaJson (the same JSON)

Per type: name, package, embedded (the file says "// embedded" after the struct name: it never
travels alone), doc (the comment block above the struct), constants, and the fields in wire
order, each with its LCM type, its dimensions (an integer or the name of an earlier field) and
the unit and description of its trailing comment ("// [rad] measured joint positions" gives
unit "rad"). Understands the subset of the LCM language the project uses: one struct per file,
primitive and struct-typed fields, fixed and variable one- or more-dimensional arrays, consts.
A definition outside that subset is an error naming the file and line.
"""
import json
import re
import sys

PRIMITIVES = {"int8_t", "int16_t", "int32_t", "int64_t", "float", "double", "string", "boolean",
              "byte"}
IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
FIELD_RE = re.compile(r"^(" + IDENT + r"(?:\." + IDENT + r")?)\s+(" + IDENT + r")((?:\s*\[[^\]]*\])*)\s*;$")
CONST_RE = re.compile(r"^const\s+(" + IDENT + r")\s+(" + IDENT + r")\s*=\s*([^;]+);$")


class SchemaError(Exception):
    pass


def split_comment(line):
    """(code, trailing comment text or None) of one line; // inside strings does not occur."""
    i = line.find("//")
    if i < 0:
        return line.strip(), None
    return line[:i].strip(), line[i + 2:].strip()


def unit_and_description(comment):
    if comment is None:
        return "", ""
    m = re.match(r"^\[([^\]]*)\]\s*(.*)$", comment)
    if m:
        return m.group(1).strip(), m.group(2).strip()
    return "", comment


def parse_file(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    # Block comments are not used by the project's files; refuse rather than misread them.
    if "/*" in text:
        raise SchemaError(f"{path}: block comments (/* */) are not supported; use //")
    package = None
    struct = None
    pending_doc = []  # comment lines since the last code line
    in_body = False
    done = False
    for number, raw in enumerate(text.splitlines(), start=1):
        code, comment = split_comment(raw)
        where = f"{path}:{number}"
        if not code:
            if comment is not None:
                pending_doc.append(comment)
            elif not in_body:
                pending_doc.append("")
            continue
        if done:
            raise SchemaError(f"{where}: text after the struct's closing brace: '{code}'")
        if code.startswith("package"):
            m = re.match(r"^package\s+(" + IDENT + r")\s*;$", code)
            if not m:
                raise SchemaError(f"{where}: cannot read the package line '{code}'")
            package = m.group(1)
            pending_doc = []
            continue
        if struct is None:
            m = re.match(r"^struct\s+(" + IDENT + r")\s*(\{)?$", code)
            if not m:
                raise SchemaError(f"{where}: expected 'struct NAME', found '{code}'")
            doc = "\n".join(pending_doc).strip()
            struct = {"name": m.group(1), "package": package or "",
                      "embedded": comment is not None and comment.strip() == "embedded",
                      "doc": doc, "constants": [], "fields": []}
            pending_doc = []
            in_body = m.group(2) is not None
            continue
        if not in_body:
            if code != "{":
                raise SchemaError(f"{where}: expected '{{' after 'struct {struct['name']}'")
            in_body = True
            continue
        if code == "}":
            in_body = False
            done = True
            continue
        m = CONST_RE.match(code)
        if m:
            ctype, cname, value = m.groups()
            if ctype not in PRIMITIVES or ctype in ("string", "boolean", "byte"):
                raise SchemaError(f"{where}: a const of type '{ctype}' is not supported")
            unit, description = unit_and_description(comment)
            num = float(value) if ctype in ("float", "double") else int(value.strip(), 0)
            struct["constants"].append({"name": cname, "type": ctype, "value": num,
                                        "unit": unit, "description": description})
            pending_doc = []
            continue
        m = FIELD_RE.match(code)
        if not m:
            raise SchemaError(f"{where}: cannot read the field '{code}'")
        ftype, fname, dims_text = m.groups()
        dims = []
        for d in re.findall(r"\[([^\]]*)\]", dims_text):
            d = d.strip()
            if re.fullmatch(r"[0-9]+", d):
                dims.append(int(d))
            elif re.fullmatch(IDENT, d):
                known = {f["name"]: f for f in struct["fields"]}
                if d not in known or known[d]["type"] not in ("int8_t", "int16_t", "int32_t",
                                                              "int64_t") or known[d]["dims"]:
                    raise SchemaError(f"{where}: the dimension '{d}' of '{fname}' is not an "
                                      "earlier integer field of the struct")
                dims.append(d)
            else:
                raise SchemaError(f"{where}: cannot read the dimension '[{d}]' of '{fname}'")
        unit, description = unit_and_description(comment)
        if ftype not in PRIMITIVES:
            ftype = ftype.split(".")[-1]  # arm_msgs.reference_knot_t -> reference_knot_t
        struct["fields"].append({"name": fname, "type": ftype, "dims": dims, "unit": unit,
                                 "description": description,
                                 "context": "\n".join(c for c in pending_doc if c).strip()})
        pending_doc = []
    if struct is None or not done:
        raise SchemaError(f"{path}: no complete 'struct NAME {{ ... }}'")
    return struct


def main(argv):
    if len(argv) < 3 or argv[0] not in ("--json", "--cpp"):
        sys.stderr.write(__doc__)
        return 2
    mode, out, files = argv[0], argv[1], sorted(argv[2:])
    try:
        types = [parse_file(p) for p in files]
        names = {t["name"] for t in types}
        for t in types:
            for f in t["fields"]:
                if f["type"] not in PRIMITIVES and f["type"] not in names:
                    raise SchemaError(f"{t['name']}.{f['name']}: unknown type '{f['type']}'")
    except (SchemaError, OSError, ValueError) as e:
        sys.stderr.write(f"lcm_schema.py: {e}\n")
        return 1
    text = json.dumps({"types": types}, indent=1, ensure_ascii=False)
    if mode == "--cpp":
        delim = "LCMSCHEMA"
        if f"){delim}\"" in text:
            sys.stderr.write("lcm_schema.py: the definitions contain the raw-string delimiter\n")
            return 1
        # In pieces below 64 KiB: compilers need not accept a longer literal (clang's
        # -Woverlength-strings under -Wpedantic); lcm_schema.cpp joins them.
        piece = 60000
        pieces = [text[i:i + piece] for i in range(0, len(text), piece)]
        body = "".join(f"    R\"{delim}({p}){delim}\",\n" for p in pieces)
        text = ("// Generated by tools/armlog/lcm_schema.py from messages/*.lcm; do not edit.\n"
                "namespace arm::armlog {\n"
                "extern const char* const kLcmSchemaJson[];\n"
                f"const char* const kLcmSchemaJson[] = {{\n{body}    nullptr}};\n"
                "}  // namespace arm::armlog\n")
    with open(out, "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
