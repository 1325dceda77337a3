"""How inputs are changed: byte- and token-level mutations (crossover with a donor included),
and programs that are not (only) UTF-8."""

from __future__ import annotations

import random
import re

from .expressions import Expressions
from .vocabulary import BIG309, BUILTIN_ARITY, EXTREMES, NUMBER_LIKE, TYPES

# fmt: off
WRAPS = (("(list ", ")"), ("'", ""), ("(progn ", " 1)"), ("(+ ", " 1)"), ("(the ", ")"),
         ("(quote ", ")"), ("(", ")"), ("(car ", ")"))
INTERESTING_TOKENS = (
    "(", ")", "'", '"', ";", "\\", "nil", "t", "pi", "()", "(the 'width)", "(the 'x 'nosuch)",
    "1e308", "-1e308", "5e-324", "1e-320", BIG309, "0", "-0", "1e39", "1e155", "1e200", '""',
    '"c"', "(command \"box\" '(0 0 0) '(1 1 1))", '(mesh "tri.stl")', '(mesh "garbage.stl" 1)',
    '(mesh "garbage.glb")', '(include "self.lsp")', "world_to_robot", "world_", "../x",
    "a\x00b", "a\x01b", '(= 1 "a")', "(mapcar 'sin '(1 2) '(3 4))", "(progn)", "(cond)",
    "'(1 2 3)", "(list 1 2 3)", "(1 2 3)", "(0 0 0)", "a-kind-of", "children", "parents",
    "(joint fixed)", "(mimic arm1)", "(axis (0 0 0))", "(limits (1 -1))",
) + NUMBER_LIKE[:10] + tuple(BUILTIN_ARITY)
INTERESTING_BYTES = (b"\x00", b"\xff", b"\xfe", b"\xc3\x28", b"\xe2\x82", b"\x80", b"\r", b"\t",
                     b"\x0b", b"\x0c", b"\x1c", b"\x85", b"\xc2\xa0", b"\xef\xbb\xbf", b"\\",
                     b'"', b"'", b"(", b")", b";", b"e", b"9" * 20)
# fmt: on

TOKEN_RE = re.compile(r"""\s+|;[^\n\r]*|"(?:\\.|[^"\\])*"?|[()']|[^\s()'";]+""", re.S)


def tokens(text: str) -> list[str]:
    """Lossless tokens of a latin-1 view of the bytes (whitespace and comments kept)."""
    return TOKEN_RE.findall(text)


def atom_indices(toks: list[str]) -> list[int]:
    return [i for i, t in enumerate(toks) if not t.isspace() and t not in "()'" and t[0] != ";"]


def form_spans(toks: list[str]) -> list[tuple[int, int]]:
    """[start, end) token spans of every balanced (...) form."""
    spans, stack = [], []
    for i, t in enumerate(toks):
        if t == "(":
            stack.append(i)
        elif t == ")" and stack:
            spans.append((stack.pop(), i + 1))
    return spans


def _latin(s: str) -> str:
    """Text as the latin-1 view of its UTF-8 bytes, the form mutations work on."""
    return s.encode("utf-8").decode("latin-1")


def mutate(rng: random.Random, data: bytes, donor: bytes) -> bytes:
    """1 to 8 byte- and token-level mutations; `donor` lends forms for crossover."""
    text = data.decode("latin-1")
    for _ in range(min(8, 1 + int(rng.expovariate(0.6)))):
        toks = tokens(text)
        atoms = atom_indices(toks)
        spans = form_spans(toks)
        op = rng.randrange(16)
        if op == 0 and atoms:  # replace an atom
            toks[rng.choice(atoms)] = _latin(rng.choice(INTERESTING_TOKENS))
        elif op == 1 and toks:  # delete a token
            del toks[rng.randrange(len(toks))]
        elif op == 2 and toks:  # duplicate a token
            i = rng.randrange(len(toks))
            toks.insert(i, toks[i])
        elif op == 3 and len(atoms) > 1:  # swap two atoms
            i, j = rng.sample(atoms, 2)
            toks[i], toks[j] = toks[j], toks[i]
        elif op == 4 and spans:  # delete a form
            s, e = rng.choice(spans)
            del toks[s:e]
        elif op == 5 and spans:  # duplicate a form
            s, e = rng.choice(spans)
            toks[e:e] = [" "] + toks[s:e]
        elif op == 6 and spans:  # copy a form of the donor (or itself) somewhere
            dt = tokens(donor.decode("latin-1"))
            ds = form_spans(dt) or spans
            s, e = rng.choice(ds)
            part = (dt if form_spans(dt) else toks)[s:e]
            i = rng.randrange(len(toks) + 1)
            toks[i:i] = [" "] + part + [" "]
        elif op == 7 and spans:  # wrap a form
            s, e = rng.choice(spans)
            head, tail = rng.choice(WRAPS)
            n = 1 if rng.random() < 0.9 else rng.choice((100, 1000))
            toks[s:e] = [head * n] + toks[s:e] + [tail * n]
        elif op == 8 and spans:  # replace a form by a generated expression
            s, e = rng.choice(spans)
            g = Expressions(rng, clean=False)
            toks[s:e] = [_latin(g.expr(rng.choice(TYPES), 3))]
        elif op == 9 and atoms:  # an extreme number
            nums = [i for i in atoms if re.match(r"[-+]?\.?\d", toks[i])] or atoms
            toks[rng.choice(nums)] = (
                rng.choice(EXTREMES)
                if rng.random() < 0.9
                else Expressions(rng, False).huge_digits()
            )
        elif op == 10:  # insert an interesting token
            toks.insert(
                rng.randrange(len(toks) + 1), " " + _latin(rng.choice(INTERESTING_TOKENS)) + " "
            )
        else:  # byte level
            b = bytearray("".join(toks).encode("latin-1"))
            k = rng.randrange(6)
            if k == 0 and b:
                i = rng.randrange(len(b))
                b[i] ^= 1 << rng.randrange(8)
            elif k == 1:
                b[rng.randrange(len(b) + 1) : 0] = bytes([rng.randrange(256)])
            elif k == 2 and b:
                i = rng.randrange(len(b))
                del b[i : i + rng.randrange(1, 16)]
            elif k == 3:
                i = rng.randrange(len(b) + 1)
                b[i:i] = rng.choice(INTERESTING_BYTES)
            elif k == 4 and b:
                del b[rng.randrange(len(b)) :]
            elif b:
                i = rng.randrange(len(b))
                b[i:i] = b[i : i + rng.randrange(1, 64)]
            text = b.decode("latin-1")
            continue
        text = "".join(toks)
    return text.encode("latin-1")


def encode_oddly(rng: random.Random, data: bytes) -> bytes:
    """A program that is not (only) UTF-8, or UTF-8 with odd line ends."""
    x = rng.randrange(7)
    if x == 0:
        i = rng.randrange(len(data) + 1)
        return data[:i] + rng.choice((b"\xff", b"\xc3\x28", b"\x80", b"\xed\xa0\x80")) + data[i:]
    if x == 1:
        return b"\xef\xbb\xbf" + data
    if x == 2:
        return data.decode("utf-8", "replace").encode("utf-16")
    if x == 3:
        return data.decode("utf-8", "replace").encode("latin-1", "replace")
    if x == 4:
        return data.replace(b"\n", b"\r")
    if x == 5:
        return b"; caf\xe9 latin-1 comment\n" + data
    return data + b'\n(fz_e (s0 "caf\xe9"))'
