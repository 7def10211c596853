"""`curricc lsp` in a real JSON-RPC conversation over pipes: initialize, diagnostics while typing, hover,
definition, references, completion, formatting, the outline, shutdown and exit; and, in-process, the analysis
under any text at all."""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytest.importorskip("pygls")

from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from curricdsl.lsp.complete import completions  # noqa: E402
from curricdsl.lsp.index import analyse_text  # noqa: E402
from curricdsl.lsp.outline import outline  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
SHIPPED = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
URI = "file:///tmp/herd.curric"


class Client:
    """An editor's side of the conversation: Content-Length framed JSON-RPC on the server's stdin and stdout."""

    def __init__(self):
        env = {k: v for k, v in os.environ.items() if k != "CURRICC_DEBUG"}
        self.proc = subprocess.Popen([sys.executable, "-m", "curricdsl", "lsp"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        self.messages: queue.Queue = queue.Queue()
        self.pending: list[dict] = []
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        stream = self.proc.stdout
        while True:
            headers = {}
            while True:
                line = stream.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                key, value = line.decode().split(":", 1)
                headers[key.strip().lower()] = value.strip()
            self.messages.put(json.loads(stream.read(int(headers["content-length"]))))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def _next(self) -> dict:
        message = self.messages.get(timeout=60)
        if "method" in message and "id" in message:  # a request of the server's own (e.g. registerCapability)
            self.send({"id": message["id"], "result": None})
        return message

    def request(self, method: str, params) -> dict:
        message = self.answer(method, params)
        assert "error" not in message, message
        return message["result"]

    def answer(self, method: str, params) -> dict:
        """The whole response to a request: its result, or its error."""
        self.next_id += 1
        self.send({"id": self.next_id, "method": method, "params": params})
        while True:
            message = self._next()
            if message.get("id") == self.next_id and "method" not in message:
                return message
            self.pending.append(message)

    def notify(self, method: str, params) -> None:
        self.send({"method": method, "params": params})

    def notification(self, method: str) -> dict:
        for k, message in enumerate(self.pending):
            if message.get("method") == method:
                return self.pending.pop(k)["params"]
        while True:
            message = self._next()
            if message.get("method") == method:
                return message["params"]
            self.pending.append(message)


@pytest.fixture(scope="module")
def client():
    c = Client()
    result = c.request("initialize", {"processId": os.getpid(), "rootUri": None, "capabilities": {
        "general": {"positionEncodings": ["utf-16"]},
        "textDocument": {"hover": {"contentFormat": ["markdown"]},
                         "documentSymbol": {"hierarchicalDocumentSymbolSupport": True}}}})
    c.capabilities = result["capabilities"]
    c.notify("initialized", {})
    yield c
    if c.proc.poll() is None:
        c.proc.kill()


def position(text: str, needle: str, nth: int = 0, offset: int = 0) -> dict:
    """The 0-based position of the nth occurrence of needle (plus offset characters) in text."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    at += offset
    line = text.count("\n", 0, at)
    return {"line": line, "character": at - (text.rfind("\n", 0, at) + 1)}


def at(text: str, needle: str, nth: int = 0, offset: int = 0) -> dict:
    return {"textDocument": {"uri": URI}, "position": position(text, needle, nth, offset)}


BROKEN = TUTORIAL.replace("(gcm - goal) / L", "(gmc - goal) / L").replace(
    "const bonus = 10", "const bonus = 10\nconst bonus = 11")


def test_the_server_says_what_it_can_do(client):
    caps = client.capabilities
    for key in ("hoverProvider", "definitionProvider", "referencesProvider", "completionProvider",
                "documentFormattingProvider", "documentSymbolProvider", "textDocumentSync"):
        assert caps.get(key), key


def test_diagnostics_while_typing(client):
    client.notify("textDocument/didOpen", {"textDocument": {"uri": URI, "languageId": "curric", "version": 1,
                                                            "text": BROKEN}})
    published = client.notification("textDocument/publishDiagnostics")
    assert published["uri"] == URI
    by_code = {d["code"]: d for d in published["diagnostics"]}
    unknown = by_code["E020"]
    assert unknown["range"]["start"] == position(BROKEN, "gmc") and unknown["severity"] == 1
    assert "did you mean `gcm`?" in unknown["message"] and unknown["source"] == "curricc"
    duplicate = by_code["E024"]
    assert duplicate["range"]["start"] == position(BROKEN, "bonus", 1)
    assert duplicate["relatedInformation"][0]["location"]["range"]["start"] == position(BROKEN, "bonus", 0)
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 2},
                                             "contentChanges": [{"text": TUTORIAL}]})
    assert client.notification("textDocument/publishDiagnostics")["diagnostics"] == []


def test_hover_on_any_name(client):
    cases = [("* (T - t)", -3, "= 10"), ("(shepherd - gcm)", 12, "global centre of mass"),
             ("on drive_env", 4, "pass when `dist(gcm, goal) <= goal_radius`"),
             ("with drive", 6, "Get behind the flock"), ("train driving", 7, "The shepherd guides the flock's centre"),
             ("change(dist(gcm", 8, "dist(vector, vector)"), ("approach: award approach", 17,
                                                           "**let** `approach = dist(prev(shepherd), drive_point)")]
    for needle, offset, words in cases:
        result = client.request("textDocument/hover", at(TUTORIAL, needle, 0, offset))
        assert result is not None and words in result["contents"]["value"], (needle, result)


def test_definition_and_references(client):
    use = at(TUTORIAL, "bonus", 1, 2)  # `bonus` in the `done` rule
    location = client.request("textDocument/definition", use)
    assert location["uri"] == URI and location["range"]["start"] == position(TUTORIAL, "bonus", 0)
    refs = client.request("textDocument/references", {**at(TUTORIAL, "approach", 0), "context":
                                                      {"includeDeclaration": True}})
    starts = sorted((r["range"]["start"]["line"], r["range"]["start"]["character"]) for r in refs)
    assert starts == sorted((p["line"], p["character"]) for p in
                            [position(TUTORIAL, "approach", 0), position(TUTORIAL, "approach", 2)])
    skill = client.request("textDocument/definition", at(TUTORIAL, "train driving", 0, 7))
    assert skill["range"]["start"] == position(TUTORIAL, "driving measure")
    instruction = client.request("textDocument/definition", at(TUTORIAL, "with drive", 0, 6))
    assert instruction["range"]["start"] == position(TUTORIAL, "drive teaches")


def test_completion(client):
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 3}, "contentChanges": [
        {"text": TUTORIAL + "\ninstruction push teaches driving:\n    let near = dist(shepherd, gcm)\n"
                            "    award \n"}]})
    client.notification("textDocument/publishDiagnostics")
    lines = (TUTORIAL + "\n").count("\n")
    margin = client.request("textDocument/completion", {"textDocument": {"uri": URI},
                                                        "position": {"line": lines + 2, "character": 0}})
    labels = {i["label"] for i in margin["items"]}
    assert {"let", "award", "punish"} <= labels  # inside an instruction: its statements
    expression = client.request("textDocument/completion", {"textDocument": {"uri": URI},
                                                            "position": {"line": lines + 2, "character": 10}})
    labels = {i["label"] for i in expression["items"]}
    assert {"gcm", "drive_point", "bonus", "dist", "near", "pi"} <= labels and "approach" not in labels
    top = client.request("textDocument/completion", {"textDocument": {"uri": URI},
                                                     "position": {"line": lines + 3, "character": 0}})
    assert {"assessment", "instruction", "summative"} <= {i["label"] for i in top["items"]}
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 4},
                                             "contentChanges": [{"text": TUTORIAL}]})
    client.notification("textDocument/publishDiagnostics")
    after_with = client.request("textDocument/completion", at(TUTORIAL, "with drive", 0, 5))
    assert [i["label"] for i in after_with["items"]] == ["drive"]


def test_formatting_is_fmt(client):
    ugly = TUTORIAL.replace("N = 10, n = 9", "N=10,n=9").replace("steps 400", "steps   400")
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 5},
                                             "contentChanges": [{"text": ugly}]})
    client.notification("textDocument/publishDiagnostics")
    (edit,) = client.request("textDocument/formatting", {"textDocument": {"uri": URI},
                                                         "options": {"tabSize": 4, "insertSpaces": True}})
    assert edit["newText"] == TUTORIAL and edit["range"]["start"] == {"line": 0, "character": 0}
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 6},
                                             "contentChanges": [{"text": TUTORIAL}]})
    client.notification("textDocument/publishDiagnostics")
    assert client.request("textDocument/formatting", {"textDocument": {"uri": URI},
                                                      "options": {"tabSize": 4, "insertSpaces": True}}) == []


def test_the_outline_is_the_ten_steps(client):
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 7},
                                             "contentChanges": [{"text": SHIPPED}]})
    client.notification("textDocument/publishDiagnostics")
    symbols = client.request("textDocument/documentSymbol", {"textDocument": {"uri": URI}})
    names = [s["name"] for s in symbols]
    assert names[:5] == ["curriculum shepherding", "1. goal", "2. analysis", "3. entry",
                         "4. objective collecting.detect"]
    assert "7. instruction collect" in names and "8. formative" in names and names[-1] == "10. summative on shepherd_env, shepherd_far_env, shepherd_side_env"
    assert "9. revise collect as collect_literal" in names
    analysis = symbols[2]
    assert analysis["children"][0]["name"] == "skill shepherding"
    assert [c["name"] for c in analysis["children"][0]["children"]] == ["skill collecting", "skill driving"]
    collect = symbols[names.index("7. instruction collect")]
    assert "heading" in [c["name"] for c in collect["children"]]


def test_a_broken_edit_keeps_navigation_on_the_last_good_text(client):
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 8},
                                             "contentChanges": [{"text": TUTORIAL}]})
    client.notification("textDocument/publishDiagnostics")
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 9},
                                             "contentChanges": [{"text": TUTORIAL + "instruction (\n"}]})
    published = client.notification("textDocument/publishDiagnostics")
    assert published["diagnostics"] and published["diagnostics"][0]["code"].startswith("E0")
    location = client.request("textDocument/definition", at(TUTORIAL, "bonus", 1, 2))
    assert location["range"]["start"] == position(TUTORIAL, "bonus", 0)


def test_diagnostics_and_formatting_of_a_marked_old_mac_document(client):
    """A document an editor sent with its byte-order mark and lone-CR line ends: the diagnostic is where the
    editor shows `gmc` (the mark counted on the first line, each CR a line), and formatting keeps the mark."""
    text = "\ufeff" + BROKEN.replace("\n", "\r")
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 20},
                                             "contentChanges": [{"text": text}]})
    published = client.notification("textDocument/publishDiagnostics")
    unknown = next(d for d in published["diagnostics"] if d["code"] == "E020")
    assert unknown["range"]["start"] == position(BROKEN, "gmc")
    ugly = "\ufeff" + TUTORIAL.replace("steps 400", "steps   400").replace("\n", "\r")
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 21},
                                             "contentChanges": [{"text": ugly}]})
    client.notification("textDocument/publishDiagnostics")
    (edit,) = client.request("textDocument/formatting", {"textDocument": {"uri": URI},
                                                         "options": {"tabSize": 4, "insertSpaces": True}})
    assert edit["newText"] == "\ufeff" + TUTORIAL
    assert edit["range"]["end"] == {"line": TUTORIAL.count("\n"), "character": 0}
    client.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 22},
                                             "contentChanges": [{"text": TUTORIAL}]})
    client.notification("textDocument/publishDiagnostics")


def test_shutdown_and_exit(client):
    client.notify("textDocument/didClose", {"textDocument": {"uri": URI}})
    assert client.notification("textDocument/publishDiagnostics")["diagnostics"] == []
    assert client.request("shutdown", None) is None
    client.notify("exit", None)
    assert client.proc.wait(timeout=30) == 0


# ---------------------------------------------------------------- documents the editor has not opened

def _requests(uri: str, text: str = TUTORIAL) -> dict[str, dict]:
    """Every request of the server that names a document, at the `bonus` in the `done` rule of `text`."""
    where = {"textDocument": {"uri": uri}, "position": position(text, "bonus", 1, 2)}
    return {"textDocument/hover": where, "textDocument/definition": where,
            "textDocument/references": {**where, "context": {"includeDeclaration": True}},
            "textDocument/completion": where, "textDocument/documentSymbol": {"textDocument": {"uri": uri}},
            "textDocument/formatting": {"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": True}}}


@pytest.fixture
def fresh_client():
    c = Client()
    c.request("initialize", {"processId": os.getpid(), "rootUri": None, "capabilities": {}})
    c.notify("initialized", {})
    yield c
    c.proc.kill()
    c.proc.wait(timeout=30)


def test_a_document_that_is_not_open_and_not_a_file_gets_an_error_not_a_traceback(fresh_client, tmp_path):
    """Every request about a document never opened, when no file can stand in for it, is refused with the LSP
    error RequestFailed and a message that says what is wrong (it was a FileNotFoundError, its traceback in
    the response's data)."""
    (tmp_path / "latin1.curric").write_bytes(b"curriculum x \"caf\xe9\"\n")
    cases = {(tmp_path / "gone" / "none.curric").as_uri(): "there is no file",
             "untitled:Untitled-1": "is not open: send textDocument/didOpen",
             tmp_path.as_uri(): "is a directory",
             (tmp_path / "latin1.curric").as_uri(): "is not UTF-8 text"}
    for uri, words in cases.items():
        for method, params in _requests(uri).items():
            message = fresh_client.answer(method, params)
            error = message.get("error")
            assert error is not None and error["code"] == -32803, (method, message)
            assert words in error["message"] and uri in error["message"], (method, error)
            assert "data" not in error and "Traceback" not in json.dumps(message), (method, message)
    assert fresh_client.request("shutdown", None) is None  # the server is still answering
    fresh_client.notify("exit", None)
    assert fresh_client.proc.wait(timeout=30) == 0
    assert b"Traceback" not in fresh_client.proc.stderr.read()  # nor logged one: the editor's mistake, answered


def test_a_document_that_is_not_open_is_read_from_its_file_each_time(fresh_client, tmp_path):
    """A file the editor has not opened is answered from disk, read afresh: an edit on disk is seen, and once
    the file is gone (or the document closed and its file deleted), the answer is the error, not the old text."""
    path = tmp_path / "herd.curric"
    uri = path.as_uri()
    ugly = TUTORIAL.replace("steps 400", "steps   400")
    path.write_text(ugly, encoding="utf-8")
    requests = _requests(uri)
    (edit,) = fresh_client.request("textDocument/formatting", requests["textDocument/formatting"])
    assert edit["newText"] == TUTORIAL
    definition = fresh_client.request("textDocument/definition", requests["textDocument/definition"])
    assert definition["uri"] == uri and definition["range"]["start"] == position(TUTORIAL, "bonus", 0)
    assert "= 10" in fresh_client.request("textDocument/hover", requests["textDocument/hover"])["contents"]["value"]
    path.write_text(TUTORIAL, encoding="utf-8")  # changed on disk: canonical now
    assert fresh_client.request("textDocument/formatting", requests["textDocument/formatting"]) == []
    path.unlink()  # vanished
    for method, params in requests.items():
        assert "there is no file" in fresh_client.answer(method, params)["error"]["message"], method
    fresh_client.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "curric", "version": 1,
                                                                  "text": ugly}})
    fresh_client.notification("textDocument/publishDiagnostics")
    (edit,) = fresh_client.request("textDocument/formatting", requests["textDocument/formatting"])  # the open text
    assert edit["newText"] == TUTORIAL
    fresh_client.notify("textDocument/didClose", {"textDocument": {"uri": uri}})
    fresh_client.notification("textDocument/publishDiagnostics")
    for method, params in requests.items():  # closed, and its file deleted: not the text it had when open
        assert "there is no file" in fresh_client.answer(method, params)["error"]["message"], method


