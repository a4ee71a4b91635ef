#!/usr/bin/env python3
"""Checks every `#include "..."` of the repository against the module table.

The table is the one in docs/architecture.md between the markers
`<!-- layering-table:begin -->` and `<!-- layering-table:end -->`: one row per folder,
`| `folder` | `allowed`, `allowed`, ... |`. A file belongs to the row of the longest folder
that contains it; an include is allowed when its target lies in the including file's own
directory, in a row listed as allowed, or (for a library module) in the file's own row, so
one test folder cannot include another's files. `*` stands for every library module (every
row other than the apps, bench and test folders).

Prints one line `file:line: reason` per forbidden include and exits 1 if there is any.
Usage: check_layering.py [--root DIR] [--table FILE]
"""

import argparse
import os
import re
import sys

SOURCE_EXTENSIONS = (".h", ".hh", ".hpp", ".cc", ".cpp", ".cxx", ".inl")
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
ROW = re.compile(r"^\|\s*`([^`]+)`\s*\|(.*)\|\s*$")
BEGIN, END = "<!-- layering-table:begin -->", "<!-- layering-table:end -->"
NON_LIBRARY = ("apps", "bench", "test")


class TableError(Exception):
    pass


def read_table(path):
    """Returns {folder: set of allowed folders} from the marked table in `path`."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    try:
        begin, end = lines.index(BEGIN), lines.index(END)
    except ValueError:
        raise TableError(f"{path}: no {BEGIN} ... {END} block")
    table = {}
    for number, line in enumerate(lines[begin + 1:end], start=begin + 2):
        match = ROW.match(line)
        if not match:
            continue  # header, separator, blank lines
        folder = match.group(1).strip("/")
        allowed = set(re.findall(r"`([^`]+)`", match.group(2)))
        if folder in table:
            raise TableError(f"{path}:{number}: folder {folder} listed twice")
        table[folder] = {a.strip("/") for a in allowed}
    if not table:
        raise TableError(f"{path}: the layering table has no rows")
    libraries = {f for f in table if is_library(f)}
    for folder, allowed in table.items():
        if "*" in allowed:
            allowed.discard("*")
            allowed |= libraries
        unknown = allowed - set(table)
        if unknown:
            raise TableError(f"{path}: row {folder} allows unknown folders {sorted(unknown)}")
    return table


def is_library(folder):
    return folder.split("/")[0] not in NON_LIBRARY


def row_of(path, table):
    """The longest table folder containing repository path `path`, or None."""
    parts = path.split("/")[:-1]
    for n in range(len(parts), 0, -1):
        folder = "/".join(parts[:n])
        if folder in table:
            return folder
    return None


def source_files(root):
    for directory, subdirs, files in os.walk(root):
        # Build trees (they hold a CMakeCache.txt) and hidden folders are not sources.
        subdirs[:] = sorted(
            d for d in subdirs
            if not d.startswith(".")
            and not os.path.exists(os.path.join(directory, d, "CMakeCache.txt")))
        for name in sorted(files):
            if name.endswith(SOURCE_EXTENSIONS):
                yield os.path.relpath(os.path.join(directory, name), root).replace(os.sep, "/")


def check(root, table):
    """Returns the list of `file:line: reason` strings for every forbidden include."""
    errors = []
    for path in source_files(root):
        source_row = row_of(path, table)
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, start=1):
                match = INCLUDE.match(line)
                if not match:
                    continue
                target = match.group(1)
                where = f"{path}:{number}"
                if source_row is None:
                    errors.append(f"{where}: folder {os.path.dirname(path) or '.'} "
                                  f"is not in the module table")
                    continue
                if os.path.dirname(target) == os.path.dirname(path):
                    continue  # the file's own folder
                target_row = row_of(target, table)
                if target_row is None:
                    errors.append(f'{where}: "{target}" is not in a folder of the module '
                                  f"table (write includes from the repository root)")
                elif target_row not in table[source_row] and not (
                        target_row == source_row and is_library(source_row)):
                    errors.append(f'{where}: {source_row} may not include "{target}" '
                                  f"({target_row})")
    return errors


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.dirname(here))
    parser.add_argument("--table", help="default: ROOT/docs/architecture.md")
    args = parser.parse_args(argv)
    table_path = args.table or os.path.join(args.root, "docs", "architecture.md")
    try:
        table = read_table(table_path)
    except (OSError, TableError) as e:
        print(f"check_layering: {e}", file=sys.stderr)
        return 2
    errors = check(args.root, table)
    for e in errors:
        print(e)
    if errors:
        print(f"check_layering: {len(errors)} forbidden include(s); the table is in "
              f"{table_path}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
