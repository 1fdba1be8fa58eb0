#!/usr/bin/env python3
"""Narrow compactor-core's public surface to what its users write.

Every `pub` item of the core (fn, struct, enum, trait, const, static, type; methods too) becomes
`pub(crate)`, except the names a `pub use` re-exports: those lines, and the `pub mod` lines, are the
facade and are written by hand in lib.rs and the mod.rs files. Then the users are compiled (the
workspace, all targets; the core without default features; the Python crate; the doc tests) and
every item a diagnostic points at (a private item, a private method, a type more private than the
public item that uses it) is made `pub` again, until they compile. Items nothing uses at all come
back too, so the tree stays warning-free, and are printed ("used by nothing") for deletion. Last, `cargo fix` applies
`unreachable_pub` (the `pub` fields and methods of items now crate-private), and public docs that
link to an item now crate-private name it in code font instead.

Re-run it after a merge that brings `pub` lines back:

    python3 tools/narrow-pub.py            # narrow, restore, fix; prints the count
    python3 tools/narrow-pub.py --no-py    # without the Python crate (no pyo3 build)

The fuzz targets (fuzz/, outside the workspace) are not compiled: what they call is listed in
FUZZ_CALLS below and kept public. Run from anywhere inside the repository; it edits
crates/compactor-core/src in place, so start from a clean tree.
"""

import os
import re
import subprocess
import sys

