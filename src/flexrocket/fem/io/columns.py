"""Fixed columns of a text's lines, gathered straight from its bytes (Nastran's 8- and
16-column fields, Fortran records): one NumPy gather per field over all lines, no grid of
padded lines and no Python loop per line."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .numbers import SCAN_BLOCK


def line_ends(raw: bytes | memoryview) -> np.ndarray:
    """Offsets of every ``\\n`` of ``raw``, block by block through one reused mask (a mask
    of the whole text would cost more in fresh pages than the comparison: 185 ms against
    68 ms for a 127 MB punch here).

    Parameters
    ----------
    raw : bytes or memoryview
        The text.

    Returns
    -------
    ndarray
        int64 byte offsets of the line ends, ascending.
    """
    u = np.frombuffer(raw, dtype=np.uint8)
    mask = np.empty(min(SCAN_BLOCK, u.size), dtype=bool)
    parts = [np.zeros(0, dtype=np.int64)]
    for s in range(0, u.size, SCAN_BLOCK):
        k = min(SCAN_BLOCK, u.size - s)
        np.equal(u[s:s + k], 10, out=mask[:k])
        parts.append(np.flatnonzero(mask[:k]) + s)
    return np.concatenate(parts)


@dataclass(frozen=True)
class TextLines:
    """A text's lines (``\\n``-ended) by their offsets, and fixed columns of any of them
    gathered straight from the text's bytes: no grid of padded lines is built."""

    raw: bytes
    start: np.ndarray  # offset of each line's first byte
    length: np.ndarray  # its length without the line end

    @classmethod
    def of(cls, raw: bytes) -> TextLines:
        """The ``\\n``-ended lines of ``raw`` (bytes after the last ``\\n`` are not a line).

        Parameters
        ----------
        raw : bytes
            The text.

        Returns
        -------
        TextLines
            Its lines' start offsets and lengths.
        """
        ends = line_ends(raw)
        start = np.concatenate([[0], ends[:-1] + 1])
        return cls(raw, start, ends - start)

    def field(self, lines: np.ndarray | slice, col: int, width: int) -> np.ndarray:
        """Columns ``col … col + width − 1`` of ``lines`` as an ``S<width>`` array; columns
        past a line's end are blanks. One gather from a view of the text that has a field
        at every byte offset.

        Parameters
        ----------
        lines : ndarray or slice
            Indices of the lines wanted (integer array or slice).
        col : int
            0-based first column.
        width : int
            Field width [bytes].

        Returns
        -------
        ndarray
            ``S<width>`` array, one field per line.
        """
        raw = self.raw
        if len(raw) < width:  # a text shorter than one field: blanks after it (past every
            raw = raw.ljust(width)  # line's end, so blanked below anyway) make a field fit
        n_raw = len(raw)
        at_every_byte = np.ndarray((n_raw - width + 1,), dtype=f"S{width}", buffer=raw,
                                   strides=(1,))
        off = self.start[lines] + col
        out = at_every_byte[np.minimum(off, n_raw - width)]
        room = self.length[lines] - col  # the line's bytes from `col` on
        short = np.flatnonzero(room < width)
        if short.size:  # blank what lies past the line end (or the text's end)
            u = out.view(np.uint8).reshape(-1, width)
            keep = np.minimum(np.maximum(room[short], 0), width)
            clipped = off[short] > n_raw - width
            for k in np.flatnonzero(clipped):  # the last few lines of the text only
                i = short[k]
                piece = raw[off[i]:off[i] + keep[k]]
                u[i] = np.frombuffer(piece.ljust(width), dtype=np.uint8)
            rows = u[short]
            rows[np.arange(width) >= keep[:, None]] = 32
            u[short] = rows
        return out


__all__ = ["TextLines", "line_ends"]
