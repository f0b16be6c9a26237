"""The ``drake-geomp`` command line: its one error boundary (``main``); the commands are parsed in ``command_parser``.

Exit codes: 0 success, 1 user error, usage errors included (one line saying
what to fix), 2 internal error (``--debug``, anywhere on the line, shows the
traceback), 3 time limit reached and 4 a result that breaks one of its
constraints (optimize), 130 interrupted. Options that write check ``--out``
before any work; number options are range-checked while parsing, and values
may be negative with or without ``=`` (``--shape -0.1,-1.9``).
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the modules load (start-up): one line and status 130, no traceback
    import contextlib
    import io
    import os
    import re
    import signal
    import traceback
    import warnings

    from ..blas_threads import single_threaded_blas
    from ..errors import UserError
    from ..files import input_files
    from ..files.output_paths import USER_ERRNO_FIXES, describe_os_error, shorten
    from .command_parser import build_parser
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


# The longest run of characters without a space a message echoes, and the longest message.
MAX_TOKEN_CHARS = 200
MAX_MESSAGE_CHARS = 1000


# Drake's C++ assertion text: where it failed is no use to a user; the condition is kept.
DRAKE_ASSERTION = re.compile(r"Failure at \S*bazel-out\S* in [^ ]*\(\): condition '(.*?)' failed\.?")


def one_line(message) -> str:
    """A message as the command line prints it: one line, long values shortened (shorten), bounded in length,
    Drake's assertion texts reduced to their condition."""
    message = DRAKE_ASSERTION.sub(lambda m: f"a check inside Drake failed ({m.group(1)})", " ".join(str(message).split()))
    words = [shorten(w, MAX_TOKEN_CHARS) for w in message.split()]
    text = " ".join(words)
    if len(text) > MAX_MESSAGE_CHARS:
        text = f"{text[:MAX_MESSAGE_CHARS - 300]} ...({len(text)} characters)... {text[-250:]}"
    return text



def _is_user_os_error(e: OSError) -> bool:
    """An OSError about a path or disk the user gave (not, say, a socket the library opened)."""
    return e.filename is not None or e.errno in USER_ERRNO_FIXES


# Ctrl-C seen during this run: whatever error follows it (an import that failed half-way) is an interruption.
_SIGINT_SEEN: list = []


def _on_sigint(signum, _frame):
    _SIGINT_SEEN.append(signum)
    raise KeyboardInterrupt


def _start_drake() -> None:
    """Import pydrake with Ctrl-C held back: interrupted inside its initialisation it fails and logs instead of
    stopping. A Ctrl-C pressed meanwhile is raised right after (KeyboardInterrupt).

    The Python handler is swapped for one that only notes the signal (a signal mask would not do: the
    threads numpy's BLAS started earlier leave SIGINT unblocked, and any of them may receive it).
    """
    held: list = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, _frame: held.append(signum))
    except ValueError:  # not the main thread: signals are not ours to hold
        previous = None
    try:
        import pydrake.common  # noqa: F401
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if held and previous is not None:
        if callable(previous):
            previous(held[0], None)
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt


def main(argv=None) -> int:
    """Run one command line; returns the exit status. The one place errors become messages and statuses."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    _SIGINT_SEEN.clear()
    previous = None
    with contextlib.suppress(ValueError):  # not the main thread: leave signals alone
        if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
            previous = signal.signal(signal.SIGINT, _on_sigint)
    try:
        return _run(argv, debug)
    finally:
        if previous is not None:
            with contextlib.suppress(ValueError, TypeError):
                signal.signal(signal.SIGINT, previous)


def _run(argv, debug) -> int:
    try:
        input_files.begin_run()
        with warnings.catch_warnings():
            if not debug:  # overflow in huge inputs: the error that follows says what to fix
                warnings.simplefilter("ignore", RuntimeWarning)
            args = build_parser().parse_args(argv)
            _start_drake()
            # Every command works on many small matrices: a threaded BLAS
            # only adds contention there (see single_threaded_blas).
            with single_threaded_blas():
                code = args.func(args)
    except SystemExit as e:  # --help, or a study that exits by itself
        if isinstance(e.code, str):
            print(f"error: {one_line(e)}", file=sys.stderr)
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except UserError as e:
        if debug:
            traceback.print_exc()
        print(f"error: {one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader stopped reading (e.g. "| head"): nothing is wrong
        with contextlib.suppress(OSError, ValueError, io.UnsupportedOperation):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as e:
        if debug:
            traceback.print_exc()
        if _is_user_os_error(e):  # a path or disk the user gave: full, read-only, not permitted, too long
            print(f"error: {one_line(describe_os_error(e))}", file=sys.stderr)
            return 1
        print(f"internal error: {type(e).__name__}: {one_line(e)} (run with --debug for the traceback)", file=sys.stderr)
        return 2
    except MemoryError:
        print("error: out of memory; give a smaller input (fewer shape variables, a lower order, a coarser grid)",
              file=sys.stderr)
        return 1
    except Exception as e:  # an internal error: say so, with the traceback on request
        if debug:
            traceback.print_exc()
        if _SIGINT_SEEN:  # e.g. an extension module's import that Ctrl-C broke off
            print("interrupted", file=sys.stderr)
            return 130
        print(f"internal error: {type(e).__name__}: {one_line(e)} (run with --debug for the traceback)", file=sys.stderr)
        return 2
    return code or 0


if __name__ == "__main__":
    sys.exit(main())
