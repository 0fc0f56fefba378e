"""What a loader worked around, counted per file and reported, never silent: the rectangles
dropped for a NaN coordinate, the ``z.txt`` lines for images that do not exist."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path


class DataIssues:
    """Line numbers of each kind of worked-around problem, per file."""

    def __init__(self):
        self._lines: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(list))

    def add(self, path: str | Path, what: str, line: int) -> None:
        self._lines[str(path)][what].append(line)

    def __bool__(self) -> bool:
        return bool(self._lines)

    def counts(self) -> dict[str, dict[str, int]]:
        """``{file: {what: count}}``, files and kinds sorted (for meta.json)."""
        return {
            f: {what: len(lines) for what, lines in sorted(kinds.items())}
            for f, kinds in sorted(self._lines.items())
        }

    def totals(self) -> dict[str, int]:
        out: dict[str, int] = defaultdict(int)
        for kinds in self._lines.values():
            for what, lines in kinds.items():
                out[what] += len(lines)
        return dict(sorted(out.items()))

    def summary(self, shown: int = 3) -> str:
        """One line per kind: the total, the number of files and the first few places."""
        parts = []
        for what, total in self.totals().items():
            places = [
                f"{f} line {line}"
                for f, kinds in sorted(self._lines.items())
                for line in kinds.get(what, [])
            ]
            files = sum(1 for kinds in self._lines.values() if what in kinds)
            more = f", +{len(places) - shown} more" if len(places) > shown else ""
            parts.append(f"{total} {what} in {files} file(s): {'; '.join(places[:shown])}{more}")
        return "\n".join(parts)
