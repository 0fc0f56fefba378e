"""Copy the measured results into README.md: each `<!-- include: PATH -->` ... `<!-- /include -->`
block is replaced by the current contents of PATH (a Markdown file the pipeline or the
benchmarks wrote). Run from the repository root after `dvc repro`:

    python tools/readme_results.py          # rewrite README.md
    python tools/readme_results.py --check  # exit 1 if README.md is out of date
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- include: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- /include -->)", re.S)


def render(readme: str, root: Path = ROOT) -> str:
    def body(m: re.Match) -> str:
        f = root / m["path"]
        if not f.is_file():
            raise FileNotFoundError(f"README.md includes {m['path']}, which does not exist (run dvc repro first)")
        text = f.read_text()
        text = re.sub(r"^# .*\n+", "", text)  # the README gives its own heading
        text = re.sub(r"^(#+) ", r"##\1 ", text, flags=re.M)  # its sections sit under the README's
        return m.group(1) + text.rstrip("\n") + "\n" + m.group(4)

    return BLOCK.sub(body, readme)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    readme = ROOT / "README.md"
    old = readme.read_text()
    new = render(old)
    if args.check:
        sys.exit(0 if new == old else "README.md is out of date: run python tools/readme_results.py")
    readme.write_text(new)
    print(f"readme_results: {len(BLOCK.findall(old))} blocks refreshed")


if __name__ == "__main__":
    main()
