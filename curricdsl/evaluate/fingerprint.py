"""The fingerprint of a training run: a hash of everything its result depends on, and of nothing else.

Training is deterministic (the same inputs give the same run, bit for bit, on the same machine), so a finished
run whose fingerprint matches is the run a new job would make, and can stand in for it. That is what lets a
revised curriculum retrain only the rows its revision touched (`curricc evaluate --reuse DIR`).

A run depends on
- the generated kernels it calls: the observation, the reward (or the concurrent sum), the assessment's pass
  test, and, for the recorded first run, the per-rule kernel of the attribution. They are compared as Python
  syntax trees, closed over the module-level helpers and constants they use, without comments and docstrings
  and with the kernel's own name replaced by its role: moving a rule to another line, renaming an
  instruction or adding an unrelated one does not change them, changing any number or operator does;
- the world settings, the assessment's starts, steps, episodes and pass rate, and the network's inputs;
- the effective training settings (seed included) and the held-out episodes;
- the fingerprints of the runs it starts from: a chain's stage before it, the runs that hand over to it;
- the code that trains and simulates: every source file of `sim`, `curricdsl.learn` and `curricdsl.compiler`,
  as its syntax tree without docstrings (comments are not in it): editing a comment or a docstring keeps every
  earlier run reusable, any other edit there makes them unusable, which is conservative on purpose.
  `curricc verify DIR --restamp` gives the runs of an evaluation the fingerprint of the code now, once a
  sample of them retrained comes out bit for bit the same (evaluate/restamp.py).
"""

from __future__ import annotations

import ast
import hashlib
import json
from functools import lru_cache
from pathlib import Path

FORMAT = 2  # 2: the code part hashes syntax trees, not bytes
CODE_PACKAGES = ("sim", "curricdsl/learn", "curricdsl/compiler")


@lru_cache(maxsize=1)
def code_hash() -> str:
    """sha256 over the syntax trees (docstrings dropped) of the packages whose code decides a run's numbers."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for package in CODE_PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + code_tree(path.read_text("utf-8")) + b"\0")
    return digest.hexdigest()


def code_tree(source: str) -> bytes:
    """The source's syntax tree without docstrings or positions: what an edit to a comment leaves alone."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and body and \
                isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) and \
                isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, include_attributes=False).encode()


@lru_cache(maxsize=8)
def _module_items(module_path: str) -> dict[str, ast.AST]:
    """Module-level functions and assignments of a generated module, by the name they bind."""
    tree = ast.parse(Path(module_path).read_text(encoding="utf-8"))
    items: dict[str, ast.AST] = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            items[node.name] = node
        elif isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            items[node.targets[0].id] = node
    return items


def _without_docstring(node: ast.AST) -> ast.AST:
    if isinstance(node, ast.FunctionDef) and node.body and isinstance(node.body[0], ast.Expr) and \
            isinstance(node.body[0].value, ast.Constant) and isinstance(node.body[0].value.value, str):
        node = ast.FunctionDef(**{**node.__dict__, "body": node.body[1:] or [ast.Pass()]})
    return node


def kernel_text(module_path: str, name: str, role: str) -> str:
    """The kernel `name` and every module-level name it reaches, as comment-free source, `name` renamed `role`."""
    items = _module_items(module_path)
    if name not in items:
        raise KeyError(f"the generated module has no `{name}`")
    seen, todo = set(), [name]
    while todo:
        current = todo.pop()
        if current in seen or current not in items:
            continue
        seen.add(current)
        todo.extend(n.id for n in ast.walk(items[current]) if isinstance(n, ast.Name))
    parts = []
    for key in sorted(seen):
        node = _without_docstring(items[key])
        text = ast.unparse(node)
        if key == name:
            text = text.replace(f"def {name}(", f"def {role}(", 1)
        parts.append(text)
    return "\n\n".join(parts)


def _kernels(compiled, row, record: bool) -> dict[str, str]:
    from curricdsl.compiler import emit

    module = str(compiled.module_path)
    kernels = {"observe": kernel_text(module, "observe", "observe"),
               "passes": kernel_text(module, emit.ident(row.assessment, "passes_"), "passes")}
    if row.kind == "concurrent":
        kernels["reward"] = kernel_text(module, "reward_concurrent", "reward")
    else:
        kernels["reward"] = kernel_text(module, emit.ident(row.instruction, "reward_"), "reward")
        if record:
            kernels["rules"] = kernel_text(module, emit.ident(row.instruction, "rules_"), "rules")
    return kernels


def run_fingerprint(compiled, row, settings, held_out: int | None, record: bool,
                    upstream: tuple[str, ...] = ()) -> str:
    """The hex fingerprint of the run that `row` trains with `settings` (TrainSettings), `held_out` episodes;
    upstream: the fingerprints of the runs it starts from (a chain's stage before, the skills that hand over),
    so that a changed earlier stage makes every later one new."""
    from curricdsl.compiler.settings import spec_data

    content = {
        "format": FORMAT,
        "code": code_hash(),
        "kind": "concurrent" if row.kind == "concurrent" else "trained",
        "kernels": _kernels(compiled, row, record),
        "world": compiled.world.model_dump(),
        "n_obs": compiled.n_obs,
        "assessment": spec_data(compiled.assessment(row.assessment)),
        "settings": settings.model_dump(mode="json"),
        "held_out": held_out,
        "record": bool(record),
    }
    if upstream:  # absent for a run that starts from nothing: its fingerprint is what it was before chains
        content["upstream"] = list(upstream)
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=repr).encode()).hexdigest()
