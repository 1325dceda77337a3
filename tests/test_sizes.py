"""Issue 19's size limits: no module of robosim_cli over 500 lines, no function over 80.

A function is every `def` and `async def`: module-level functions, methods and
functions nested in either, each counted on its own from its `def` line to its last
line (`end_lineno - lineno + 1`; decorators above the `def` are not counted). A
module's lines are the lines of its text. `python tests/test_sizes.py` prints every
module and function over its limit.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "robosim_cli"
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80


def modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def module_lines(text: str) -> int:
    return len(text.splitlines())


def functions(text: str, filename: str = "<text>") -> list[tuple[int, str, int]]:
    """(line of the def, qualified name, lines) of every function in `text`, nested
    ones and methods included, in the order of the source."""
    found: list[tuple[int, str, int]] = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                assert child.end_lineno is not None
                name = prefix + child.name
                found.append((child.lineno, name, child.end_lineno - child.lineno + 1))
                visit(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:  # a function under an if, a try, a with ...
                visit(child, prefix)

    visit(ast.parse(text, filename), "")
    return sorted(found)


def long_modules() -> list[str]:
    out = []
    for path in modules():
        n = module_lines(path.read_text(encoding="utf-8"))
        if n > MAX_MODULE_LINES:
            out.append(f"{path.relative_to(ROOT)}: {n} lines (at most {MAX_MODULE_LINES})")
    return out


def long_functions() -> list[str]:
    out = []
    for path in modules():
        rel = path.relative_to(ROOT)
        for line, name, n in functions(path.read_text(encoding="utf-8"), str(path)):
            if n > MAX_FUNCTION_LINES:
                out.append(f"{rel}:{line}: {name}: {n} lines (at most {MAX_FUNCTION_LINES})")
    return out


def test_no_module_is_over_500_lines():
    offenders = long_modules()
    print("\n".join(offenders))
    assert not offenders, "modules over the limit:\n" + "\n".join(offenders)


def test_no_function_is_over_80_lines():
    offenders = long_functions()
    print("\n".join(offenders))
    assert not offenders, "functions over the limit:\n" + "\n".join(offenders)


def body(n: int, indent: str) -> list[str]:
    """n lines of statements at `indent`."""
    return [f"{indent}x{k} = {k}" for k in range(n)]


def test_every_kind_of_function_is_measured_from_its_def_to_its_last_line():
    # the lengths are those the lines below are written with
    lines = [
        "import functools",  # 1
        "",  # 2
        "@functools.cache",  # 3: a decorator is not counted
        "def top():",  # 4
        *body(80, "    "),  # 5..84: top is 81 lines
        "class C:",  # 85
        "    async def method(self):",  # 86
        "        def inner():",  # 87
        *body(3, "            "),  # 88..90: inner is 4 lines
        *body(75, "        "),  # 91..165: method is 80 lines
        "if True:",  # 166
        "    def guarded(): pass",  # 167: one line
    ]
    text = "\n".join(lines) + "\n"
    assert module_lines(text) == 167
    assert functions(text) == [
        (4, "top", 81),
        (86, "C.method", 80),
        (87, "C.method.inner", 4),
        (167, "guarded", 1),
    ]


def test_the_package_is_walked_whole():
    names = {p.relative_to(PACKAGE).as_posix() for p in modules()}
    # the top-level modules and those of the subpackages
    for expected in ("cli/path.py", "motion/paths.py", "errors.py", "__init__.py"):
        assert expected in names
    assert len(names) == sum(1 for _ in PACKAGE.rglob("*.py"))


if __name__ == "__main__":
    print("\n".join(long_modules() + long_functions()) or "every size within its limit")