# ---------------------------------------------------------------- in-process: positions and any text


def test_columns_are_counted_in_utf16_code_units():
    from curricdsl.lsp.server import PositionUnits

    text = 'objective driving: "🐑 drive é home"\n'
    units = PositionUnits(text, "utf-16")
    column = text.index("home") + 1
    assert units.position(1, column).character == column - 1 + 1  # the sheep is two code units
    assert units.column(units.position(1, column)) == (1, column)
    assert PositionUnits(text, "utf-8").position(1, column).character == column - 1 + 3 + 1
    assert PositionUnits(text, "utf-32").position(1, column).character == column - 1


def test_the_editor_counts_a_byte_order_mark_the_checker_does_not():
    from curricdsl.lsp.server import PositionUnits

    text = '\ufeffcurriculum 1x "t"\n'
    (d,) = analyse_text(text, "m.curric").diagnostics
    assert (d.code, d.span.line, d.span.column) == ("E001", 1, 12)  # `1` is the 12th character after the mark
    units = PositionUnits(text, "utf-16")
    assert units.position(1, 12).character == 12  # the editor's line holds the mark: `1` is its 13th unit
    assert units.column(units.position(1, 12)) == (1, 12)
    assert units.column(units.position(1, 1)) == (1, 1) and units.position(2, 1).character == 0


