#!/usr/bin/python3
"""Every option each zerog command's --help lists is named in that command's entry of
docs/commands.md. Usage: help_in_docs.py ZEROG COMMANDS_MD; exit 1 naming what is missing."""
import re
import subprocess
import sys

COMMANDS = ("check", "coefficients", "simulate", "onset", "sweep", "basestate", "flow", "stability", "threshold",
            "compare", "plot")


def main(zerog, path):
    doc = open(path, encoding="utf-8").read()
    entries = re.split(r"\n(?=- `(?:mpirun -n K )?zerog )", doc)
    missing = []
    for command in COMMANDS:
        help_text = subprocess.run([zerog, command, "--help"], capture_output=True, text=True, check=True).stdout
        options = sorted(set(re.findall(r"^\s+(--[a-z0-9-]+)", help_text, re.M)) - {"--help"})
        entry = "\n".join(e for e in entries if re.match(rf"- `(?:mpirun -n K )?zerog {command}\b", e))
        if not entry:
            missing.append(f"{command}: no entry in {path}")
        missing += [f"{command} {option}" for option in options if option not in entry]
    for m in missing:
        print(f"help_in_docs: not in docs/commands.md: {m}", file=sys.stderr)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
