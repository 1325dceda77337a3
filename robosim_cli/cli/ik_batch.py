"""`robosim ik --batch`: many targets solved in blocks on every core, their rows
written as they come (standard output) or into a file that appears complete, and
what is said of the rows that have no solution."""

from __future__ import annotations

import sys

import click

from .boundary import warn
from .options import is_stdout

MAX_FAILURES_LISTED = 5


def solve_batch_rows(
    kin, solver, frame, targets, batch, output, q_seed, degrees, strict, workers
) -> None:
    """Solve and write --batch's targets (see the module)."""
    from ..motion.targets import solve_blocks
    from ..progress import Progress

    n = len(targets.xyz)
    if n == 0:  # none solved, as the exit status says: and nothing to write
        from ..errors import InputError

        raise InputError(f"--batch {batch}: no targets in it (no rows after the header)")
    freedom = solver.freedom(q_seed)
    progress = Progress(n, "ik")
    if is_stdout(output) and sys.stdout.isatty():  # the rows go to the same screen
        progress.enabled = False
    only = solver.position_only
    npy = not is_stdout(output) and output.suffix.lower() == ".npy"
    shown = degrees and not npy  # the rows' units: each next seed is what its row shows
    blocks = solve_blocks(solver, kin, targets, q_seed, freedom, workers, shown)
    failed = _write_batch(kin, blocks, output, npy, n, degrees, only, progress)
    if npy:
        units = "success, position error (m), angle error (rad), joint values in rad and m"
    else:
        angle = "deg" if degrees else "rad"
        units = (
            f"position_error in m{'' if only else f', angle_error in {angle}'}, "
            f"joint values in {angle} and m"
        )
    where = "standard output" if is_stdout(output) else str(output)
    how = "positions only" if only else "poses"
    click.echo(
        f"wrote {where}: {n - len(failed)} of {n} targets solved ({how}, frame {frame}); {units}",
        err=True,
    )
    if failed:
        _batch_failures(kin, frame, solver, freedom, targets, batch, failed, strict, q_seed)


def _write_batch(kin, blocks, output, npy, n, degrees, only, progress) -> list[tuple[int, str]]:
    """Every block's rows as it comes (standard output), or into a file that appears
    complete at the end; the rows that have no solution, with why (IkResult.stop)."""
    import contextlib

    import numpy as np

    from ..output import atomic_file
    from .ik_report import batch_array, batch_columns, batch_rows

    failed: list[tuple[int, str]] = []
    array = np.empty((n, 3 + len(kin.settable))) if npy else None
    with contextlib.ExitStack() as stack:
        fh = None if is_stdout(output) else stack.enter_context(atomic_file(output))
        header = ",".join(batch_columns(kin, only)) + "\n"
        if not npy:
            _put(fh, header)
        for start, results in blocks:
            if array is not None:
                array[start : start + len(results)] = batch_array(kin, results)
            else:
                _put(fh, batch_rows(kin, results, degrees, only, start))
            failed += [(start + k, r.stop) for k, r in enumerate(results) if not r.success]
            progress(start + len(results))
        if array is not None:
            assert fh is not None  # a .npy is never standard output
            np.save(fh, array)
    return failed


def _put(fh, text: str) -> None:
    """Text to the file, or to standard output when there is none (as it comes)."""
    if fh is None:
        click.echo(text, nl=False)
    else:
        fh.write(text.encode())


def _batch_failures(kin, frame, solver, freedom, targets, batch, failed, strict, q_seed) -> None:
    """The batch's unsolved rows: an error with --strict or when none was solved, else
    a warning; those beyond the chain's reach and those no configuration can match
    (neither searched) are named apart."""
    from ..errors import InputError
    from ..motion.ik_search import Stop

    n = len(targets.xyz)
    rows = [i for i, _ in failed]
    message = f"{len(rows)} of {n} targets have no solution: {_listed(targets, batch, rows)}"
    unmatched = [i for i, stop in failed if stop == Stop.CANNOT_MATCH]
    far = [i for i, stop in failed if stop == Stop.BEYOND_REACH]
    cannot = _batch_cannot(frame, freedom, solver, targets, batch, unmatched)
    cannot += _batch_beyond(kin, frame, solver, targets, batch, far)
    if strict or len(rows) == n:
        unsearched = len(unmatched) + len(far)
        held = {0: "the best residuals", len(rows): "the seed's residuals"}.get(
            unsearched, "the best residuals, the seed's where not searched"
        )
        raise InputError(message + f" (their rows hold {held}){cannot}")
    warn(message + f" (success 0 in their rows; --strict makes this exit 1){cannot}")


def _listed(targets, batch, rows: list[int]) -> str:
    """The first MAX_FAILURES_LISTED rows' places, and how many more."""
    shown = ", ".join(targets.where(batch, i) for i in rows[:MAX_FAILURES_LISTED])
    more = len(rows) - MAX_FAILURES_LISTED
    return shown + (f" and {more} more" if more > 0 else "")


def _not_searched(rows: list[int]) -> str:
    return f"{'was' if len(rows) == 1 else 'were'} not searched"


def _batch_beyond(kin, frame, solver, targets, batch, rows: list[int]) -> str:
    """The batch's rows beyond the chain's reach (not searched), and how far."""
    if not rows:
        return ""
    assert solver.reach is not None
    lie = "lies" if len(rows) == 1 else "lie"
    return (
        f". Of these, {_listed(targets, batch, rows)} {lie} beyond {frame}'s reach and "
        f"{_not_searched(rows)}: farther from {kin.model.names[solver.reach.joint]} than "
        f"every offset of the chain after it at full length, {solver.reach.bound:.4g} m"
    )


def _batch_cannot(frame: str, freedom, solver, targets, batch, rows: list[int]) -> str:
    """The batch's rows no configuration can match (not searched), and why."""
    from ..motion import freedom_text as words

    if not rows:
        return ""
    ask = "asks" if len(rows) == 1 else "ask"
    return (
        f". Of these, {_listed(targets, batch, rows)} {ask} for what {frame} cannot match "
        f"and {_not_searched(rows)}: "
        f"{words.cannot(frame, freedom, solver, None)}{words.instead(freedom, solver, batch=True)}"
    )