def test_positions_follow_every_line_ending():
    from curricdsl.lsp.server import PositionUnits

    for ending in ("\n", "\r\n", "\r"):
        text = ending.join(["ab", "cdé", "", "fg"]) + ending
        units = PositionUnits(text, "utf-16")
        assert (units.position(4, 2).line, units.position(4, 2).character) == (3, 1)
        assert units.column(units.position(2, 3)) == (2, 3)


_LINES = [line + "\n" for line in SHIPPED.splitlines() + TUTORIAL.splitlines()]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_LINES), max_size=60), st.text(max_size=20), st.integers(1, 70),
       st.integers(1, 90))
def test_any_text_gets_an_answer_never_an_exception(lines, noise, line, column):
    text = "".join(lines)
    text = text[:len(text) // 2] + noise + text[len(text) // 2:]
    doc = analyse_text(text, "fuzz.curric")
    good = doc if doc.curriculum is not None else analyse_text(TUTORIAL, "fuzz.curric")
    good.at(line, column)
    completions(text, line, column, good)
    if doc.curriculum is not None:
        for entry in outline(doc.curriculum):
            assert entry.span.line >= 1
        for o in doc.occurrences:
            assert doc.source(o.span) == o.symbol.name or o.symbol.kind == "skill", (o, doc.source(o.span))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([SHIPPED, TUTORIAL]), st.sets(st.integers(0, 250), max_size=3))
