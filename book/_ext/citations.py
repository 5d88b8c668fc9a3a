"""The bibliography by author and year: a pybtex style whose labels are the authors' surnames and
the year ("Ross et al. 2011", "Sutton and Barto 2018"), sorted by author, year and title, as the
chapters cite them ({cite:t} and {cite:p}, whose links lead to these entries).

sphinxcontrib-bibtex's ``bibtex_reference_style: author_year`` makes the citations in the text
author-year, but the reference list keeps its style's labels, alpha by default ("[SB18]"); this
extension registers the style ``author_year`` for ``bibtex_default_style``
(``book/_config.yml``).

In the page, the list of entries is a list of list items: docutils gives each entry the DPub role
``doc-biblioentry``, which ARIA 1.2 deprecates, so that assistive technology (and axe) sees a list
with no items in it; here each entry's role is ``listitem``, the rest of docutils' HTML unchanged.
"""

from __future__ import annotations

import pybtex.plugin
from docutils import nodes
from pybtex.richtext import Text
from pybtex.style.formatting.unsrt import Style as UnsrtStyle
from pybtex.style.labels import BaseLabelStyle


def _surname(person) -> str:
    return Text.from_latex(" ".join(person.prelast_names + person.last_names)).render_as("text")


class AuthorYearLabels(BaseLabelStyle):
    """"Surname Year", "Surname and Surname Year", or "Surname et al. Year"."""

    def format_labels(self, sorted_entries):
        for entry in sorted_entries:
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [_surname(person) for person in people]
            if len(names) > 2:
                who = f"{names[0]} et al."
            else:
                who = " and ".join(names) or entry.fields.get("title", entry.key)
            yield f"{who} {entry.fields.get('year', '')}".strip()


class AuthorYearStyle(UnsrtStyle):
    """pybtex's unsrt entries, labelled and sorted by author and year."""

    default_label_style = AuthorYearLabels
    default_sorting_style = "author_year_title"


def _visit_citation(translator, node) -> None:
    if not isinstance(node.previous_sibling(), type(node)):  # the first entry opens the list
        translator.body.append('<div role="list" class="citation-list">\n')
    translator.body.append(translator.starttag(node, "div", classes=[node.tagname],
                                               role="listitem"))


def _depart_citation(translator, node) -> None:
    translator.body.append("</div>\n")
    if not isinstance(node.next_node(descend=False, siblings=True), type(node)):
        translator.body.append("</div>\n")  # the last entry closes the list


def setup(app):
    app.add_node(nodes.citation, override=True, html=(_visit_citation, _depart_citation))
    pybtex.plugin.register_plugin("pybtex.style.formatting", "author_year", AuthorYearStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
