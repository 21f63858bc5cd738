#!/usr/bin/env python3
"""One definition of each type across the program: the -Wodr rule, checked on the source text.

Every struct, class, union and enum that core/ and server/ define in namespace fieldtune outside an anonymous
namespace must be defined once (GCC reports two different definitions only under -flto -Wodr, and only when both
reach the final link). Nested types count by their full name (Outer::Inner). Exit 1 naming every type defined more
than once and where; --self-test (run first, always) plants a duplicate and must find it.
"""
import argparse
import os
import re
import sys
import tempfile

TOKEN = re.compile(r'//[^\n]*|/\*.*?\*/|R"(\w*)\(.*?\)\1"|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'|'
                   r'\b(?:namespace|struct|class|union|enum)\b|[A-Za-z_]\w*(?:::[A-Za-z_]\w*)*|[{};()<>=:]|\S', re.S)


def definitions(text):
    """(qualified name, line) of every type defined in namespace fieldtune, not in an anonymous namespace."""
    out = []
    stack = []  # one entry per open brace: ("ns", name) | ("type", name) | ("other", None)
    pending = None  # the scope the next "{" opens
    tokens = [(m.group(0), text.count("\n", 0, m.start()) + 1) for m in TOKEN.finditer(text)]
    i = 0
    while i < len(tokens):
        tok, line = tokens[i]
        if tok.startswith(("//", "/*", '"', "'", 'R"')):
            i += 1
            continue
        if tok == "namespace":
            j = i + 1
            name = ""
            while j < len(tokens) and tokens[j][0] not in ("{", ";", "="):
                name += tokens[j][0]
                j += 1
            pending = ("ns", name)
            i = j
            continue
        if tok in ("struct", "class", "union", "enum"):
            j = i + 1
            if tokens[j][0] in ("class", "struct"):  # enum class
                j += 1
            name = tokens[j][0] if re.match(r"[A-Za-z_]", tokens[j][0]) else None
            # A definition: the name is followed (through bases, final, an underlying type) by "{" before ";"/"("/">".
            k = j + 1
            while k < len(tokens) and tokens[k][0] not in ("{", ";", "(", ")", ">", "="):
                k += 1
            if name and k < len(tokens) and tokens[k][0] == "{":
                pending = ("type", name, line)
                i = k
                continue
            i += 1
            continue
        if tok == "{":
            scope = pending or ("other", None)
            pending = None
            if scope[0] == "type":
                names = [s[1] for s in stack if s[0] in ("ns", "type")]
                in_fieldtune = any(s == ("ns", "fieldtune") for s in stack)
                anonymous = any(s[0] == "ns" and s[1] == "" for s in stack)
                in_function = any(s[0] == "other" for s in stack)
                if in_fieldtune and not anonymous and not in_function:
                    types = [s[1] for s in stack if s[0] == "type"]
                    out.append(("::".join(types + [scope[1]]), scope[2]))
                stack.append(("type", scope[1]))
            else:
                stack.append(scope)
        elif tok == "}":
            if stack:
                stack.pop()
        elif tok == ";":
            pending = None if pending and pending[0] == "ns" else pending
        i += 1
    return out


def check(root):
    seen = {}
    for top in ("core", "server"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for name in sorted(names):
                if name.endswith((".h", ".cc")):
                    path = os.path.join(dirpath, name)
                    with open(path, encoding="utf-8", errors="replace") as f:
                        text = f.read()
                    rel = os.path.relpath(path, root).replace(os.sep, "/")
                    for qname, line in definitions(text):
                        seen.setdefault(qname, []).append(f"{rel}:{line}")
    return {name: places for name, places in seen.items() if len(places) > 1}, len(seen)


def self_test():
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "core"))
        os.makedirs(os.path.join(tmp, "server"))
        with open(os.path.join(tmp, "core/a.h"), "w") as f:
            f.write("namespace fieldtune {\nstruct Twice {\n  int a;\n};\nstruct Once { struct Inner {}; };\n}\n")
        with open(os.path.join(tmp, "server/b.cc"), "w") as f:
            f.write("namespace fieldtune {\nnamespace {\nstruct Once {};\n}\nstruct Twice { double b; };\n"
                    "void F() { struct Local {}; }\n}\n")
        dups, _ = check(tmp)
    return set(dups) == {"Twice"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    args = parser.parse_args()
    if not self_test():
        print("self-test: a planted duplicate definition was not found (or a false one was)")
        return 1
    dups, count = check(os.path.abspath(args.root))
    for name, places in sorted(dups.items()):
        print(f"fieldtune::{name} is defined {len(places)} times: {', '.join(places)}")
    print(f"one-definition check: {count} types, {len(dups)} defined more than once")
    return 1 if dups else 0


if __name__ == "__main__":
    sys.exit(main())
