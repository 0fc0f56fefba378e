"""Copy the measured results into README.md and docs/*.md: each `<!-- include: PATH -->` ...
`<!-- /include -->` block is replaced by the current contents of PATH (a Markdown file the pipeline,
the benchmarks or a tool wrote; PATH is relative to the repository root). The included file's
title (its first `# ` line) is dropped, its other headings move two levels down, its relative
links (images such as `figures/x.png`) are rewritten to resolve from the including document, and
trailing spaces are removed.
Run from the repository root after `dvc repro`:

    python tools/readme_results.py          # rewrite README.md and docs/*.md
    python tools/readme_results.py --check  # exit 1 if any of them is out of date
"""

from __future__ import annotations

import argparse
import posixpath
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- include: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- /include -->)", re.S)
LINK = re.compile(r"(\]\()([^)\s]+)(\))")
ABSOLUTE = re.compile(r"^([a-z][a-z0-9+.-]*:|/|#)", re.I)


def documents(root: Path = ROOT) -> list[Path]:
    """The documents whose include blocks are kept up to date: README.md and docs/*.md."""
    return [p for p in [root / "README.md", *sorted((root / "docs").glob("*.md"))] if p.is_file()]


def render(readme: str, root: Path = ROOT, at: str = ".") -> str:
    """``readme`` with every include block refilled; ``at`` is the including document's folder,
    relative to ``root`` (``"."`` for README.md, ``"docs"`` for docs/*.md)."""

    def rebase(link: re.Match, source: str) -> str:
        target = link[2]
        if ABSOLUTE.match(target):
            return link[0]
        moved = posixpath.relpath(posixpath.normpath(posixpath.join(source, target)), at)
        return link[1] + moved + link[3]

    def body(m: re.Match) -> str:
        f = root / m["path"]
        if not f.is_file():
            raise FileNotFoundError(
                f"an include block names {m['path']}, which does not exist (run dvc repro first)"
            )
        text = f.read_text()
        text = re.sub(r"^# .*\n+", "", text)  # the including document gives its own heading
        text = re.sub(
            r"^(#+) ", r"##\1 ", text, flags=re.M
        )  # its sections sit under the document's
        source = posixpath.dirname(m["path"]) or "."
        text = LINK.sub(lambda link: rebase(link, source), text)
        text = re.sub(
            r"[ \t]+$", "", text, flags=re.M
        )  # no trailing spaces (profiler dumps have them)
        return m.group(1) + text.rstrip("\n") + "\n" + m.group(4)

    return BLOCK.sub(body, readme)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--check", action="store_true", help="only compare; exit 1 if a document is out of date"
    )
    args = ap.parse_args()
    stale, blocks = [], 0
    for doc in documents():
        old = doc.read_text()
        new = render(old, ROOT, doc.parent.relative_to(ROOT).as_posix())
        blocks += len(BLOCK.findall(old))
        if new != old:
            stale.append(doc.relative_to(ROOT).as_posix())
            if not args.check:
                doc.write_text(new)
    if args.check:
        if stale:
            sys.exit(f"out of date: {', '.join(stale)}: run python tools/readme_results.py")
        print(f"readme_results: {blocks} blocks up to date")
        return
    print(
        f"readme_results: {blocks} blocks in {len(documents())} documents, "
        f"{len(stale)} documents rewritten"
    )


if __name__ == "__main__":
    main()
