#!/usr/bin/env python3
"""Render the measurement tables of docs/*.md from their data files.

A table in a page is written between two marker lines,

    <!-- table: NAME -->
    ...
    <!-- end table -->

and its content is docs/data/NAME.csv: the first row is the header, the others the rows,
each cell as it appears in the table (text allowed). The data file is the source; the
markdown is generated from it.

    python3 scripts/doc_tables.py          rewrite every marked table in docs/*.md
    python3 scripts/doc_tables.py --check  exit 1, naming the table, if a page differs from
                                           its data file (or a data file is missing or
                                           unused, or a page of ALL_TABLES_FROM_DATA holds a table
                                           outside the markers); 0 otherwise

Python 3 standard library only.
"""

import csv
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
DATA = DOCS / "data"
# Every table of these pages must come from a data file.
ALL_TABLES_FROM_DATA = ("validation.md", "onset.md", "particles.md")

BLOCK = re.compile(
    r"^<!-- table: (?P<name>[A-Za-z0-9_.-]+) -->\n(?P<body>.*?)^<!-- end table -->$",
    re.MULTILINE | re.DOTALL,
)


def read_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = [row for row in csv.reader(f)]
    if not rows:
        raise ValueError(f"{path}: empty data file")
    width = len(rows[0])
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != width:
            raise ValueError(f"{path}: row {i} has {len(row)} cells, the header {width}")
        for cell in row:
            if "|" in cell or "\n" in cell:
                raise ValueError(f"{path}: row {i}: a cell holds '|' or a line break")
    return rows


def render_row(cells):
    return "|" + "".join(f" {c} |" if c else " |" for c in cells)


def render(rows):
    header, body = rows[0], rows[1:]
    lines = [render_row(header), "|" + "---|" * len(header)]
    lines += [render_row(r) for r in body]
    # A blank line on each side keeps the table its own block in markdown.
    return "\n" + "\n".join(lines) + "\n\n"


def process(page, used):
    """Return (new text, list of (table name, problem)) for one page."""
    text = page.read_text(encoding="utf-8")
    problems = []

    def replace(match):
        name = match.group("name")
        used.add(name)
        source = DATA / f"{name}.csv"
        if not source.is_file():
            problems.append((name, f"no data file docs/data/{name}.csv"))
            return match.group(0)
        try:
            body = render(read_rows(source))
        except ValueError as err:
            problems.append((name, str(err)))
            return match.group(0)
        if body != match.group("body"):
            problems.append((name, f"differs from docs/data/{name}.csv"))
        return f"<!-- table: {name} -->\n{body}<!-- end table -->"

    new = BLOCK.sub(replace, text)
    if page.name in ALL_TABLES_FROM_DATA:
        outside = BLOCK.sub("", new)
        for line in outside.splitlines():
            if line.startswith("|"):
                problems.append(("(unmarked)", f"a table line outside the markers: {line[:60]}"))
                break
    return new, problems


def main(argv):
    check = "--check" in argv[1:]
    unknown = [a for a in argv[1:] if a != "--check"]
    if unknown:
        print(__doc__, file=sys.stderr)
        return 2
    used = set()
    failed = False
    for page in sorted(DOCS.glob("*.md")):
        new, problems = process(page, used)
        for name, problem in problems:
            # A differing table is a problem only for --check; the rewrite fixes it.
            if not check and problem.startswith("differs"):
                continue
            print(f"docs/{page.name}: table {name}: {problem}", file=sys.stderr)
            failed = True
        if not check and new != page.read_text(encoding="utf-8"):
            page.write_text(new, encoding="utf-8")
            print(f"rewrote docs/{page.name}")
    for source in sorted(DATA.glob("*.csv")):
        if source.stem not in used:
            print(f"docs/data/{source.name}: table {source.stem}: not used by any page",
                  file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
