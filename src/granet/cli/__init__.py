"""The ``granet`` command: thin argument parsing over the library.

Each subcommand lives in its own module with two functions, ``add_parser(subparsers)`` and
``run(args) -> int``; this module registers them, runs them (:func:`main`: user errors as one
line, no traceback), reads their YAML files (:func:`read_yaml`), checks their input files
(:func:`check_input_file`) and guards their outputs (:func:`refuse_overwriting_input`,
:func:`refuse_same_output`). Imports are lazy so that ``granet --help`` does not pay for
numba.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

#: subcommand name -> module under granet.cli
SUBCOMMANDS = {
    "simulate": "granet.cli.simulate",
    "analyze": "granet.cli.analyze",
    "gather": "granet.cli.study",
    "figures": "granet.cli.study",
    "refit": "granet.cli.refit",
    "import": "granet.cli.import_",
    "export": "granet.cli.export",
    "info": "granet.cli.info",
    "plot": "granet.cli.plot",
    "verify": "granet.cli.verify",
}


def read_yaml(path: str | Path, option: str = "--config") -> Any:
    """The content of the YAML file ``path`` given as ``option`` (safe loader; an empty file is
    ``{}``). Raises FileNotFoundError or ValueError naming the option, the file and the error."""
    import yaml

    path = check_input_file(path, option)
    try:
        with open(path) as handle:
            content = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        raise ValueError(f"{option} {path}: not valid YAML: {_one_line(exc)}") from None
    return {} if content is None else content


def check_input_file(path: str | Path, option: str) -> Path:
    """``path`` as a Path if it names a file that can be read; else FileNotFoundError ("file not
    found") or ValueError ("is a directory", "is a <kind>, not a regular file") naming
    ``option``. Devices and FIFOs are refused: reading one may block or never end."""
    from granet.io import special_file_kind

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{option} {path}: is a directory, expected a file")
    if not path.exists():
        raise FileNotFoundError(f"{option} {path}: file not found")
    kind = special_file_kind(path)
    if kind is not None:
        raise ValueError(f"{option} {path}: is a {kind}, not a regular file")
    return path


def _same_file(first: str | Path, second: str | Path) -> bool:
    """Whether two paths name one file: by resolved path, or as the same inode (a hard link).
    A path that cannot be looked up (a name too long) names no existing file: False, and the
    output check says what is wrong with it."""
    try:
        if Path(first).resolve() == Path(second).resolve():
            return True
        return Path(first).exists() and Path(second).exists() and os.path.samefile(first, second)
    except OSError:
        return False


def refuse_overwriting_input(input_path: str, output_path: str, option: str = "-o") -> None:
    """Raise ValueError when ``output_path`` names the same file as ``input_path`` (by resolved
    path, or as the same inode through a link): writing the output would destroy the input."""
    if _same_file(input_path, output_path):
        raise ValueError(
            f"{option} {output_path} is the input file {input_path}: it would be replaced"
        )


def refuse_same_output(outputs: list[tuple[str | None, str]]) -> None:
    """Raise ValueError when two of ``outputs`` ((path or None, option) pairs) name one file (by
    resolved path, or as the same inode through a link): the second write would replace the
    first."""
    given = [(path, option) for path, option in outputs if path is not None]
    for k, (first, first_option) in enumerate(given):
        for second, second_option in given[k + 1 :]:
            if _same_file(first, second):
                raise ValueError(
                    f"{first_option} {first} and {second_option} {second} name the same file: "
                    "one output would replace the other"
                )


#: progress bars of granet analyze and granet gather: percent, count, elapsed and remaining time
PROGRESS_BAR_FORMAT = (
    "{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} {unit} [{elapsed}<{remaining}{postfix}]"
)


def stderr_is_terminal() -> bool:
    """Whether stderr is a terminal: progress bars are drawn there only, never into a log."""
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):  # replaced by an object without isatty, or closed
        return False


@contextlib.contextmanager
def calls_reported(
    module_name: str,
    function_name: str,
    before: Callable[..., None] | None = None,
    after: Callable[..., None] | None = None,
) -> Iterator[None]:
    """Within the block, every call of the module-level function ``module_name.function_name``
    runs ``before(*args, **kwargs)`` first and ``after(result, *args, **kwargs)`` once it
    returns; the function is restored on leaving.

    For progress bars over library functions that take no progress callback: the library calls
    the function through its module, so the wrapped one is what runs. A function that is not
    there leaves the bar where it is, and the work unchanged.
    """
    module = importlib.import_module(module_name)
    original = getattr(module, function_name, None)
    if original is None:
        yield
        return

    def reported(*args, **kwargs):
        if before is not None:
            before(*args, **kwargs)
        result = original(*args, **kwargs)
        if after is not None:
            after(result, *args, **kwargs)
        return result

    setattr(module, function_name, reported)
    try:
        yield
    finally:
        setattr(module, function_name, original)


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


def build_parser() -> argparse.ArgumentParser:
    from granet import __version__

    parser = argparse.ArgumentParser(
        prog="granet", description="Contact networks of 2D granular packings."
    )
    parser.add_argument("--version", action="version", version=f"granet {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True)
    seen = set()
    for module_name in SUBCOMMANDS.values():
        if module_name in seen:
            continue
        seen.add(module_name)
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            continue
        module.add_parser(subparsers)
    return parser


#: exit status of an interrupted command (128 + SIGINT, as a shell reports it)
EXIT_INTERRUPTED = 130


def main(argv: list[str] | None = None) -> int:
    """Run ``granet`` with ``argv``; returns the exit status.

    0: done; 1: a check that found a difference (granet verify); 2: bad input (a bad argument,
    config or file; an output path that cannot be written), one line on stderr, no traceback;
    3: a simulation that failed (granet simulate); 130: interrupted (Ctrl-C), one line. Files
    are written atomically, so an error or an interruption leaves every existing file as it was.
    """
    command = "granet"
    try:
        args = build_parser().parse_args(argv)
        command = f"granet {args.command}"
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ValueError, OSError) as exc:  # granet.io.GranetFileError is a ValueError
        # one line whatever the message holds (a library's error may span several)
        print(f"{command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"{command}: error: out of memory", file=sys.stderr)
        return 2
    except Exception as exc:
        # Ctrl-C while numba loads a compiled kernel surfaces as a SystemError caused by the
        # KeyboardInterrupt
        if _caused_by_interrupt(exc):
            print(f"{command}: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        raise


def _caused_by_interrupt(exc: BaseException) -> bool:
    seen = set()
    link: BaseException | None = exc
    while link is not None and id(link) not in seen:
        if isinstance(link, KeyboardInterrupt):
            return True
        seen.add(id(link))
        link = link.__cause__ or link.__context__
    return False


if __name__ == "__main__":
    sys.exit(main())
