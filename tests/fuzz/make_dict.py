#!/usr/bin/env python3
"""Writes the libFuzzer dictionary of the config fuzz target to stdout.

The words are taken from the config reader itself, so that a key or a value
name added there is in the dictionary without anyone listing it again: every
string literal in src/config/*.cpp that reads as a key or a name (letters,
digits and '_', as the key tables, the types and the value names are
written), and TOML's own syntax around them.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
WORD = re.compile(r'"([A-Za-z_][A-Za-z0-9_]{0,31})"')

# TOML's syntax and the values that sit at its edges.
SYNTAX = [
    "[[job]]", "[job.sweep]", "[job.camera]", "[[job.shapes]]", "[job.materials]",
    " = ", "\n", "{ ", " }", "[", "]", ", ", ".", '"', '"""', "'", "'''", "#",
    "true", "false", "inf", "-inf", "nan", "0x", "0o", "0b", "1e308", "-0.0",
    "9223372036854775807", "-9223372036854775808", "18446744073709551616",
    "1979-05-27T07:32:00Z", "\\u0000",
    # The files beside the input (config_fuzz.cpp): itself and the fixtures.
    '"config.toml"', '"scene.toml"', '"mesh.obj"',
]


def escape(word):
    out = []
    for ch in word:
        if ch in '"\\':
            out.append("\\" + ch)
        elif 32 <= ord(ch) < 127:
            out.append(ch)
        else:
            out.append("\\x%02X" % ord(ch))
    return '"' + "".join(out) + '"'


def main():
    words = set()
    for src in sorted((ROOT / "src" / "config").glob("*.cpp")):
        words.update(WORD.findall(src.read_text()))
    for w in SYNTAX:
        sys.stdout.write(escape(w) + "\n")
    for w in sorted(words):
        sys.stdout.write(escape(w) + "\n")
        sys.stdout.write(escape(w + " = ") + "\n")


if __name__ == "__main__":
    main()
