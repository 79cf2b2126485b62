"""Test helper: the cell texts of an HTML table's rows (shared by the report tests)."""
from html.parser import HTMLParser


class TableRows(HTMLParser):
    """The cell texts of the rows of the table with ``id=table_id``."""

    def __init__(self, table_id):
        super().__init__()
        self.table_id, self.rows, self._inside, self._body, self._cell = table_id, [], False, False, None

    def handle_starttag(self, tag, attrs):
        if tag == "table" and dict(attrs).get("id") == self.table_id:
            self._inside = True
        elif self._inside and tag == "tbody":
            self._body = True
        elif self._body and tag == "tr":
            self.rows.append([])
        elif self._body and tag == "td":
            self._cell = ""

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self.rows[-1].append(self._cell)
            self._cell = None
        elif tag == "tbody":
            self._body = False
        elif tag == "table":
            self._inside = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
