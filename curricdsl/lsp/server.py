"""The language server: pygls handlers that answer an editor from the analysis of each open document.

Every change of a document is analysed at once (parse and check take milliseconds) and its diagnostics are
published; the last analysis that parsed is kept for navigation while the text is broken mid-edit. A request
about a document the editor never opened (or has closed) is answered from the file on disk, read afresh each
time; when there is no such file, the answer is an LSP error that says so (DocumentUnavailable), never a
Python traceback. Positions are converted between the checker's 1-based (line, character) and the protocol's 0-based positions in the
encoding negotiated at initialisation (UTF-16 unless the editor offers another).
"""

from __future__ import annotations

import logging
import re
from urllib.parse import unquote, urlparse

from lsprotocol import types as T
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol, lsp_method
from pygls.uris import to_fs_path

from curricdsl import __version__
from curricdsl.lsp.complete import completions
from curricdsl.lsp.index import Document, analyse_text
from curricdsl.lsp.outline import Entry, outline
from curricdsl.span import BOM, Span


class CurricProtocol(LanguageServerProtocol):
    """pygls' protocol, but a change to a document that was never opened opens it with the text the change
    carries (the server syncs whole documents): pygls updated its workspace first and failed with a KeyError,
    which the editor was shown as "Error in server"."""

    @lsp_method(T.TEXT_DOCUMENT_DID_CHANGE)
    def lsp_text_document__did_change(self, params: T.DidChangeTextDocumentParams):
        document = params.text_document
        whole = [c for c in params.content_changes if isinstance(c, T.TextDocumentContentChangeWholeDocument)]
        if unquote(document.uri) in self.workspace.text_documents or not whole:  # its keys, as analysis() reads them
            yield from super().lsp_text_document__did_change(params)
            return
        self.workspace.put_text_document(T.TextDocumentItem(uri=document.uri, language_id="curric",
                                                            version=document.version, text=whole[-1].text))
        if (handler := self.fm.features.get(T.TEXT_DOCUMENT_DID_CHANGE)) is not None:
            yield handler, (params,), None


class CurricServer(LanguageServer):
    """pygls' server with the analyses of the open documents: uri -> (latest, latest that parsed)."""

    def __init__(self):
        super().__init__("curricc", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Full,
                         protocol_cls=CurricProtocol)
        self.analyses: dict[str, tuple[Document, Document | None]] = {}

    def analysis(self, uri: str) -> tuple[Document, Document | None]:
        """(latest, latest that parsed) of an open document; of any other, the analysis of its file now (not
        kept: the file may change or vanish before the next request). DocumentUnavailable without a file."""
        if unquote(uri) not in self.workspace.text_documents:
            doc = analyse_text(read_unopened(uri), _path(uri))
            return doc, doc if doc.curriculum is not None else None
        if uri not in self.analyses:
            self.refresh(uri)
        return self.analyses[uri]

    def refresh(self, uri: str) -> Document:
        text = self.workspace.get_text_document(uri).source
        doc = analyse_text(text, _path(uri))
        good = doc if doc.curriculum is not None else self.analyses.get(uri, (None, None))[1]
        self.analyses[uri] = (doc, good)
        return doc

    def units(self, doc: Document) -> "PositionUnits":
        """Position conversions for the text `doc` was analysed from."""
        encoding = getattr(self.workspace, "position_encoding", None) or T.PositionEncodingKind.Utf16
        return PositionUnits(doc.text, getattr(encoding, "value", encoding))


class DocumentUnavailable(JsonRpcException):
    """A request about a document that is neither open in the editor nor a readable file: the LSP error
    RequestFailed, whose message says what is wrong and what to do."""

    CODE = T.LSPErrorCodes.RequestFailed.value


