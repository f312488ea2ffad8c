"""Generated reference pages: ``python -m ancf.docs [DIR]`` writes docs/case-reference.md (from
the case-file schema) and docs/cli-reference.md (from the argument parser)."""
import argparse
import os
import sys


def cli_reference():
    from .cli.main import build_parser
    parser = build_parser()
    lines = ["# Command-line reference", "",
             "Generated from the argument parser (`ancf.cli.main.build_parser`); `tests/test_docs.py` "
             "keeps this page equal to it.", ""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        p.formatter_class = lambda prog: argparse.HelpFormatter(prog, width=100)
        p.prog = f"ancf {name}"
        lines += [f"## `ancf {name}`", "", "```text", p.format_help().rstrip(), "```", ""]
    return "\n".join(lines)


def pages():
    from .case.schema import reference_markdown
    return {"case-reference.md": reference_markdown() + "\n", "cli-reference.md": cli_reference() + "\n"}


def main(argv=None):
    folder = (argv or sys.argv[1:] or ["docs"])[0]
    from .io.atomic import write_text
    for name, text in pages().items():
        write_text(os.path.join(folder, name), text)
        print(f"wrote {os.path.join(folder, name)}")


if __name__ == "__main__":
    main()
