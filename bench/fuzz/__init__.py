"""Fuzzer of `robosim compile` and `robosim check`: generated and mutated programs.

    python bench/fuzz [--n 100000] [--seed 0] [--timeout 5] [--workers K] [--keep DIR]
                      [--robosim DIR] [--clock cpu|wall] [--shrink-time 900]
                      [--shrink-tests 3000] [--memory-mb 4096] [--no-geometry]

from the repository's root (the folder's __main__.py runs); from bench/, `python -m fuzz` is the
same. `python bench/fuzz --n 200 --seed 1 --workers 1` is a quick look.

Inputs. Input i of seed S is made from `random.Random(f"{S}:{i}")` alone, so a seed gives the
same inputs whatever the number of workers. About half come from a grammar-based generator over
the whole language (objects, slots, a-kind-of, children/parents, placement, joints, physics,
colours, `draw`/`collision` with every drawing command and `mesh`, every built-in function and
special form with arguments of every kind: small and extreme numbers, 309- and 16,000-digit
integers, strings, symbols, nil, nested and quoted data; includes; odd object names; deep
nesting, long `(the ...)` chains, doublings, many undefined names; non-UTF-8 bytes). The rest
are byte- and token-level mutations of robots/*.lsp, the prelude and generated programs. The
mesh and include files the programs name (a valid STL, a one-triangle STL, garbage named .stl
and .glb, ...) are written beside the program, and one folder up for "../" names.

Runs. Each input runs in-process through click's CliRunner in a pool of worker processes (one
per core): `compile FILE -o OUT`, the written URDF through Pinocchio, then `check FILE`. Each
command has the time limit (--timeout), counted in the worker's CPU time by default (--clock
cpu: other work on a shared machine does not make a run slow; 4x the limit of wall time stops it
too); a worker past it has its Python stack dumped (faulthandler on SIGUSR1, which names where
it hung), is killed and replaced. The Pinocchio load has 12 limits (its time is not robosim's)
and loads geometry only for URDFs of up to 300 links (it is quadratic beyond). Workers run
with ROBOSIM_DEBUG=1 (so robosim's own "internal error" net prints the traceback) and an
address-space limit (--memory-mb), so a runaway allocation is a MemoryError, not the machine's
memory.

Classes, per run:
  traceback    result.exception is set and is not SystemExit (CliRunner catches exceptions
               itself), "internal error" on stderr, exit status 3 (or any status but 0/1/2), or
               a worker killed by a signal; distinct by exception type + innermost robosim frame
  hang/slow    over the time limit; distinct by command + the robosim function it was in
  no location  exit 1, but the first error line (warnings before it are skipped) starts with
               neither `FILE:LINE:COL: error:` nor `FILE: error:`; distinct by message shape
  pinocchio    compile exited 0 but Pinocchio refused the URDF (`buildModelFromXML`, then the
               visual and collision geometry unless --no-geometry); distinct by message
  ok           everything else (a located error is ok)
Counted too, not failures: exit-0 URDFs that are wrong whether or not Pinocchio takes them
(not well-formed XML, inf/nan, a zero axis, a primitive of zero size, a mass or inertia that is
not positive, two links or joints of one name); errors placed in the prelude with nothing in the
program; check and compile disagreeing on one input; runs that print Python warnings; Pinocchio
loads over their own limit.

Reproducers. At the end the smallest input of each distinct failure is shrunk (top-level forms,
list nodes and tokens deleted, lists replaced by a part of themselves, long atoms halved, bytes
deleted) while it keeps its class and key, within --shrink-time seconds in all. `--keep DIR`
saves every failure: the shrunk and the original program, the files they name, and info.txt
(the command, what happened, the traceback). The summary table ends the run; exit status 1 when
any failure class is non-zero.

The robosim imported is the one under --robosim DIR (default: this repository). While others
edit the working tree, fuzz a snapshot: `git archive HEAD | tar -x -C /tmp/snap`, --robosim
/tmp/snap.

Modules (each imports only those above it):
  vocabulary    the language's words and the odd values put in them
  files         an input (Case: the program and its own files) and the files beside every one
  expressions   Expressions: random expressions and drawings, by the kind of value wanted
  mutations     byte- and token-level mutations, odd encodings
  generators    Gen: objects, slots and whole programs; the stress forms; input i of seed S
  runner        one input through robosim in a worker process, and what happened: the classes
  pool          the worker processes, their time limits, stack dumps and replacements
  report        the findings (tallies, the smallest input of each) and what is printed
  shrink        the reproducers made smaller
  __main__      the command line: the run, the shrinking, the report
"""
