#!/usr/bin/env python3
"""Checks the #include lines of strata's sources against the layers of src/.

Usage: scripts/check_includes.py [ROOT]   (ROOT defaults to the repository)

It reads every .hpp and .cpp under include/, src/, tests/, examples/ and
bench/ (those that exist), prints one line per problem (file:line: the
include: what is wrong) and exits 1 if there is any; otherwise it prints
"includes: N files, no cycles" and exits 0.

Which includes are the project's own
  Every #include "..." names a project header (the tree's convention: <...>
  for system and third-party headers), except "CL/..." which is OpenCL's.
  An #include <...> whose first part is strata/ or a folder of src/ is
  treated as a project include too. A project include is looked up beside
  the including file, then in include/, then in src/ (the library's private
  include directory); strata/version.hpp is generated at configure time from
  cmake/version.hpp.in.

The rules
  (a) No cycle between folders of src/: if a file in src/A includes one in
      src/B, nothing in src/B may lead back to src/A, directly or through
      other folders. A cycle is reported with its path and, for each step,
      one include that makes it.
  (b) No OpenCL in src/core/, src/rng/, src/config/ or include/strata/: none
      of their files may include <CL/...> (or "CL/..."), directly or through
      project headers they include (a core header including
      "cl/device.hpp" counts). The chain is reported.
  (c) A public header (include/strata/) includes only other public headers,
      "strata/...".
  (d) Every project include names a file that exists.
  (e) The layers: a file in src/FOLDER may include project headers only
      from the folders listed for it in ALLOWED below:
        core       strata, core
        rng        strata, core, rng
        cl         strata, core, rng, cl
        scene      strata, core, scene
        config     strata, core, scene, config
        integrate  strata, core, rng, cl, config, integrate
        render     strata, core, rng, cl, scene, config, render
        run        everything but cli
        cli        everything
      so the order is strata < core < rng < cl, scene < config < integrate,
      render < run < cli. scene holds what a render's scene is made of on
      the host (meshes, their BVH), which the config reader already needs to
      refuse a bad OBJ. core may not include rng: nothing in core draws random numbers
      today (the sequences live in rng/, the bookkeeping of samples in core/),
      and rng may build on core. A folder of src/ missing from ALLOWED is
      itself a problem, so a new layer gets a rule when it is made. tests/,
      examples/ and bench/ may include anything that exists.

Exceptions
  EXCEPTIONS lists single includes that break rule (e) and are allowed for
  now, each with its reason. They are printed on every run. An exception
  whose file still exists but no longer has that include is a problem, so
  the list only shrinks. Exceptions waive nothing but rule (e).
"""

import os
import re
import sys
from collections import defaultdict, deque

SCANNED_DIRS = ["include", "src", "tests", "examples", "bench"]
EXTENSIONS = (".hpp", ".cpp")
SEARCH_PATH = ["include", "src", "."]  # after the including file's own folder; "." for kernels/common/shared.h
# The numbers the host shares with the kernels: plain #defines that any
# layer but the public headers may include.
SHARED_WITH_KERNELS = "kernels/common/shared.h"
# Tests also find their shared support (tests/CMakeLists.txt puts it on
# their include path).
TEST_SEARCH_PATH = ["tests/support"]
GENERATED = {"strata/version.hpp": "cmake/version.hpp.in"}
NO_OPENCL = ["src/core/", "src/rng/", "src/scene/", "src/config/", "include/strata/"]
PUBLIC = "include/strata/"
FREE = {"tests", "examples", "bench"}  # may include any project header

_ALL = {"strata", "core", "rng", "cl", "scene", "config", "integrate", "render", "run", "cli"}
ALLOWED = {
    "core": {"strata", "core"},
    "rng": {"strata", "core", "rng"},
    "cl": {"strata", "core", "rng", "cl"},
    "scene": {"strata", "core", "scene"},
    "config": {"strata", "core", "scene", "config"},
    "integrate": {"strata", "core", "rng", "cl", "config", "integrate"},
    "render": {"strata", "core", "rng", "cl", "scene", "config", "render"},
    "run": _ALL - {"cli"},
    "cli": _ALL,
}