ROOT = subprocess.run(
    ["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True
).stdout.strip()
CORE = os.path.join(ROOT, "crates", "compactor-core", "src")
ITEM = re.compile(
    r"^(\s*)pub (?=(?:const |unsafe |async )*(?:fn|struct|enum|trait|const|static|type) )"
)
NAME = re.compile(
    r"^\s*pub(?:\(crate\))? (?:const |unsafe |async )*(?:fn|struct|enum|trait|const|static|type) (\w+)"
)
COUNT = re.compile(r"^\s*pub (fn|struct|enum|trait|const|static|type|mod|use) ")
LOCATION = re.compile(r"^\s*(?:-->|:::) (.+?):(\d+):\d+")
DEAD = re.compile(r"never (used|constructed|read)|is never")
# (type, method) pairs the fuzz targets call; they build outside the workspace.
FUZZ_CALLS = [
    ("Scenario", "from_toml_str"),
    ("Scenario", "from_toml_str_with_overrides"),
    ("ModelParams", "validate"),
    ("PlateModel", "new"),
    ("PlateModel", "equilibrium"),
]


def core_files():
    for dirpath, _, files in os.walk(CORE):
        for f in sorted(files):
            if f.endswith(".rs"):
                yield os.path.join(dirpath, f)


def read(path):
    with open(path) as f:
        return f.read().split("\n")


def write(path, lines):
    with open(path, "w") as f:
        f.write("\n".join(lines))


def reexported_names():
    """Every name a `pub use` in the core names (its last path segment or its alias)."""
    names = set()
    for path in core_files():
        text = "\n".join(read(path))
        for m in re.finditer(r"^\s*pub use ([^;]*);", text, re.M):
            for part in re.split(r"[{},]", m.group(1)):
                part = part.strip()
                if part:
                    names.add(re.split(r"\s+as\s+|::", part)[-1].strip())
    return names


def impl_type_at(lines, i):
    """The type of the `impl` block a line sits in (the last `impl ... Type` at column 0)."""
    for j in range(i, -1, -1):
        m = re.match(r"^impl(?:<[^>]*>)? (?:[\w:<>, ]+ for )?(\w+)", lines[j])
        if m:
            return m.group(1)
        if j < i and lines[j].startswith("}"):
            return None
    return None


def narrow():
    """`pub` -> `pub(crate)` on every item line but the re-exported; returns the set narrowed."""
    keep = reexported_names()
    narrowed = set()
    for path in core_files():
        lines = read(path)
        changed = False
        for i, line in enumerate(lines):
            m = ITEM.match(line)
            if not m:
                continue
            name = NAME.match(line).group(1)
            if name in keep and not line.startswith((" ", "\t")):
                continue
            if (impl_type_at(lines, i), name) in FUZZ_CALLS:
                continue
            lines[i] = line[: m.end(1)] + "pub(crate) " + line[m.end():]
            narrowed.add((path, i))
            changed = True
        if changed:
            write(path, lines)
    return narrowed


def run(cmd, cwd=ROOT, env=None):
    print("+", " ".join(cmd), flush=True)
    e = dict(os.environ, CARGO_INCREMENTAL="0", CARGO_TERM_COLOR="never", **(env or {}))
    p = subprocess.run(cmd, cwd=cwd, env=e, capture_output=True, text=True)
    return p.returncode, p.stdout + "\n" + p.stderr


def blocks(output):
    """The output's diagnostics, each a list of lines."""
    out, cur = [], None
    for line in output.split("\n"):
        if re.match(r"^(error|warning)(\[\w+\])?: ", line):
            cur = [line]
            out.append(cur)
        elif cur is not None:
            cur.append(line)
    return out


def item_line(lines, i):
    """The item line at or just below a location (past attributes and doc comments)."""
    while i < len(lines) and re.match(r"^\s*(#\[|///|//!|$)", lines[i]):
        i += 1
    return i


def restore(output, cwd, narrowed, dead=None):
    """Makes `pub` again every narrowed item a diagnostic points at, but those only `dead_code`
    points at (collected in `dead`, if given); returns how many it restored."""
    restored = 0
    for b in blocks(output):
        if dead is not None and DEAD.search(b[0]):
            dead.append((cwd, b))
            continue
        for line in b:
            m = LOCATION.match(line)
            if not m:
                continue
            path = os.path.normpath(os.path.join(cwd, m.group(1)))
            if not path.startswith(CORE + os.sep):
                continue
            lines = read(path)
            i = item_line(lines, int(m.group(2)) - 1)
            if (path, i) not in narrowed or "pub(crate) " not in lines[i]:
                continue
            lines[i] = lines[i].replace("pub(crate) ", "pub ", 1)
            write(path, lines)
            narrowed.discard((path, i))
            restored += 1
            if dead is None:
                print(f"  used by nothing: {os.path.relpath(path, ROOT)}:{i + 1}: {lines[i].strip()}")
    return restored


def checks(with_py):
    yield ["cargo", "check", "--workspace", "--all-targets", "--keep-going"], ROOT, None
    yield (
        ["cargo", "check", "-p", "compactor-core", "--no-default-features", "--all-targets"],
        ROOT,
        None,
    )
    if with_py:
        py = os.path.join(ROOT, "crates", "compactor-py")
        yield (
            ["cargo", "clippy", "--release", "--all-targets", "--no-deps"],
            py,
            {"CARGO_TARGET_DIR": os.path.join(ROOT, "target", "py")},
        )


def converge(narrowed, with_py, doc):
    """Compiles the users until no diagnostic points at a narrowed item; returns the failures.
    An item only `dead_code` points at once nothing else does is used by no one: it is made
    public again (so the tree has no warning) and printed, to be deleted."""
    while True:
        restored, failures, dead = 0, [], []
        steps = list(checks(with_py))
        if doc:
            steps.append((["cargo", "test", "--doc", "-p", "compactor-core", "-p", "field-io",
                           "-p", "compactor-cli"], ROOT, None))
        for cmd, cwd, env in steps:
            code, output = run(cmd, cwd, env)
            n = restore(output, cwd, narrowed, dead)
            print(f"  {n} made public again", flush=True)
            restored += n
            if code != 0 and n == 0:
                failures.append(output)
        if restored == 0 and not failures and dead:
            restored = sum(restore("\n".join(b), cwd, narrowed) for cwd, b in dead)
        if restored == 0:
            return failures


PRIVATE_LINK = re.compile(r"links to private item `([^`]+)`")


def unlink_private_docs():
    """Public docs that link to an item now crate-private name it in code font instead; returns
    how many links it changed (rustdoc stops at the first crate it cannot document)."""
    code, output = run(
        ["cargo", "doc", "--no-deps", "--all-features", "-p", "compactor-core", "-p", "field-io",
         "-p", "compactor-cli"],
        env={"RUSTDOCFLAGS": "-D warnings"},
    )
    changed = 0
    for b in blocks(output):
        if not PRIVATE_LINK.search(b[0]):
            continue
        m = next((LOCATION.match(line) for line in b if LOCATION.match(line)), None)
        col = re.search(r":(\d+):(\d+)$", next(line for line in b if LOCATION.match(line)))
        path = os.path.normpath(os.path.join(ROOT, m.group(1)))
        lines = read(path)
        i, c = int(m.group(2)) - 1, int(col.group(2)) - 1
        c = lines[i].rfind("[", 0, c + 1)  # the span is the link's target, inside its brackets
        link = re.match(r"\[([^\]]*)\](\([^)]*\)|\[[^\]]*\])?", lines[i][c:])
        if not link:
            continue
        lines[i] = lines[i][:c] + link.group(1) + lines[i][c + link.end():]
        write(path, lines)
        changed += 1
    return changed


def count():
    return sum(1 for p in core_files() for line in read(p) if COUNT.match(line))


def main():
    with_py = "--no-py" not in sys.argv
    before = count()
    narrowed = narrow()
    print(f"{len(narrowed)} items narrowed to pub(crate)")
    failures = converge(narrowed, with_py, doc=False)
    if not failures:
        failures = converge(narrowed, with_py, doc=True)
    if failures:
        print("\n".join(failures[-1].split("\n")[-80:]))
        sys.exit("narrow-pub: the users do not compile for a reason other than a narrowed item")
    # unreachable_pub: the `pub` fields and methods of the items now crate-private.
    run(["cargo", "fix", "-p", "compactor-core", "--lib", "--allow-dirty", "--allow-staged"])
    while unlink_private_docs():
        pass
    run(["cargo", "fmt", "--all"])
    print(f"pub items in the core: {before} -> {count()}")


if __name__ == "__main__":
    main()
