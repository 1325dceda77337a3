"""The AutoLISP built-in functions, with their AutoLISP meanings, over `Value`s.

Each takes already-evaluated arguments and raises `LispError` for bad ones; the
evaluator attaches the call's position. Special forms (quote, if, cond, and,
or, progn, the) live in evaluator.py because they control evaluation; the
drawing commands (`command`, `mesh`) in commands.py.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .printer import kind_of, to_lisp
from .values import NIL, LispError, Radians, Symbol, T, Value, check_value, is_number


def _num(fn: str, v: Value) -> int | float:
    if not is_number(v):
        raise LispError(f"'{fn}' expects numbers, got {to_lisp(v)} ({kind_of(v)})", v)
    return v


def _lst(fn: str, v: Value) -> tuple:
    if not isinstance(v, tuple):
        raise LispError(f"'{fn}' expects a list, got {to_lisp(v)} ({kind_of(v)})", v)
    return v


def _int(fn: str, v: Value) -> int:
    if not isinstance(v, int) or isinstance(v, bool):
        raise LispError(f"'{fn}' expects an integer, got {to_lisp(v)} ({kind_of(v)})", v)
    return v


def finite(fn: str, x: int | float) -> int | float:
    if isinstance(x, float) and not math.isfinite(x):
        raise LispError(f"'{fn}' gave a non-finite number ({x})")
    return x


def _all_int(args) -> bool:
    return all(isinstance(a, int) for a in args)


def _truthy(v: Value) -> bool:
    return v != NIL


def lisp_bool(b: bool) -> Value:
    return T if b else NIL


# -- arithmetic ----------------------------------------------------------------


def _add(*args):
    nums = [_num("+", a) for a in args]
    return finite("+", sum(nums) if _all_int(nums) else math.fsum(nums))


def _sub(*args):
    nums = [_num("-", a) for a in args]
    if not nums:
        return 0
    if len(nums) == 1:
        return -nums[0]
    out = nums[0]
    for n in nums[1:]:
        out -= n
    return finite("-", out)


_INT_LIMIT = 2**1023  # beyond a double's range: reject, so no program can build huge ints


def _mul(*args):
    out: int | float = 1
    for a in args:
        out *= _num("*", a)
        if isinstance(out, int) and abs(out) > _INT_LIMIT:
            raise LispError("'*' gave a number too large")
    return finite("*", out)


def _div(*args):
    nums = [_num("/", a) for a in args]
    if not nums:
        return 0
    out = nums[0]
    if len(nums) == 1:
        return out
    for n in nums[1:]:
        if n == 0:
            raise LispError("division by zero")
        if isinstance(out, int) and isinstance(n, int):
            # AutoLISP integer division truncates toward zero: (/ 7 2) is 3.
            q = abs(out) // abs(n)
            out = q if (out >= 0) == (n > 0) else -q
        else:
            out = out / n
    return finite("/", out)


def _rem(*args):
    nums = [_num("rem", a) for a in args]
    out = nums[0]
    for n in nums[1:]:
        if n == 0:
            raise LispError("division by zero in 'rem'")
        if isinstance(out, int) and isinstance(n, int):
            r = abs(out) % abs(n)  # exact; the sign of the dividend, as AutoLISP's rem
            out = r if out >= 0 else -r
        else:
            out = math.fmod(out, n)
    return out


def _minmax(fn: str, pick):
    def f(*args):
        nums = [_num(fn, a) for a in args]
        out = pick(nums)
        return out if _all_int(nums) else float(out)

    return f


def _float(x):
    return float(_num("float", x))


def _fix(x):
    return int(_num("fix", x))  # truncates toward zero, as AutoLISP's fix


def _sqrt(x):
    x = _num("sqrt", x)
    if x < 0:
        raise LispError(f"'sqrt' of a negative number ({x})")
    return math.sqrt(x)


def _expt(base, power):
    b, p = _num("expt", base), _num("expt", power)
    if isinstance(b, int) and isinstance(p, int) and p >= 0:
        if abs(b) > 1 and p * math.log2(abs(b)) > 1023:
            raise LispError("'expt' gave a number too large")
        return b**p
    if b == 0 and p < 0:
        raise LispError("division by zero in 'expt'")
    if b < 0 and not float(p).is_integer():
        raise LispError(f"'expt' of a negative base to a fractional power ({b} {p})")
    try:
        return finite("expt", float(b) ** float(p))
    except OverflowError as exc:
        raise LispError("'expt' gave a number too large") from exc


def _exp(x):
    try:
        return finite("exp", math.exp(_num("exp", x)))
    except OverflowError as exc:
        raise LispError("'exp' gave a number too large") from exc


def _log(x):
    x = _num("log", x)
    if x <= 0:
        raise LispError(f"'log' of a number that is not positive ({x})")
    return math.log(x)


def _atan(y, x=None):
    y = _num("atan", y)
    if x is None:
        return math.atan(y)
    return math.atan2(y, _num("atan", x))


def _unary(fn: str, f: Callable[[float], float]):
    return lambda x: finite(fn, f(_num(fn, x)))


# -- comparison and logic --------------------------------------------------------


def _comparable(fn: str, args):
    if all(is_number(a) for a in args) or all(isinstance(a, str) for a in args):
        return args
    for a in args:
        if not (is_number(a) or isinstance(a, str)):
            message = f"'{fn}' compares numbers or strings, got {to_lisp(a)} ({kind_of(a)})"
            raise LispError(message, a)
    first = args[0]
    other = next(a for a in args if isinstance(a, str) != isinstance(first, str))
    raise LispError(
        f"'{fn}' compares numbers with numbers or strings with strings, got "
        f"{to_lisp(first)} ({kind_of(first)}) and {to_lisp(other)} ({kind_of(other)})",
        other,
    )


def _chain(fn: str, op):
    def f(*args):
        args = _comparable(fn, args)
        return lisp_bool(all(op(a, b) for a, b in zip(args, args[1:])))

    return f


def _not_equal(*args):
    args = _comparable("/=", args)
    return lisp_bool(all(a != b for a, b in zip(args, args[1:])))


# -- lists -------------------------------------------------------------------------


def _car(x):
    x = _lst("car", x)
    return x[0] if x else NIL


def _cdr(x):
    return _lst("cdr", x)[1:]


def _nth(n, x):
    n = _int("nth", n)
    x = _lst("nth", x)
    return x[n] if 0 <= n < len(x) else NIL


def _last(x):
    x = _lst("last", x)
    return x[-1] if x else NIL


def _append(*args):
    out: tuple = ()
    for a in args:
        out += _lst("append", a)
    return out


def _strcat(*args):
    for a in args:
        if not isinstance(a, str):
            raise LispError(f"'strcat' expects strings, got {to_lisp(a)} ({kind_of(a)})", a)
    return "".join(args)


def _mapcar(fn, *lists):
    if not isinstance(fn, Symbol) or fn.name not in FUNCTIONS:
        raise LispError(f"'mapcar' needs a quoted built-in function such as '+, got {to_lisp(fn)}")
    if not lists:
        raise LispError("'mapcar' needs at least one list")
    cols = [_lst("mapcar", x) for x in lists]
    out = []
    for row in zip(*cols):
        value = apply(fn.name, list(row))
        check_value(value)
        out.append(value)
    return tuple(out)


def apply(name: str, args: list[Value]) -> Value:
    """Call the built-in `name`: its arity from the table, then the function; every
    failure (AutoLISP's own, and Python's arithmetic, value and type errors from a
    helper) becomes a LispError. The one path for every built-in call."""
    func, lo, hi = FUNCTIONS[name]
    if len(args) < lo or (hi is not None and len(args) > hi):
        want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo} to {hi}")
        raise LispError(f"'{name}' takes {want} argument(s), got {len(args)}")
    try:
        return func(*args)
    except LispError:
        raise
    except (ArithmeticError, ValueError, TypeError) as exc:
        # math's own domain and range errors, e.g. (sin 1e308) or a huge (fix x)
        raise LispError(f"'{name}': {exc}") from exc


# name -> (function, min args, max args or None)
FUNCTIONS: dict[str, tuple[Callable, int, int | None]] = {
    "list": (lambda *a: tuple(a), 0, None),
    "car": (_car, 1, 1),
    "cdr": (_cdr, 1, 1),
    "cadr": (lambda x: _car(_cdr(x)), 1, 1),
    "caddr": (lambda x: _car(_cdr(_cdr(x))), 1, 1),
    "nth": (_nth, 2, 2),
    "last": (_last, 1, 1),
    "length": (lambda x: len(_lst("length", x)), 1, 1),
    "append": (_append, 0, None),
    "reverse": (lambda x: tuple(reversed(_lst("reverse", x))), 1, 1),
    "mapcar": (_mapcar, 2, None),
    "+": (_add, 0, None),
    "-": (_sub, 0, None),
    "*": (_mul, 0, None),
    "/": (_div, 0, None),
    "float": (_float, 1, 1),
    "fix": (_fix, 1, 1),
    "abs": (lambda x: abs(_num("abs", x)), 1, 1),
    "min": (_minmax("min", min), 1, None),
    "max": (_minmax("max", max), 1, None),
    "rem": (_rem, 1, None),
    "sqrt": (_sqrt, 1, 1),
    "expt": (_expt, 2, 2),
    "exp": (_exp, 1, 1),
    "log": (_log, 1, 1),
    "sin": (_unary("sin", math.sin), 1, 1),
    "cos": (_unary("cos", math.cos), 1, 1),
    "atan": (_atan, 1, 2),
    "1+": (lambda x: _num("1+", x) + 1, 1, 1),
    "1-": (lambda x: _num("1-", x) - 1, 1, 1),
    "=": (_chain("=", lambda a, b: a == b), 1, None),
    "/=": (_not_equal, 1, None),
    "<": (_chain("<", lambda a, b: a < b), 1, None),
    ">": (_chain(">", lambda a, b: a > b), 1, None),
    "<=": (_chain("<=", lambda a, b: a <= b), 1, None),
    ">=": (_chain(">=", lambda a, b: a >= b), 1, None),
    "not": (lambda x: lisp_bool(not _truthy(x)), 1, 1),
    "strcat": (_strcat, 0, None),
    "rad": (lambda x: Radians(finite("rad", _num("rad", x))), 1, 1),
}

CONSTANTS: dict[str, Value] = {"pi": math.pi, "t": T, "nil": NIL}
