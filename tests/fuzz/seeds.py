#!/usr/bin/env python3
"""Writes the seed corpus of the config fuzz target into the folder given.

The seeds are the configs the project has: configs/*.toml, every *.toml
under tests/, and each TOML text the tests write inline (a C++ raw string
that holds a [[job]] table, or an ordinary string literal
that starts with one), one file each, named by a hash of the text.
"""
import hashlib
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
RAW = re.compile(r'R"([^(\s]{0,16})\((.*?)\)\1"', re.S)
# An ordinary string literal that starts a config, with its escapes.
PLAIN = re.compile(r'"(\[\[job\]\](?:[^"\\\n]|\\.)*)"')
ESCAPES = {"n": "\n", "t": "\t", '"': '"', "\\": "\\"}


def unescape(s):
    return re.sub(r"\\(.)", lambda m: ESCAPES.get(m.group(1), m.group(1)), s)


def texts():
    for p in sorted((ROOT / "configs").glob("*.toml")):
        yield p.read_bytes()
    for p in sorted((ROOT / "tests").rglob("*.toml")):
        yield p.read_bytes()
    for p in sorted((ROOT / "tests").rglob("*.cpp")):
        text = p.read_text(errors="replace")
        for m in RAW.finditer(text):
            if "[[job]]" in m.group(2):
                yield m.group(2).encode()
        for m in PLAIN.finditer(text):
            yield unescape(m.group(1)).encode()


def main():
    out = pathlib.Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    n = 0
    for t in texts():
        (out / hashlib.sha1(t).hexdigest()).write_bytes(t)
        n += 1
    print(f"seeds: {n} configs in {out}")


if __name__ == "__main__":
    main()
