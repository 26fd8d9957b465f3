#!/usr/bin/env python3
"""funclen.py: list C functions longer than a limit (lines from the opening
brace's line to the closing brace).  Top-level functions only: a '{' at brace
depth 0 whose statement text contains '(' and no '=' before it.

  funclen.py [--max N] FILE...   prints 'file:line name length' for each
                                 function over N lines (default 100) and
                                 exits 1 if there is any."""
import re
import sys


def strip(text):
    # Blank out comments, strings and character literals, keeping newlines.
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        elif text.startswith('//', i):
            j = text.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i))
            i = j
        elif c in '"\'':
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == '\\' else 1
            out.append(c + re.sub(r'[^\n]', ' ', text[i + 1:j]) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return ''.join(out)


def functions(path):
    text = strip(open(path, encoding='utf-8').read())
    text = re.sub(r'(?m)^[ \t]*#.*$', '', text)  # preprocessor lines
    depth, stmt_start, line = 0, 0, 1
    start_line, name = 0, None
    for i, c in enumerate(text):
        if c == '\n':
            line += 1
        elif c == '{':
            if depth == 0:
                head = text[stmt_start:i]
                m = re.search(r'([A-Za-z_]\w*)\s*\([^;{}]*\)\s*$', head)
                if m and '=' not in head.split('(')[0]:
                    name, start_line = m.group(1), line
                else:
                    name = None
            depth += 1
        elif c == '}':
            depth -= 1
            if depth == 0:
                if name:
                    yield name, start_line, line - start_line + 1
                name = None
                stmt_start = i + 1
        elif c == ';' and depth == 0:
            stmt_start = i + 1


def main(argv):
    limit = 100
    if len(argv) > 1 and argv[0] == '--max':
        limit, argv = int(argv[1]), argv[2:]
    bad = 0
    for path in argv:
        for name, start, length in functions(path):
            if length > limit:
                print(f'{path}:{start} {name} {length}')
                bad += 1
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
