#!/usr/bin/env python3
"""Print the longest functions in src/ (issue 8: no function over ~120 lines).

Usage: scripts/fn-lengths.py [--top N] [--limit L] [ROOT]

A function's length is the count of lines from its `fn` line to the line of its
closing brace, both included. The scan is textual: it skips comments, string and
char literals (raw strings too) so that braces inside them do not count, and it
finds the body as the first `{` after the signature at bracket depth zero.
With --limit, exits 1 when any function not in ALLOWED is longer than L lines.
"""
import glob
import os
import re
import sys

# Functions allowed over the limit (none: every split of issue 8 is merged).
ALLOWED: set = set()

FN_RE = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")


def strip_code(text):
    """Blank out comments and literals, keeping newlines, so braces count true."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            # char literal ('x', '\n', '\u{..}') or a lifetime ('a)
            m = re.match(r"'(\\.|\\u\{[0-9a-fA-F]+\}|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def module_path(root, path):
    rel = os.path.relpath(path, root)[: -len(".rs")]
    parts = rel.split(os.sep)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return "::".join(parts)


def functions(root, path):
    """Yield (qualified name, first line, length in lines) for every fn with a body."""
    with open(path, encoding="utf-8") as f:
        code = strip_code(f.read())
    module = module_path(root, path)
    for m in FN_RE.finditer(code):
        # The body is the first `{` at bracket depth 0 after the name; a `;` first
        # means a declaration without body (trait item, extern).
        depth, j = 0, m.end()
        while j < len(code):
            ch = code[j]
            if ch in "([<" and not (ch == "<" and code[j - 1] == "-"):
                depth += 1
            elif ch in ")]>" and not (ch == ">" and code[j - 1] in "-="):
                depth -= 1
            elif ch == ";" and depth <= 0:
                j = -1
                break
            elif ch == "{" and depth <= 0:
                break
            j += 1
        if j < 0 or j >= len(code):
            continue
        braces, k = 0, j
        while k < len(code):
            if code[k] == "{":
                braces += 1
            elif code[k] == "}":
                braces -= 1
                if braces == 0:
                    break
            k += 1
        first = code.count("\n", 0, m.start()) + 1
        last = code.count("\n", 0, k) + 1
        name = f"{module}::{m.group(1)}" if module else m.group(1)
        yield name, f"{os.path.relpath(path)}:{first}", last - first + 1


def main(argv):
    top, limit, roots = 20, None, []
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--top":
            top = int(args.pop(0))
        elif a == "--limit":
            limit = int(args.pop(0))
        else:
            roots.append(a)
    if not roots:  # the binary's src/ and every layer crate's crates/<name>/src/
        roots = ["src"] + sorted(glob.glob("crates/*/src"))
    found = []
    for root in roots:
        for dirpath, _, files in os.walk(root):
            for name in files:
                if name.endswith(".rs"):
                    found.extend(functions(root, os.path.join(dirpath, name)))
    found.sort(key=lambda f: -f[2])
    for name, place, lines in found[:top]:
        mark = "  (allowed for now)" if name in ALLOWED else ""
        print(f"{lines:5}  {name}  {place}{mark}")
    if limit is not None:
        over = [f for f in found if f[2] > limit and f[0] not in ALLOWED]
        if over:
            print(f"\n{len(over)} function(s) over {limit} lines:", file=sys.stderr)
            for name, place, lines in over:
                print(f"  {name} ({place}): {lines} lines", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
