"""A results table, written as Markdown (``table.md``) and CSV (``table.csv``)."""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from typing import Sequence, Union

Cell = Union[str, int, float, bool, None]


@dataclass(frozen=True)
class Table:
    """Rows of cells under named columns.

    Parameters
    ----------
    columns : sequence of str
        Column headers.
    rows : sequence of sequences of cells
        Each row has one cell per column: str, int, float, bool or None (an empty cell).
    float_format : str
        Format spec of floats in the Markdown table (the CSV keeps every digit: ``repr``).
    """

    columns: Sequence[str]
    rows: Sequence[Sequence[Cell]]
    float_format: str = ".4g"

    def __post_init__(self) -> None:
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "rows", tuple(tuple(row) for row in self.rows))
        if not self.columns:
            raise ValueError("Table: columns must not be empty")
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(f"Table: row {i} has {len(row)} cells for "
                                 f"{len(self.columns)} columns {list(self.columns)}")
            for j, cell in enumerate(row):
                if cell is not None and not isinstance(cell, (str, int, float)):
                    raise ValueError(f"Table: row {i}, column {self.columns[j]!r}: "
                                     f"{type(cell).__name__} is not a str, int, float or bool")

    def _markdown_cell(self, cell: Cell) -> str:
        if cell is None:
            return ""
        if isinstance(cell, bool):
            return "yes" if cell else "no"
        if isinstance(cell, float):
            text = "nan" if math.isnan(cell) else format(cell, self.float_format)
        else:
            text = str(cell)
        return text.replace("|", "\\|").replace("\n", " ")

    def to_markdown(self) -> str:
        """The table in GitHub Markdown, numbers right-aligned, ending in a newline."""
        numeric = [all(isinstance(row[j], (int, float)) and not isinstance(row[j], bool)
                       for row in self.rows if row[j] is not None) and bool(self.rows)
                   for j in range(len(self.columns))]
        header = [c.replace("|", "\\|") for c in self.columns]
        body = [[self._markdown_cell(c) for c in row] for row in self.rows]
        widths = [max([len(header[j]), 3] + [len(r[j]) for r in body])
                  for j in range(len(header))]

        def line(cells: Sequence[str]) -> str:
            return "| " + " | ".join(
                c.rjust(w) if num else c.ljust(w)
                for c, w, num in zip(cells, widths, numeric)) + " |"

        rule = "|" + "|".join(("-" * (w + 1) + ":") if num else ("-" * (w + 2))
                              for w, num in zip(widths, numeric)) + "|"
        return "\n".join([line(header), rule, *(line(r) for r in body)]) + "\n"

    def to_csv(self) -> str:
        """The table as CSV (RFC 4180, ``\\n`` line ends), floats with every digit."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows:
            writer.writerow(["" if c is None else repr(c) if isinstance(c, float) else c
                             for c in row])
        return out.getvalue()
