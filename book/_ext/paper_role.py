"""The ``{paper}`` role: a number (or phrase) as the paper states it, visibly marked.

``{paper}`about 22 mm``` renders ``about 22 mm`` as
``<span class="paper-value" title="as stated in the paper">about 22 mm</span>``;
``_static/paper-role.css`` (which Jupyter Book links into every page, as every css file in
``_static/``) underlines it with dots and adds a small superscript "paper".
In other builders (LaTeX, text) the words are set as they are. Numbers this book computes
are glued instead (``{glue:text}``); ``tests/test_prose_numbers.py`` checks that every
number in the prose is one or the other.
"""

from docutils import nodes

CLASS = "paper-value"
TITLE = "as stated in the paper"


class paper_value(nodes.inline):
    """An inline node for words quoted from the paper."""


def paper_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{paper}`text```: ``text`` as the paper's words."""
    if not text.strip():
        msg = inliner.reporter.error("the {paper} role needs the paper's words", line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    node = paper_value(rawtext, text, classes=[CLASS])
    return [node], []


def _visit_html(self, node):
    self.body.append(self.starttag(node, "span", "", CLASS=CLASS, title=TITLE))


def _depart_html(self, node):
    self.body.append("</span>")


def _visit_plain(self, node):
    pass


def _depart_plain(self, node):
    pass


def setup(app):
    app.add_role("paper", paper_role)
    app.add_node(paper_value, html=(_visit_html, _depart_html),
                 latex=(_visit_plain, _depart_plain), text=(_visit_plain, _depart_plain),
                 man=(_visit_plain, _depart_plain), texinfo=(_visit_plain, _depart_plain))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
