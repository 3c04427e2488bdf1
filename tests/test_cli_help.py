"""Every option of every command has help: `python -m analysis COMMAND` for each COMMAND of
analysis/__main__.py, and `python -m driver run` / `lmp-command`.

The parsers are built without running anything: each command's main() is called with
ArgumentParser.parse_args replaced by one that hands back the parser it was called on.
"""

import argparse
import importlib

import pytest

from analysis.__main__ import COMMANDS


class Built(Exception):
    """Raised by the replaced parse_args: carries the parser main() built."""

    def __init__(self, parser):
        super().__init__(parser.prog)
        self.parser = parser


def built_parser(monkeypatch, module_name) -> argparse.ArgumentParser:
    def capture(self, args=None, namespace=None):
        raise Built(self)
    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", capture)
    module = importlib.import_module(module_name)
    with pytest.raises(Built) as built:
        module.main([])
    return built.value.parser


def driver_parsers():
    from driver.__main__ import _parser
    parser = _parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [parser, *sub.choices.values()]


def shown_defaults(default) -> set[str]:
    """The ways a default may be written in a help text."""
    if isinstance(default, bool):
        return {"yes", "true"} if default else {"no", "false"}
    if isinstance(default, (list, tuple)):
        return {" ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in default),
                str(list(default)), ", ".join(str(x) for x in default)}
    if isinstance(default, float):
        return {f"{default:g}", str(default), f"{default:.4g}"}
    return {str(default)}


def problems(parser: argparse.ArgumentParser) -> list[str]:
    """Options without help, and defaults their help does not show."""
    formatter = parser._get_formatter()
    out = []
    if not (parser.description or "").strip().endswith((".", ")", ":", "`")):
        out.append(f"{parser.prog}: description incomplete: {parser.description!r}")
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        name = "/".join(action.option_strings) or action.dest
        if not (action.help or "").strip():
            out.append(f"{parser.prog} {name}: no help")
            continue
        default = action.default
        if default in (None, False, argparse.SUPPRESS) or default == []:
            continue
        text = " ".join(formatter._expand_help(action).split())
        if not any(shown in text for shown in shown_defaults(default)):
            out.append(f"{parser.prog} {name}: default {default!r} not in its help {text!r}")
    return out


# the figure commands beside the subcommands (python -m analysis.present.figures.<module>)
PIPELINE_MODULES = tuple(f"analysis.present.figures.{name}" for name in (
    "stiff_limit_figures", "diagram_figures", "convergence_figures"))


@pytest.mark.parametrize("module", sorted(COMMANDS.values()) + list(PIPELINE_MODULES))
def test_every_analysis_option_has_help_with_its_default(monkeypatch, module):
    parser = built_parser(monkeypatch, module)
    assert problems(parser) == []


def test_every_driver_option_has_help_with_its_default():
    parsers = driver_parsers()
    assert [p.prog for p in parsers] == ["python -m driver", "python -m driver run",
                                         "python -m driver lmp-command"]
    assert sum((problems(p) for p in parsers), []) == []


def test_the_walk_finds_a_missing_help_and_an_unshown_default():
    parser = argparse.ArgumentParser(prog="p", description="A parser.")
    parser.add_argument("--bare", type=int, default=3)
    parser.add_argument("--hidden", type=float, default=0.5, help="a number")
    parser.add_argument("--shown", type=float, default=0.5, help="a number (default: %(default)s)")
    assert problems(parser) == ["p --bare: no help",
                                "p --hidden: default 0.5 not in its help 'a number'"]
