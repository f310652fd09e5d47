"""The ``pbmva`` command line: ``pbmva --help`` lists the subcommands.

What a command exists to show (its table, ``table.md``, the model list) goes to stdout.
Everything else goes through :mod:`logging` to stderr as ``pbmva: message``: the files
written and the progress at INFO, warnings and errors; ``--quiet`` keeps only warnings and
errors (and no progress bars), ``--verbose`` adds DEBUG. Every input problem, a bad option
included, ends in one line ``pbmva: error: ...`` and exit status 2; a solver failure in one
line with the time reached and exit status 1 (as does a sweep whose every point failed, and a
``check`` with a metric out of tolerance); a Ctrl-C in one line and exit status 130 (every
process pool stopped at once); no traceback unless ``--verbose``. A reader that closes stdout
early (``pbmva models | head -1``) ends the command quietly with exit status 141, as SIGPIPE
ends other tools. Output paths are checked before anything runs. The commands themselves are
in :mod:`pbmva_exudyn.cli_commands`, the options in :mod:`pbmva_exudyn.cli_parser`.
"""

from __future__ import annotations

import logging
import os
import sys

from .cli_commands import (EXIT_SOLVER, InputError, _failed, cmd_check, cmd_identify, cmd_optimize, cmd_reproduce,
                           cmd_runup, cmd_simulate, cmd_sweep, cmd_tmd)
from .cli_model_commands import cmd_campbell, cmd_draw, cmd_models, cmd_modes, cmd_stiffness
from .cli_parser import EXIT_INPUT, WORKER_CAP, build_parser

EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141
"""128 + SIGPIPE: the status of a tool that SIGPIPE ended."""

logger = logging.getLogger(__name__)

COMMANDS = {"stiffness": cmd_stiffness, "simulate": cmd_simulate, "draw": cmd_draw, "tmd": cmd_tmd,
            "optimize": cmd_optimize, "runup": cmd_runup, "sweep": cmd_sweep, "reproduce": cmd_reproduce,
            "models": cmd_models, "check": cmd_check, "modes": cmd_modes, "campbell": cmd_campbell,
            "identify": cmd_identify}
"""Command name -> its function."""

_HANDLER_NAME = "pbmva-cli"


def _configure_logging(level):
    """One handler on stderr for the package's loggers, ``pbmva: message``, at ``level``.

    The handler of an earlier call is replaced, not added to: a handler keeps the stream it
    was made with, and an in-process caller (a test) may have swapped ``sys.stderr`` since.
    """
    package = logging.getLogger(__package__)
    for old in [h for h in package.handlers if h.get_name() == _HANDLER_NAME]:
        package.removeHandler(old)
    handler = logging.StreamHandler(sys.stderr)
    handler.set_name(_HANDLER_NAME)
    handler.setFormatter(logging.Formatter("pbmva: %(message)s"))
    package.addHandler(handler)
    package.setLevel(level)
    # the command line owns stderr: an application's root handlers would print every line twice
    package.propagate = False


def _check_before_run(args):
    """The options that have no effect with the others given, the worker count and every output path
    (its suffix, folder and rights) of the command, before anything runs or is written."""
    from .files import FIGURE_SUFFIXES, check_output_file, check_output_folder

    unused = getattr(args, "unused", None)  # a command's parser sets it
    problem = unused and unused(args)
    if problem:
        raise InputError(problem)
    workers = getattr(args, "workers", None)
    if workers is not None and not 1 <= workers <= WORKER_CAP:
        raise InputError(f"workers = {workers}: --workers must be from 1 to {WORKER_CAP} (4 per CPU)")
    if hasattr(args, "executor"):
        from . import cluster

        try:
            cluster.check_executor(args.executor, args.scheduler)
            if args.scheduler is not None:
                cluster.check_scheduler(args.scheduler)
        except ValueError as err:
            raise InputError(str(err)) from None

    # a figure without a suffix is written as PNG, or as PNG and SVG
    for option, suffixes in {"json": (".json",), "npz": (".npz",), "plot": FIGURE_SUFFIXES,
                             "waterfall": FIGURE_SUFFIXES}.items():
        if getattr(args, option, None) is not None:
            check_output_file(getattr(args, option), suffixes, f"--{option}")
    if getattr(args, "out", None) is not None:
        check_output_folder(args.out, "--out")


def _with_executor(args):
    """Run the command, its ``--workers`` the executor of ``--executor`` (a dask cluster's, held open
    while the command runs) where the command has one."""
    if not hasattr(args, "executor"):
        return args.func(args)
    from . import cluster

    with cluster.executor(args.executor, args.workers, args.scheduler) as workers:
        args.workers = workers
        return args.func(args)


def _stdout_closed():
    """The reader of stdout went away (``pbmva models | head -1``): no more output, no message, the
    status of a tool ended by SIGPIPE. stdout goes to the null device, so that the flush at exit
    finds no broken pipe either."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # a stdout without a file descriptor: a caller's capture
        pass
    return EXIT_BROKEN_PIPE


def main(argv=None) -> int:
    """Entry point of the ``pbmva`` console script.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``pbmva`` (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0, 1 for a solver failure (or a ``check`` out of tolerance), 2 for an input
        problem, 130 when interrupted, 141 when stdout was closed early.

    Raises
    ------
    SystemExit
        From argparse: status 2 for a bad command line (one line on stderr), 0 after
        ``--help`` or ``--version``.
    """
    try:
        from .parallel import interrupt_stops_pools

        with interrupt_stops_pools():
            args = build_parser(COMMANDS).parse_args(argv)
            _configure_logging(args.log_level)
            return _run(args)
    except KeyboardInterrupt:
        # before the command ran: while the parser or the command line's modules were imported, or
        # while the handler itself was being set
        print("pbmva: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _run(args) -> int:
    """The command of parsed ``args``, its failures as one line and an exit status."""
    from .analysis.sweeps import failure_text
    from .drivetrain.build.builder import SolverError

    try:
        _check_before_run(args)
        status = _with_executor(args)
        # here, not at exit: a reader that went away shows as a BrokenPipeError now
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        return _stdout_closed()
    except SolverError as err:
        return _failed(f"solver failure: {failure_text(err)}", EXIT_SOLVER)
    except (ValueError, OSError) as err:
        # ModelFileError, ScenarioError, InputError, option and path checks are ValueErrors; FolderInUse an OSError
        return _failed(f"error: {err}", EXIT_INPUT)
    except ArithmeticError as err:
        # a finite value so large or small that the model's numbers overflow (a tuning speed of 1e300 rpm)
        return _failed(f"error: a number out of range ({type(err).__name__}: {err.args[-1] if err.args else err}); "
                       "is a value given far too large or too small?", EXIT_INPUT)
    except KeyboardInterrupt:
        kept = "; finished evaluations are kept (rerun with --resume)" if args.command == "optimize" else ""
        return _failed(f"interrupted{kept}", EXIT_INTERRUPTED)


if __name__ == "__main__":
    sys.exit(main())