# (file, include): why it is allowed for now.
EXCEPTIONS = {}

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def layer_of(rel):
    """The layer a file (path relative to the root) belongs to, or None."""
    parts = rel.split("/")
    if rel.startswith(PUBLIC):
        return "strata"
    if parts[0] == "src":
        return parts[1] if len(parts) > 2 else "src"
    if parts[0] in FREE:
        return parts[0]
    return None


def scan(root):
    files = []
    for top in SCANNED_DIRS:
        base = os.path.join(root, top)
        if not os.path.isdir(base):
            continue
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
            for name in sorted(filenames):
                if name.endswith(EXTENSIONS):
                    path = os.path.join(dirpath, name)
                    files.append(os.path.relpath(path, root).replace(os.sep, "/"))
    return files


def read_includes(root, rel):
    """[(line number, delimiter, name)] of a file's #include lines."""
    out = []
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE_RE.match(line)
            if m:
                out.append((number, m.group(1), m.group(2).strip()))
    return out


def is_opencl(name):
    return name.startswith("CL/")


def is_project(delim, name, src_layers):
    if is_opencl(name):
        return False
    if delim == '"':
        return True
    first = name.split("/")[0]
    return "/" in name and (first == "strata" or first in src_layers)


def resolve(root, rel, delim, name):
    """The included file's path relative to root, or None if there is none."""
    candidates = []
    if delim == '"':
        candidates.append(os.path.join(os.path.dirname(rel), name))
    candidates += [os.path.join(d, name) for d in SEARCH_PATH]
    if rel.startswith("tests/"):
        candidates += [os.path.join(d, name) for d in TEST_SEARCH_PATH]
    for c in candidates:
        c = os.path.normpath(c).replace(os.sep, "/")
        if not c.startswith("../") and os.path.isfile(os.path.join(root, c)):
            return c
    if name in GENERATED and os.path.isfile(os.path.join(root, GENERATED[name])):
        return GENERATED[name]
    return None


def find_cycle(graph, component):
    """A shortest cycle through the first node of a strongly connected set."""
    start = min(component)
    parent = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        for nxt in sorted(graph[node]):
            if nxt not in component:
                continue
            if nxt == start:
                path = [node]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])
                return list(reversed(path)) + [start]
            if nxt not in parent:
                parent[nxt] = node
                queue.append(nxt)
    return None