def read_unopened(uri: str) -> str:
    """The text of a document the editor has not opened, from its file; DocumentUnavailable when it has none."""
    path = to_fs_path(uri) if urlparse(uri).scheme == "file" else None
    if path is None:
        raise DocumentUnavailable(f"the document {uri} is not open: send textDocument/didOpen with its text first "
                                  "(only a file:// document can be read from disk)")
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except FileNotFoundError:
        raise DocumentUnavailable(f"the document {uri} is not open and there is no file {path}: open it in the "
                                  "editor (textDocument/didOpen) or save it first") from None
    except IsADirectoryError:
        raise DocumentUnavailable(f"the document {uri} is a directory, not a .curric file") from None
    except OSError as exc:
        raise DocumentUnavailable(f"the document {uri} is not open and its file {path} cannot be read "
                                  f"({exc.strerror or exc}): open it in the editor (textDocument/didOpen)") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DocumentUnavailable(f"the document {uri} is not open and its file is not UTF-8 text (byte "
                                  f"{exc.start}): open it in the editor (textDocument/didOpen)") from None


class _NoTracebackForUnavailable(logging.Filter):
    """pygls logs every failed request with its traceback; a document that is not there is the editor's
    mistake, answered with an error message, not a fault of the server's to log as one."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not (record.exc_info and isinstance(record.exc_info[1], DocumentUnavailable))


logging.getLogger("pygls.protocol.json_rpc").addFilter(_NoTracebackForUnavailable())


def _path(uri: str) -> str:
    parsed = urlparse(uri)
    return unquote(parsed.path) if parsed.scheme == "file" else uri


_LINE_END = re.compile(r"\r\n|\r|\n")  # the protocol's line ends, which are the parser's (curricdsl.span)


class PositionUnits:
    """Converts between the checker's columns (characters) and the editor's (code units of `encoding`).

    The editor's lines are the document's own, a byte-order mark its editor kept included: the checker does not
    count the mark (its column 1 is the character after it), the editor does."""

    def __init__(self, text: str, encoding: str):
        self.lines = _LINE_END.split(text)
        self.mark = 1 if text.startswith(BOM) else 0
        self.size = {"utf-8": lambda ch: len(ch.encode("utf-8", "surrogatepass")),
                     "utf-32": lambda ch: 1}.get(encoding, lambda ch: 2 if ord(ch) > 0xFFFF else 1)

    def _skip(self, line: int) -> int:
        """The characters of a 1-based line before the checker's column 1: the mark on the first line."""
        return self.mark if line == 1 else 0

    def position(self, line: int, column: int) -> T.Position:
        text = self.lines[line - 1] if 1 <= line <= len(self.lines) else ""
        end = self._skip(line) + max(column - 1, 0)
        return T.Position(line=max(line - 1, 0), character=sum(map(self.size, text[:end])))

    def range(self, span: Span) -> T.Range:
        return T.Range(start=self.position(span.line, span.column), end=self.position(span.end_line, span.end_column))

    def column(self, position: T.Position) -> tuple[int, int]:
        """The 1-based (line, column) of an editor position."""
        text = self.lines[position.line] if 0 <= position.line < len(self.lines) else ""
        units, k = 0, 0
        while k < len(text) and units < position.character:
            units += self.size(text[k])
            k += 1
        return position.line + 1, max(k - self._skip(position.line + 1), 0) + 1


server = CurricServer()

_SEVERITY = {"error": T.DiagnosticSeverity.Error, "warning": T.DiagnosticSeverity.Warning}


def _diagnostics(ls: CurricServer, uri: str, doc: Document) -> list[T.Diagnostic]:
    units = ls.units(doc)
    out = []
    for d in doc.diagnostics:
        related = [T.DiagnosticRelatedInformation(location=T.Location(uri=uri, range=units.range(where)),
                                                  message=what)
                   for what, where in d.related if where.file == doc.path]
        message = d.message + "".join(f"\nhint: {h}" for h in d.hints)
        out.append(T.Diagnostic(range=units.range(d.span), message=message, severity=_SEVERITY[d.severity],
                                code=d.code, source="curricc", related_information=related or None))
    return out


def _publish(ls: CurricServer, uri: str, version: int | None = None) -> None:
    doc = ls.refresh(uri)
    ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=_diagnostics(ls, uri, doc),
                                                                    version=version))


@server.feature(T.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: CurricServer, params: T.DidOpenTextDocumentParams):
    _publish(ls, params.text_document.uri, params.text_document.version)


@server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: CurricServer, params: T.DidChangeTextDocumentParams):
    _publish(ls, params.text_document.uri, params.text_document.version)


