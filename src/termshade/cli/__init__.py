"""The command line: ``termshade [render|view|compare|explain|record] ...``.

:mod:`.options` builds the parser (standard library only, so ``--help`` and
``--version`` start fast); each command is a module here with
``run(args) -> int``, imported only when it runs; :mod:`.common` holds what
they share.

User errors print one line, ``termshade: error: FILE:LINE: what is wrong``,
and exit with status 2; a closed output pipe ends quietly.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
from collections.abc import Iterator, Mapping, Sequence

from termshade.errors import TermshadeError, UsageError

from . import asking
from .heap import keep_freed_memory
from .options import COMMANDS, build_parser, join_negative_values

EXIT_USAGE = 2

# The pipeline's matrix products are 3x3 and 4x4 per vertex: OpenBLAS's worker
# threads only spin (0.1 s of CPU per start on a 2-core machine, taken from the
# parse threads). The command runs it on one thread unless the user set it; this is
# before numpy is imported, and only for the command (library users keep theirs).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def run(argv: Sequence[str]) -> int:
    """Parse ``argv`` and run its command; returns the exit status."""
    argv = join_negative_values(list(argv))
    if not argv or (argv[0] not in COMMANDS and argv[0] not in ("-h", "--help", "--version")):
        # `termshade`, `termshade MODEL`, `termshade --glyphs ascii`: the viewer
        if argv:
            refuse_mistyped_command(argv[0])
        argv = ["view", *argv]
    args = build_parser(argv[0] if argv[0] in COMMANDS else None).parse_args(argv)
    check_environment(os.environ)
    keep_freed_memory()  # before the first frame's arrays
    # the viewer's terminal handles them itself while it runs (viewer.loop)
    with stopped_by_termination(args.command != "view"), asking.started(args):
        announce_first_compile(args.command)
        command = importlib.import_module(f"termshade.cli.{args.command}")
        status: int = command.run(args)
    return status


def check_environment(env: Mapping[str, str]) -> None:
    """Refuse a value of ``TERMSHADE_KERNELS`` or ``TERMSHADE_PARSE_THREADS`` that means
    nothing (the library takes it as unset; a command says so, as it does for
    ``TERMSHADE_GLYPHS`` and ``TERMSHADE_PIXELS``).

    Raises
    ------
    UsageError
    """
    kernels = env.get("TERMSHADE_KERNELS", "").strip().lower()
    if kernels not in ("", "auto", "numba", "plain"):
        raise UsageError(
            f"TERMSHADE_KERNELS={env['TERMSHADE_KERNELS']}: expected auto, numba or plain"
        )
    threads = env.get("TERMSHADE_PARSE_THREADS", "").strip()
    if threads and not (threads.isdigit() and int(threads) >= 1):
        raise UsageError(
            f"TERMSHADE_PARSE_THREADS={env['TERMSHADE_PARSE_THREADS']}: expected a whole "
            "number, 1 or more"
        )


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived (:func:`stopped_by_termination`); ``args[0]`` is the signal."""


@contextlib.contextmanager
def stopped_by_termination(on: bool = True) -> Iterator[None]:
    """While the command runs, SIGTERM and SIGHUP end it as Ctrl-C does: by an exception,
    so that its ``finally`` blocks run (the temporary file of an output being written is
    removed, the terminal restored) and it exits with status 128 + the signal's number.
    Signals whose handler is not the default (set by the caller) are left alone; the
    viewer's terminal installs its own while it runs. After the block the handlers are
    the default again: a signal then ends the process as it always did (one during the
    fast exit must not raise where nothing catches it). The handler gives the signal its
    default back before it raises: where the exception cannot leave (a weakref callback,
    a ``__del__``: Python prints it and goes on) the next such signal ends the process.
    ``on`` False: nothing changes."""
    import signal

    def stop(signum: int, frame: object) -> None:
        signal.signal(signum, signal.SIG_DFL)
        raise Terminated(signum)

    taken = [s for s in (signal.SIGTERM, signal.SIGHUP) if signal.getsignal(s) is signal.SIG_DFL]
    taken = taken if on else []
    for sig in taken:
        signal.signal(sig, stop)
    try:
        yield
    finally:
        for sig in taken:
            signal.signal(sig, signal.SIG_DFL)


def refuse_mistyped_command(word: str) -> None:
    """``termshade rendr ...``: a first word that is no file and no built-in model but
    close to a command is a mistyped command, not a model for the viewer.

    Raises
    ------
    UsageError
        Naming the command meant.
    """
    if word.startswith("-") or os.path.exists(word):
        return
    from termshade.io.builtin import BUILTIN_NAMES

    if word in BUILTIN_NAMES:
        return
    import difflib

    close = difflib.get_close_matches(word, COMMANDS, n=1, cutoff=0.7)
    if close:
        raise UsageError(
            f"{word}: no such command, file or built-in model (commands: "
            f"{', '.join(COMMANDS)}); did you mean {close[0]}?"
        )


def announce_first_compile(command: str) -> None:
    """On a cold cache, start compiling the numba kernels in the background and, on a
    terminal, say so (the viewer shows the progress in its status line)."""
    from termshade import warmup  # not at the top: --help and --version start without it

    if warmup.start() and command != "view" and sys.stderr.isatty():
        print(
            "termshade: first run: compiling the fast kernels in the background (about "
            "a minute); until then frames use the numpy path",
            file=sys.stderr,
            flush=True,
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``termshade`` command; returns the exit status."""
    try:
        return run(sys.argv[1:] if argv is None else argv)
    except TermshadeError as exc:
        print(f"termshade: error: {exc.location_message()}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): stop quietly, and keep Python
        # from complaining when it flushes stdout at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except MemoryError:
        # numpy's _ArrayMemoryError included: a size the machine (or a ulimit) cannot hold
        print(
            "termshade: error: not enough memory for this job (a smaller --size, --cols, "
            "--rows or --frames needs less)",
            file=sys.stderr,
        )
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except Terminated as stop:
        return 128 + int(stop.args[0])


def console_main() -> None:
    """The installed ``termshade`` command: :func:`main`, then a fast exit.

    Everything is written and closed by then (files go through a rename,
    the terminal is restored in ``finally`` blocks), so the interpreter's
    teardown, which spends ~0.15 s finalising numba and LLVM, is skipped.
    """
    status = main()
    classes = sys.modules.get("termshade.classcache")  # atexit does not run after _exit
    if classes is not None:
        classes.save()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(BrokenPipeError, OSError, ValueError):
            stream.flush()
    os._exit(status)


__all__ = ["EXIT_USAGE", "build_parser", "console_main", "main", "run"]
