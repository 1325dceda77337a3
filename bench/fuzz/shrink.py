"""The reproducers made smaller: top-level forms, list nodes and tokens deleted, lists replaced
by a part of themselves, long atoms halved, bytes deleted, while the input keeps its class and
key; greedily, a batch of candidates (one per worker) at a time."""

from __future__ import annotations

import itertools
import time

from .files import Case
from .mutations import tokens
from .pool import Pool
from .report import Finding


def _nodes(toks: list[str]):
    """Spans of every datum: [start, end) token ranges (a quote prefix included), each with the
    spans of its elements; parents before children."""
    nodes, stack, quote = [], [[]], None
    open_at: list[int] = []
    for i, t in enumerate(toks):
        if t.isspace() or t.startswith(";"):
            continue
        if t == "'":
            quote = i if quote is None else quote
            continue
        if t == "(":
            open_at.append(i if quote is None else quote)
            stack.append([])
        elif t == ")" and len(stack) > 1:
            kids = stack.pop()
            node = (open_at.pop(), i + 1, kids)
            nodes.append(node)
            stack[-1].append(node)
        else:
            node = (i if quote is None else quote, i + 1, [])
            stack[-1].append(node)
            if t != ")":
                nodes.append(node)
        quote = None
    nodes.sort(key=lambda n: (n[0], -n[1]))
    return nodes, stack[0]


def _compact(toks: list[str]) -> str:
    """The tokens with one space between them and one top-level form a line."""
    out, depth = [], 0
    for t in toks:
        if t.isspace():
            continue
        if t.startswith(";"):
            out.append(t + "\n")
            continue
        if out and not out[-1].endswith(("(", "'", "\n")) and t != ")":
            out.append(" ")
        out.append(t)
        depth += (t == "(") - (t == ")")
        if depth <= 0 and t not in ("'",):
            depth = 0
            out.append("\n")
    return "".join(out)


def shrink_candidates(text: str):
    """Smaller variants of a program, the biggest cuts first, as thunks (a big program has
    thousands; only those tried are built)."""
    toks = tokens(text)
    if "".join(toks) != text:
        toks = list(text)
    nodes, top = _nodes(toks)
    join = "".join

    def cut(s: int, e: int, keep: tuple[int, int] | None = None):
        middle = toks[keep[0] : keep[1]] if keep else []
        return lambda: join(toks[:s] + middle + toks[e:])

    yield lambda: _compact(toks)
    size = len(top) // 2  # top-level forms, in halves, quarters, ..., ones
    while size >= 1:
        for k in range(0, len(top), size):
            part = top[k : k + size]
            yield cut(part[0][0], part[-1][1])
        size //= 2
    for _, _, kids in nodes:  # half of a list's elements deleted
        if len(kids) >= 4:
            h = len(kids) // 2
            yield cut(kids[0][0], kids[h - 1][1])
            yield cut(kids[h][0], kids[-1][1])
    for s, e, _ in nodes:  # a datum deleted
        yield cut(s, e)
    for s, e, kids in nodes:  # a list replaced by one of its elements, or by one deep inside
        chain, node = [], (s, e, kids)
        while node[2]:
            node = max(node[2], key=lambda n: n[1] - n[0])
            chain.append(node)
        if len(chain) >= 4:
            c = chain[len(chain) // 2]
            yield cut(s, e, (c[0], c[1]))
        for c in kids[:8]:
            yield cut(s, e, (c[0], c[1]))
    for i, t in enumerate(toks):  # long atoms halved
        if len(t) > 12 and not t.isspace():
            half = t[: len(t) // 2] + ('"' if t.startswith('"') else "")
            yield lambda i=i, half=half: join(toks[:i] + [half] + toks[i + 1 :])
    if len(text) < 3000:  # bytes, last
        size = max(1, len(text) // 8)
        while size >= 1:
            for k in range(0, len(text), size):
                yield lambda k=k, size=size: text[:k] + text[k + size :]
            size //= 4


def shrink(pool: Pool, f: Finding, deadline: float, max_tests: int) -> None:
    """Smaller inputs with the same class and key, greedily: the first smaller one that keeps
    the failure wins, and the search goes on from it."""
    stages = (
        ["compile", "pinocchio"]
        if f.cls in ("pinocchio", "suspect")
        else (["compile", "check"] if f.cls == "disagree" else [f.stage])
    )
    want = (f.cls, f.key)
    if f.cls == "pywarn":
        return

    def keeps(recs: list[dict]) -> bool:
        if f.cls == "disagree":
            c = next((r for r in recs if r["stage"] == "compile"), None)
            k = next((r for r in recs if r["stage"] == "check"), None)
            return (
                bool(c and k)
                and (c["exit"] == 0) != (k["exit"] == 0)
                and f.key.startswith((c if c["exit"] else k)["stage"])
            )
        if f.cls in ("suspect", "prelude"):
            return any(r.get(f.cls) == f.key for r in recs)
        return any((r["cls"], r["key"]) == want for r in recs)

    best = f.case
    text = best.program.decode("latin-1")
    n = len(pool.workers)
    tests, start = 0, 0
    # files the program may not need
    for name in list(best.files):
        trial = Case(best.program, {k: v for k, v in best.files.items() if k != name}, best.origin)
        tests += 1
        if keeps(pool.map([(trial, stages)])[0]):
            best = trial
    progress = False
    while tests < max_tests and time.monotonic() < deadline:
        batch, where = [], []
        for thunk in itertools.islice(shrink_candidates(text), start, None):
            c = thunk()
            if c != text and len(c) <= len(text):
                batch.append(c)
                where.append(start)
            start += 1
            if len(batch) == n:
                break
        if not batch:
            if not progress:
                break
            start, progress = 0, False  # once more from the biggest cuts, until nothing helps
            continue
        trials = [Case(c.encode("latin-1"), best.files, best.origin) for c in batch]
        results = pool.map([(t, stages) for t in trials])
        tests += len(batch)
        hit = next((k for k, r in enumerate(results) if keeps(r)), None)
        if hit is not None:
            best, text, progress = trials[hit], batch[hit], True
            start = where[hit]  # the cut made, the next one now stands there
    pretty = _compact(tokens(text))
    if pretty != text and time.monotonic() < deadline:
        trial = Case(pretty.encode("latin-1"), best.files, best.origin)
        tests += 1
        if keeps(pool.map([(trial, stages)])[0]):
            best = trial
    f.shrunk, f.shrink_tests = best, tests