@server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: CurricServer, params: T.DidCloseTextDocumentParams):
    ls.analyses.pop(params.text_document.uri, None)
    ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))


def _occurrence(ls: CurricServer, uri: str, position: T.Position):
    latest, good = ls.analysis(uri)
    if good is None:
        return None, None
    line, column = ls.units(good).column(position)
    return good, good.at(line, column)


@server.feature(T.TEXT_DOCUMENT_HOVER)
def hover(ls: CurricServer, params: T.HoverParams):
    doc, found = _occurrence(ls, params.text_document.uri, params.position)
    if found is None:
        return None
    return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=found.symbol.hover),
                   range=ls.units(doc).range(found.span))


@server.feature(T.TEXT_DOCUMENT_DEFINITION)
def definition(ls: CurricServer, params: T.DefinitionParams):
    uri = params.text_document.uri
    doc, found = _occurrence(ls, uri, params.position)
    if found is None or found.symbol.span is None:
        return None
    return T.Location(uri=uri, range=ls.units(doc).range(found.symbol.span))


@server.feature(T.TEXT_DOCUMENT_REFERENCES)
def references(ls: CurricServer, params: T.ReferenceParams):
    uri = params.text_document.uri
    doc, found = _occurrence(ls, uri, params.position)
    if found is None:
        return None
    units = ls.units(doc)
    return [T.Location(uri=uri, range=units.range(o.span))
            for o in doc.references(found.symbol, declaration=params.context.include_declaration)]


_ITEM_KINDS = {name: getattr(T.CompletionItemKind, name) for name in
               ("Keyword", "Variable", "Function", "Constant", "Class", "Module", "Field")}


@server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=["."]))
def completion(ls: CurricServer, params: T.CompletionParams):
    uri = params.text_document.uri
    latest, good = ls.analysis(uri)
    line, column = ls.units(latest).column(params.position)
    items = completions(latest.text, line, column, good)
    return T.CompletionList(is_incomplete=False, items=[
        T.CompletionItem(label=i.label, kind=_ITEM_KINDS[i.kind], detail=i.detail or None) for i in items])


@server.feature(T.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: CurricServer, params: T.DocumentFormattingParams):
    """The whole text as `curricc fmt` writes it, one edit; nothing when it does not parse or is canonical."""
    from curricdsl.syntax import CurricSyntaxError
    from curricdsl.syntax.formatter import print_curriculum

    uri = params.text_document.uri
    latest, _ = ls.analysis(uri)
    if latest.curriculum is None:
        return []
    try:  # a byte-order mark stays, as `curricc fmt` keeps it
        text = (BOM if latest.text.startswith(BOM) else "") + print_curriculum(latest.curriculum, latest.text)
    except CurricSyntaxError:
        return []
    if text == latest.text:
        return []
    units = ls.units(latest)
    end = T.Position(line=len(units.lines) - 1, character=sum(map(units.size, units.lines[-1])))
    return [T.TextEdit(range=T.Range(start=T.Position(line=0, character=0), end=end), new_text=text)]


_SYMBOL_KINDS = {"File", "Namespace", "Class", "String", "Struct", "Constant", "Function", "Variable", "Event"}


def _symbol(entry: Entry, units: PositionUnits) -> T.DocumentSymbol:
    full, selection = units.range(entry.span), units.range(entry.selection)
    if not (_before(full.start, selection.start) and _before(selection.end, full.end)):
        selection = full  # the protocol wants the name inside the whole
    return T.DocumentSymbol(name=entry.name, detail=entry.detail or None, kind=getattr(T.SymbolKind, entry.kind),
                            range=full, selection_range=selection,
                            children=[_symbol(c, units) for c in entry.children] or None)


def _before(a: T.Position, b: T.Position) -> bool:
    return (a.line, a.character) <= (b.line, b.character)


@server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbol(ls: CurricServer, params: T.DocumentSymbolParams):
    uri = params.text_document.uri
    latest, good = ls.analysis(uri)
    if good is None:
        return []
    units = ls.units(good)
    return [_symbol(entry, units) for entry in outline(good.curriculum)]


def serve() -> None:
    """Answer an editor on stdin and stdout until it says exit."""
    server.start_io()