def test_every_name_occurrence_points_at_its_text_and_its_declaration(text, dropped):
    """Whole curricula with a few lines dropped (most still parse): each occurrence covers its name, and each
    declared symbol's declaration is among the occurrences."""
    lines = text.split("\n")
    text = "\n".join(line for k, line in enumerate(lines) if k not in dropped)
    doc = analyse_text(text, "edit.curric")
    if doc.curriculum is None:
        return
    declared = {id(o.symbol) for o in doc.occurrences if o.declaration}
    for o in doc.occurrences:
        name = o.symbol.qualified if o.symbol.kind == "skill" and not o.declaration else o.symbol.name
        assert doc.source(o.span) in (name, o.symbol.name) or o.symbol.kind == "skill", (o, doc.source(o.span))
        if o.symbol.span is not None:
            assert id(o.symbol) in declared


def test_a_change_to_a_document_never_opened_opens_it(fresh_client, tmp_path):
    """pygls failed on it with a KeyError, shown to the editor as "Error in server"; the whole text it carries
    is the document now."""
    uri = (tmp_path / "never-opened.curric").as_uri()
    fresh_client.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": 3},
                                                   "contentChanges": [{"text": BROKEN}]})
    published = fresh_client.notification("textDocument/publishDiagnostics")
    assert published["uri"] == uri and "E020" in {d["code"] for d in published["diagnostics"]}
    assert not any(m.get("method") == "window/showMessage" for m in fresh_client.pending)
    hover = fresh_client.request("textDocument/hover", {"textDocument": {"uri": uri},
                                                        "position": position(BROKEN, "bonus")})
    assert hover is not None and "bonus" in hover["contents"]["value"]