def components(graph):
    """Strongly connected components of a small graph (Tarjan)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            out.append(comp)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def check(root):
    files = scan(root)
    src_layers = {layer_of(f) for f in files if f.startswith("src/")}
    problems, notes = [], []

    includes = {f: read_includes(root, f) for f in files}
    # Per file: [(line, shown include, resolved path or None)] of project includes.
    project = defaultdict(list)
    opencl = defaultdict(list)  # file -> [(line, shown include)]
    for f in files:
        for line, delim, name in includes[f]:
            shown = f'{delim}{name}{">" if delim == "<" else chr(34)}'
            if is_opencl(name):
                opencl[f].append((line, shown))
            elif is_project(delim, name, src_layers):
                target = resolve(root, f, delim, name)
                project[f].append((line, shown, name, target))
                if target is None:
                    problems.append(f"{f}:{line}: {shown}: no such project header "
                                    f"(looked beside the file, in {', '.join(SEARCH_PATH)}/)")

    # (c) and (e): what each layer may include.
    for layer in sorted(src_layers - set(ALLOWED)):
        example = next(f for f in files if layer_of(f) == layer)
        problems.append(f"{example}:1: src/{layer}/ is not a known layer: give it a rule "
                        f"in ALLOWED in scripts/check_includes.py")
    used_exceptions = set()
    for f in files:
        layer = layer_of(f)
        for line, shown, name, target in project[f]:
            if target is None:
                continue
            to = layer_of(target)
            if to is None and target in GENERATED.values():
                to = "strata"
            if target == SHARED_WITH_KERNELS and layer != "strata":
                continue  # plain #defines, below every layer
            if layer == "strata":
                if to != "strata":
                    problems.append(f"{f}:{line}: {shown}: a public header includes an "
                                    f"internal one; include/strata/ may include only strata/...")
            elif layer in ALLOWED and to not in ALLOWED[layer]:
                if (f, name) in EXCEPTIONS:
                    used_exceptions.add((f, name))
                    notes.append(f"{f}:{line}: {shown}: {layer} may not include {to}, allowed "
                                 f"for now: {EXCEPTIONS[(f, name)]}")
                else:
                    allowed = ", ".join(sorted(ALLOWED[layer]))
                    problems.append(f"{f}:{line}: {shown}: {layer} may not include "
                                    f"from {to} (it may include {allowed})")
    for (f, name), why in sorted(EXCEPTIONS.items()):
        if (f, name) not in used_exceptions and os.path.isfile(os.path.join(root, f)):
            problems.append(f"{f}:1: \"{name}\": listed in EXCEPTIONS but no longer a "
                            f"violation; remove it from scripts/check_includes.py")

    # (b): OpenCL, directly or through project headers.
    reaches = {}  # file -> chain of (file, line, shown) ending at a CL include, or None

    def opencl_chain(f, seen):
        if f in reaches:
            return reaches[f]
        if f in seen:
            return None
        seen.add(f)
        chain = None
        if opencl[f]:
            line, shown = opencl[f][0]
            chain = [(f, line, shown)]
        else:
            for line, shown, _, target in project[f]:
                if target in includes:
                    sub = opencl_chain(target, seen)
                    if sub:
                        chain = [(f, line, shown)] + sub
                        break
        seen.discard(f)
        reaches[f] = chain
        return chain

    for f in files:
        if not any(f.startswith(p) for p in NO_OPENCL):
            continue
        for line, shown in opencl[f]:
            problems.append(f"{f}:{line}: {shown}: OpenCL is kept out of src/core, src/rng, "
                            f"src/config and include/strata")
        for line, shown, _, target in project[f]:
            sub = opencl_chain(target, set()) if target in includes else None
            if sub:
                path = " -> ".join(f"{g}:{n} {s}" for g, n, s in sub)
                problems.append(f"{f}:{line}: {shown}: reaches OpenCL ({path}); OpenCL is "
                                f"kept out of src/core, src/rng, src/config and include/strata")

    # (a): cycles between folders of src/.
    graph = defaultdict(set)
    witness = {}
    for f in files:
        a = layer_of(f)
        if not f.startswith("src/"):
            continue
        graph[a]
        for line, shown, _, target in project[f]:
            if target and target.startswith("src/"):
                b = layer_of(target)
                if a != b:
                    graph[a].add(b)
                    witness.setdefault((a, b), f"{f}:{line} {shown}")
    for comp in components(graph):
        if len(comp) < 2:
            continue
        cycle = find_cycle(graph, comp)
        steps = "; ".join(f"{a} -> {b}: {witness[(a, b)]}" for a, b in zip(cycle, cycle[1:]))
        first = witness[(cycle[0], cycle[1])]
        problems.append(f"{first.split(' ')[0]}: cycle between folders of src/: "
                        f"{' -> '.join(cycle)} ({steps})")

    return files, problems, notes


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    root = os.path.abspath(root)
    files, problems, notes = check(root)
    for n in notes:
        print(f"note: {n}")
    if problems:
        for p in problems:
            print(p)
        print(f"includes: {len(files)} files, {len(problems)} problem(s)")
        return 1
    print(f"includes: {len(files)} files, no cycles")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
