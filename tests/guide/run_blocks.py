"""Runs the ```sh and ```python blocks of a Markdown file in order in the
current folder (see tests/guide/run.sh). Each block's output is shown; the
first failing block stops the run with its line number."""
import subprocess
import sys


def blocks(path):
    lang, start, body = None, 0, []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if lang is None and line.startswith("```"):
                lang, start, body = line[3:].strip(), n, []
            elif lang is not None and line.startswith("```"):
                yield lang, start, "".join(body)
                lang = None
            elif lang is not None:
                body.append(line)
    if lang is not None:
        sys.exit(f"{path}:{start}: a ``` block is never closed")


def main(path):
    ran = 0
    for lang, line, code in blocks(path):
        if lang == "sh":
            cmd = ["bash", "-euo", "pipefail", "-c", code]
        elif lang == "python":
            cmd = [sys.executable, "-c", code]
        else:
            continue
        print(f"--- {path}:{line} ({lang})", flush=True)
        r = subprocess.run(cmd)
        if r.returncode != 0:
            sys.exit(f"{path}:{line}: the {lang} block failed (exit {r.returncode})")
        ran += 1
    if ran == 0:
        sys.exit(f"{path}: no block to run")
    print(f"guide: {ran} blocks ran", flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
