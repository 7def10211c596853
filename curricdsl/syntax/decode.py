"""A .curric file's bytes to its text: UTF-8 (a leading byte-order mark allowed), or an E009 that says why not.

The language is UTF-8 (docs/language.md), and so is every reader of a curriculum after the checker: the
compiler hashes the bytes, an evaluation copies the file into its run store, reports print it. So a file in
another encoding is refused, never decoded behind the user's back (and `curricc fmt` never writes it back as
UTF-8): a UTF-16 or UTF-32 file, as Windows editors save "Unicode", gets an error that names its encoding
and says to save it as UTF-8.
"""

from __future__ import annotations

import codecs

from curricdsl.diagnostics import Diagnostic, error
from curricdsl.span import Span

_UTF8 = "save the file as UTF-8 (in the editor's Save As, choose the encoding UTF-8)"

# Byte-order marks of the encodings that are not UTF-8, the longer first (UTF-32-LE's starts like UTF-16-LE's).
_MARKS = ((codecs.BOM_UTF32_LE, "UTF-32 (little-endian)", "utf-32-le"),
          (codecs.BOM_UTF32_BE, "UTF-32 (big-endian)", "utf-32-be"),
          (codecs.BOM_UTF16_LE, "UTF-16 (little-endian)", "utf-16-le"),
          (codecs.BOM_UTF16_BE, "UTF-16 (big-endian)", "utf-16-be"))


def decode(data: bytes, path: str) -> str | Diagnostic:
    """The text of the bytes (a UTF-8 byte-order mark kept: the parser skips it), or the E009 refusing them."""
    for mark, encoding, _ in _MARKS:
        if data.startswith(mark):
            return _refused(f"this file is {encoding} text, with a byte-order mark; a .curric file is UTF-8",
                            Span(file=path, end_column=2))
    if b"\x00" in data:
        offset = data.index(b"\x00")
        guess = _utf16_without_mark(data)
        if guess:
            return _refused(f"this file looks like {guess} text without a byte-order mark; a .curric file is UTF-8",
                            _offset_span(data, offset, path))
        return error("E009", "this is a binary file, not curriculum text", _offset_span(data, offset, path),
                     "a .curric file is UTF-8 text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return error("E009", f"this file is not UTF-8 text (byte 0x{data[exc.start]:02x})",
                     _offset_span(data, exc.start, path), "save the file as UTF-8")


def _refused(message: str, span: Span) -> Diagnostic:
    return error("E009", message, span, _UTF8)


def _utf16_without_mark(data: bytes) -> str | None:
    """"UTF-16 (little-endian)" or "(big-endian)" when the start is ASCII text with a NUL beside each
    character, as UTF-16 without a mark is; else None (a binary file)."""
    head = data[:200] if len(data) >= 2 else b""
    head = head[:len(head) // 2 * 2]
    if not head:
        return None
    odd, even = head[1::2], head[0::2]
    for text, zeros, order in ((even, odd, "little"), (odd, even, "big")):
        if not zeros.strip(b"\x00") and all(0x09 <= b < 0x7F for b in text):
            return f"UTF-16 ({order}-endian)"
    return None


def _offset_span(data: bytes, offset: int, path: str) -> Span:
    """The place of a byte: its line as the parser counts lines (\\n, \\r\\n or a lone \\r ends one), its
    column in bytes from the line's start (the line cannot be decoded), a UTF-8 byte-order mark not counted."""
    start = len(codecs.BOM_UTF8) if data.startswith(codecs.BOM_UTF8) else 0
    before = data[start:offset].replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    line = before.count(b"\n") + 1
    column = len(before) - (before.rfind(b"\n") + 1) + 1
    return Span(file=path, line=line, column=column, end_line=line, end_column=column + 1)


def shown_text(data: bytes) -> str:
    """The text to quote lines from under a diagnostic: a file with another encoding's byte-order mark in that
    encoding (its first line is then readable under the E009), anything else as UTF-8 with bad bytes replaced."""
    for mark, _, codec in _MARKS:
        if data.startswith(mark):
            return data[len(mark):].decode(codec, errors="replace")
    return data.decode("utf-8", errors="replace")
