#!/usr/bin/env python3
"""Prints docs/design.md's module map: every file of crates/lucent/src, the first sentence of its
`//!` header and the other top-level modules it imports (`crate::` paths outside tests).

    python3 tools/module_map.py > /tmp/map.md   (then paste the table into docs/design.md)
"""

import pathlib
import re

SRC = pathlib.Path(__file__).resolve().parents[1] / "crates" / "lucent" / "src"
LIMIT = 170


def module_name(path):
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "mod":
        return "/".join(parts[:-1]) + "/"
    return "/".join(parts)


def first_sentence(text):
    lines = []
    for line in text.splitlines():
        if line.startswith("//!"):
            body = line[3:].strip()
            if not body and lines:
                break
            if body:
                lines.append(body)
        elif lines or line.strip():
            break
    doc = " ".join(lines)
    match = re.search(r"^(.*?(?<!e\.g)(?<!i\.e)\.)(\s|$)", doc)
    sentence = match.group(1) if match else doc
    sentence = re.sub(r"\[`([^`]*)`\](\([^)]*\))?", r"`\1`", sentence)
    if len(sentence) > LIMIT:
        sentence = sentence[:LIMIT].rsplit(" ", 1)[0] + " …"
    return sentence.replace("|", "\\|")


def imports(path, text):
    code = text.split("#[cfg(test)]\nmod tests")[0]
    own = path.relative_to(SRC).parts[0].removesuffix(".rs")
    found = set()
    for match in re.finditer(r"crate::([a-z_]+)", code):
        name = match.group(1)
        if name != own:
            found.add(name)
    return ", ".join(sorted(found)) or "—"


def main():
    print("| module | what it owns | imports (other folders) |")
    print("| --- | --- | --- |")
    for path in sorted(SRC.rglob("*.rs"), key=lambda p: module_name(p)):
        text = path.read_text()
        print(f"| `{module_name(path)}` | {first_sentence(text)} | {imports(path, text)} |")


if __name__ == "__main__":
    main()
