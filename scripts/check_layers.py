#!/usr/bin/python3
"""Checks the floor plan of plugin/: no include cycles, no upward ties.

Every source under plugin/src/<area>/ belongs to its area. A public header
plugin/include/jointkin/X.h belongs to the area of the X.cpp that implements
it (or to the area PUBLIC_HEADER_AREA names when no X.cpp exists). An include
from area A to area B is allowed only when B is A itself or in ALLOWED[A];
The front ends plugin/cli/ and plugin/python/ (the Python binding) may include
only public headers (and their own files). Exit 1, listing each offence.

    /usr/bin/python3 scripts/check_layers.py [REPO]
"""
import pathlib
import re
import sys

# What each area may use: dependencies point only down (see docs/architecture.md).
ALLOWED = {
    "support": set(),
    "trials": {"support"},
    "formats": {"trials", "support"},
    "kinematics": {"trials", "support"},
    "documents": {"kinematics", "formats", "trials", "support"},
    "results": {"kinematics", "trials", "support"},
    "run": {"documents", "results", "kinematics", "formats", "trials", "support"},
}
# Public headers that have no .cpp of the same name.
PUBLIC_HEADER_AREA = {"version.h": "support", "jointkin.h": "run"}
# Programs over the library's public headers, each in plugin/<name>/.
FRONT_ENDS = ("cli", "python")

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def main():
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    src, inc = repo / "plugin/src", repo / "plugin/include/jointkin"
    problems = []
    area_of = {}  # node name -> area; node names: "src/<area>/f", "jointkin/f", "cli/f"
    for f in src.rglob("*"):
        if f.suffix in (".cpp", ".h"):
            rel = f.relative_to(src)
            if len(rel.parts) != 2 or rel.parts[0] not in ALLOWED:
                problems.append(f"plugin/src/{rel}: not in one of the areas {sorted(ALLOWED)}")
                continue
            area_of[f"src/{rel}"] = rel.parts[0]
    cpp_area = {pathlib.Path(n).stem: a for n, a in area_of.items() if n.endswith(".cpp")}
    for h in sorted(inc.glob("*.h")) + sorted(inc.glob("*.h.in")):
        name = h.name.replace(".h.in", ".h")
        area = PUBLIC_HEADER_AREA.get(name) or cpp_area.get(name[:-2])
        if area is None:
            problems.append(f"plugin/include/jointkin/{name}: no {name[:-2]}.cpp in any area; "
                            "add it to PUBLIC_HEADER_AREA in scripts/check_layers.py")
            continue
        area_of[f"jointkin/{name}"] = area
    files = {n: (src / n[4:] if n.startswith("src/") else inc / n[9:]) for n in area_of}
    for front in FRONT_ENDS:
        for f in (repo / "plugin" / front).glob("*"):
            if f.suffix in (".cpp", ".h"):
                files[f"{front}/{f.name}"] = f
                area_of[f"{front}/{f.name}"] = front

    edges = {}
    for node, path in files.items():
        if not path.exists():
            path = path.with_name(path.name + ".in")
        targets = []
        for target in INCLUDE.findall(path.read_text(errors="replace")):
            if target.startswith("jointkin/"):
                t = target
            elif area_of[node] in FRONT_ENDS:
                t = f"{area_of[node]}/{target}"
            else:
                t = f"src/{target}"
            if t not in area_of:
                if area_of[node] in FRONT_ENDS and not target.startswith("jointkin/") \
                        and t not in files:
                    problems.append(f"plugin/{node}: includes \"{target}\", which is not a public header")
                continue
            a, b = area_of[node], area_of[t]
            if a in FRONT_ENDS:
                if not (t.startswith("jointkin/") or t.startswith(f"{a}/")):
                    problems.append(f"plugin/{node}: the {a} front end may include only public "
                                    f"headers, not \"{target}\"")
            elif b in FRONT_ENDS or (b != a and b not in ALLOWED[a]):
                problems.append(f"plugin/{node} ({a}) includes \"{target}\" ({b}): "
                                f"{a} may use only {sorted(ALLOWED[a]) or 'nothing of ours'}")
            targets.append(t)
        edges[node] = targets

    # Cycles: depth-first search over the file graph.
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in edges.get(n, []):
            if state.get(m) == 1:
                cycle = stack[stack.index(m):] + [m]
                problems.append("include cycle: " + " -> ".join(cycle))
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(edges):
        if n not in state:
            visit(n)

    def shown(text):  # node names back to repository paths
        return re.sub(r"plugin/jointkin/", "plugin/include/jointkin/", text)

    for p in problems:
        print(shown(p))
    print(f"check_layers: {len(files)} files, {sum(map(len, edges.values()))} includes, "
          f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
