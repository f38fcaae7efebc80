#!/usr/bin/env python3
"""The libraries' link graph as docs/architecture.md draws it, from CMake's own report.

    cmake -S . -B build --graphviz=build/graph/saga.dot
    python3 scripts/architecture_graph.py build/graph/saga.dot            # prints the mermaid block
    python3 scripts/architecture_graph.py build/graph/saga.dot --check docs/architecture.md

Keeps the project's libraries (saga_*) and its programs (apps/saga, the two ROS nodes), drops external
libraries, tests and benchmarks. An edge "A --> B" says B links A directly (CMake's
target_link_libraries, PUBLIC or PRIVATE). With --check it exits 1, naming the differing edges,
when the document's first mermaid block is not that graph.
"""
import re
import sys

# The programs as the document names them.
PROGRAMS = {"saga_cli": ("apps", "apps/saga"), "saga_node": ("saga_node", "ros: saga_node"),
            "saga_sim_node": ("saga_sim_node", "ros: saga_sim_node")}


def node_name(label):
    """A node's id and its label in the document, or None when the graph leaves it out."""
    target = label.split("\\n")[0]
    if target in PROGRAMS:
        return PROGRAMS[target]
    if not target.startswith("saga_") or target in ("saga_layers", "saga_ros_messages", "saga_ros_bridge"):
        return None
    module = target[len("saga_"):]
    folder = module
    for prefix in ("plan_",):
        if module.startswith(prefix):
            folder = "plan/" + module[len(prefix):]
    if module == "learned":
        folder = "plan/learned"
    return module, folder


def graph(dot_text):
    names = {}
    for m in re.finditer(r'"(node\d+)" \[ label = "([^"]*)"', dot_text):
        n = node_name(m.group(2))
        if n:
            names[m.group(1)] = n
    edges = set()
    for m in re.finditer(r'"(node\d+)" -> "(node\d+)"', dot_text):
        a, b = m.group(1), m.group(2)
        if a in names and b in names and names[a][0] != names[b][0]:
            edges.add((names[b][0], names[a][0]))  # b is linked by a: drawn b --> a
    labels = {n[0]: n[1] for n in names.values()}
    return edges, labels


def mermaid(edges, labels):
    lines = ["graph BT"]
    for m in sorted(labels):
        lines.append(f'  {m}["{labels[m]}"]')
    for a, b in sorted(edges):
        lines.append(f"  {a} --> {b}")
    return "\n".join(lines)


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        edges, labels = graph(f.read())
    if not edges:
        print(f"architecture_graph.py: no saga library edges in {argv[1]} (not CMake's --graphviz output?)",
              file=sys.stderr)
        return 2
    text = mermaid(edges, labels)
    if len(argv) >= 3 and argv[2] == "--check":
        if len(argv) < 4:
            print("architecture_graph.py: --check needs the document's path", file=sys.stderr)
            return 2
        with open(argv[3]) as f:
            doc = f.read()
        block = re.search(r"```mermaid\n(.*?)```", doc, re.S)
        if not block:
            print(f"{argv[3]}: no mermaid block", file=sys.stderr)
            return 1
        drawn = set(re.findall(r"^\s*(\w+) --> (\w+)\s*$", block.group(1), re.M))
        # A program this configuration does not build (the ROS nodes without roscpp, the Python
        # module without pybind11) is left out of the comparison, and said so.
        absent = sorted({n for e in drawn for n in e if n not in labels})
        if absent:
            print(f"architecture_graph.py: not built here, not compared: {', '.join(absent)}", file=sys.stderr)
            drawn = {e for e in drawn if e[0] in labels and e[1] in labels}
        missing, extra = sorted(edges - drawn), sorted(drawn - edges)
        for a, b in missing:
            print(f"{argv[3]}: CMake links {b} to {a}, the document does not draw it", file=sys.stderr)
        for a, b in extra:
            print(f"{argv[3]}: the document draws {a} --> {b}, CMake links no such thing", file=sys.stderr)
        return 1 if missing or extra else 0
    print("```mermaid\n" + text + "\n```")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
