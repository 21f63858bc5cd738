#!/usr/bin/env python3
"""The rooms' include rules, checked on the source text (DESIGN.md, layout; server/*/CMakeLists.txt).

Each file of core/ and server/<room>/ may include project headers only from the rooms its room may use, and the
transitive closure of its includes may reach <sqlite3.h> only from server/store/ and <httplib.h> only from
server/http/. Third-party numeric headers (Eigen, NLopt, Boost) stay in core's .cc files. Exit 1 with one line per
broken rule; 0 when every rule holds. --self-test proves the check fails on a planted violation.
"""
import argparse
import os
import re
import sys
import tempfile

# room -> the rooms it may include (itself always).
ALLOWED = {
    "core": set(),
    "schema": set(),
    "server/base": {"core"},
    "server/store": {"core", "schema", "server/base"},
    "server/codec": {"core", "server/base", "server/store"},
    "server/live": {"core", "server/base", "server/store", "server/codec"},
    "server/http": {"core", "schema", "server/base", "server/store", "server/codec", "server/live"},
    "server/cli": {"core", "server/base", "server/store", "server/codec", "server/live", "server/http"},
}
# Where a room may use only some headers of a room it may include: the codecs see the store's domain types, never
# the Store itself.
ONLY_HEADERS = {("server/codec", "server/store"): {"server/store/types.h"}}
# A system header a room owns: no file of another room may reach it, directly or through a project header.
OWNED = {"sqlite3.h": "server/store", "httplib.h": "server/http"}
# Headers only core's .cc files may include (public core headers stay plain value types).
CORE_CC_ONLY = ("Eigen/", "nlopt", "boost/")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def room_of(path):
    for room in sorted(ALLOWED, key=len, reverse=True):
        if path == room or path.startswith(room + "/"):
            return room
    return None


def scan(root):
    """{relative path: [(kind, header)]} for every .h/.cc/.cpp under the checked rooms."""
    files = {}
    for top in ("core", "server", "schema"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for name in names:
                if name.endswith((".h", ".cc", ".cpp")):
                    full = os.path.join(dirpath, name)
                    rel = os.path.relpath(full, root).replace(os.sep, "/")
                    with open(full, encoding="utf-8", errors="replace") as f:
                        files[rel] = INCLUDE.findall(f.read())
    return files


def check(root):
    files = scan(root)
    errors = []
    closure_cache = {}

    def system_closure(path, seen):
        """System headers reached from `path` through project headers."""
        if path in closure_cache:
            return closure_cache[path]
        out = {}
        for kind, header in files.get(path, []):
            if kind == "<":
                out.setdefault(header, path)
            elif header in files and header not in seen:
                seen.add(header)
                for h, via in system_closure(header, seen).items():
                    out.setdefault(h, via)
        closure_cache[path] = out
        return out

    for path, includes in sorted(files.items()):
        room = room_of(path)
        if room is None:
            errors.append(f"{path}: not in any room of DESIGN.md's layout")
            continue
        for kind, header in includes:
            if kind == '"':
                target = room_of(header)
                if target is None and header not in files:
                    continue  # a generated header of the build tree (none today) or a bad path the compiler reports
                if target != room and target not in ALLOWED[room]:
                    errors.append(f"{path}: includes {header} ({target}), which {room} may not use")
                elif header not in ONLY_HEADERS.get((room, target), {header}):
                    errors.append(f"{path}: includes {header}; {room} may use only "
                                  f"{', '.join(sorted(ONLY_HEADERS[(room, target)]))} of {target}")
            elif room == "core" and path.endswith(".h") and header.startswith(CORE_CC_ONLY):
                errors.append(f"{path}: a public core header includes <{header}> (keep it in the .cc file)")
        for header, via in system_closure(path, {path}).items():
            owner = OWNED.get(header)
            if owner and room != owner:
                errors.append(f"{path}: reaches <{header}> (through {via}), which only {owner} may see")
    return errors, len(files)


def self_test(root):
    """Plants a core file that includes the store and an http-free file that reaches httplib: both must be found."""
    with tempfile.TemporaryDirectory() as tmp:
        for d in ("core", "server/http", "server/codec", "server/store"):
            os.makedirs(os.path.join(tmp, d))
        with open(os.path.join(tmp, "core/bad.cc"), "w") as f:
            f.write('#include "server/store/store.h"\n')
        with open(os.path.join(tmp, "server/store/store.h"), "w") as f:
            f.write("#include <sqlite3.h>\n")
        with open(os.path.join(tmp, "server/http/http.h"), "w") as f:
            f.write("#include <httplib.h>\n")
        with open(os.path.join(tmp, "server/codec/leak.cc"), "w") as f:
            f.write('#include "server/http/http.h"\n#include "server/store/store.h"\n')
        errors, _ = check(tmp)
    want = ["core/bad.cc: includes server/store/store.h", "server/codec/leak.cc: includes server/http/http.h",
            "server/codec/leak.cc: reaches <httplib.h>", "server/codec/leak.cc: includes server/store/store.h;"]
    missing = [w for w in want if not any(e.startswith(w) for e in errors)]
    for w in missing:
        print(f"self-test: the check missed '{w}'")
    return not missing


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    args = parser.parse_args()
    if not self_test(args.root):
        return 1
    errors, count = check(os.path.abspath(args.root))
    for e in errors:
        print(e)
    print(f"include rules: {count} files, {len(errors)} broken rules")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
